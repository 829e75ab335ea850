# Random layout 1 of `hdrl layouts --seed 565200 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(894660228, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565200-1
map:
  - "LL............CC"  # y=15
  - "LL............CC"  # y=14
  - "................"  # y=13
  - "................"  # y=12
  - "................"  # y=11
  - "................"  # y=10
  - "................"  # y=9
  - "................"  # y=8
  - "................"  # y=7
  - "........CCC....."  # y=6
  - "........CCC....."  # y=5
  - "..............CC"  # y=4
  - "..........CCC.CC"  # y=3
  - "..........CCC.CC"  # y=2
  - "TT........CCC..."  # y=1
  - "TT.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [10, 15], data_mb: 10}
  - {cell: [8, 12], data_mb: 50}
  - {cell: [3, 11], data_mb: 50}
  - {cell: [5, 0], data_mb: 50}
  - {cell: [11, 9], data_mb: 10}
  - {cell: [7, 13], data_mb: 10}
  - {cell: [14, 9], data_mb: 10}
  - {cell: [1, 4], data_mb: 50}
  - {cell: [3, 0], data_mb: 10}
  - {cell: [13, 9], data_mb: 50}
  - {cell: [1, 3], data_mb: 10}
  - {cell: [13, 7], data_mb: 50}
jammers:
  - {cell: [7, 2]}
  - {cell: [3, 3]}
