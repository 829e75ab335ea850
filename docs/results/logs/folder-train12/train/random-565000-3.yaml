# Random layout 3 of `hdrl layouts --seed 565000 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(276429820, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565000-3
map:
  - "...........FF..."  # y=15
  - ".........FFFF..."  # y=14
  - ".........FF....."  # y=13
  - "................"  # y=12
  - "................"  # y=11
  - "................"  # y=10
  - "................"  # y=9
  - ".CCC.......FF..."  # y=8
  - ".CCC.......FF..."  # y=7
  - ".CCC.......FF..."  # y=6
  - "................"  # y=5
  - "................"  # y=4
  - ".......BBBCCC..."  # y=3
  - ".......BBBCCC..."  # y=2
  - "TT............LL"  # y=1
  - "TT............LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [3, 2], data_mb: 10}
  - {cell: [13, 12], data_mb: 10}
  - {cell: [4, 11], data_mb: 10}
  - {cell: [14, 4], data_mb: 50}
  - {cell: [11, 1], data_mb: 50}
  - {cell: [9, 10], data_mb: 10}
  - {cell: [13, 6], data_mb: 10}
  - {cell: [5, 0], data_mb: 10}
  - {cell: [5, 10], data_mb: 50}
  - {cell: [6, 14], data_mb: 10}
  - {cell: [5, 11], data_mb: 50}
  - {cell: [9, 7], data_mb: 50}
jammers:
  - {cell: [3, 10]}
  - {cell: [7, 6]}
