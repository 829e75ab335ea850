# Random layout 0 of `hdrl layouts --seed 565000 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(396404071, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565000-0
map:
  - "TT.............."  # y=15
  - "TT.............."  # y=14
  - "CCC............."  # y=13
  - "CCC............."  # y=12
  - "CCC.....FFF....."  # y=11
  - "........FFF....."  # y=10
  - "........CCFF...."  # y=9
  - "........CCFF...."  # y=8
  - ".........FF....."  # y=7
  - ".........FF....."  # y=6
  - ".........FF....."  # y=5
  - "................"  # y=4
  - "................"  # y=3
  - "................"  # y=2
  - "..............LL"  # y=1
  - "..............LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [6, 4], data_mb: 10}
  - {cell: [14, 8], data_mb: 50}
  - {cell: [7, 7], data_mb: 10}
  - {cell: [2, 8], data_mb: 10}
  - {cell: [11, 2], data_mb: 10}
  - {cell: [14, 13], data_mb: 50}
  - {cell: [8, 14], data_mb: 50}
  - {cell: [15, 3], data_mb: 10}
  - {cell: [5, 12], data_mb: 10}
  - {cell: [10, 12], data_mb: 50}
  - {cell: [12, 6], data_mb: 10}
  - {cell: [0, 6], data_mb: 10}
jammers:
  - {cell: [9, 3]}
  - {cell: [8, 2]}
