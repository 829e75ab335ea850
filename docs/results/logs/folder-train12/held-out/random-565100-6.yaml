# Random layout 6 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(2082536661, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-6
map:
  - "................"  # y=15
  - "................"  # y=14
  - "................"  # y=13
  - ".....BB........."  # y=12
  - ".....BB........."  # y=11
  - ".....BBB........"  # y=10
  - ".....BBB........"  # y=9
  - "................"  # y=8
  - "....CC.....BB..."  # y=7
  - "....CC.....BB..."  # y=6
  - "....CC.....BB..."  # y=5
  - "............FFF."  # y=4
  - "...FFF......FFF."  # y=3
  - "...FFF......BB.."  # y=2
  - "LL.FFF....FFBBTT"  # y=1
  - "LL........FFBBTT"  # y=0
iot_nodes:  # node 1 first
  - {cell: [4, 14], data_mb: 10}
  - {cell: [5, 13], data_mb: 50}
  - {cell: [3, 9], data_mb: 50}
  - {cell: [9, 2], data_mb: 50}
  - {cell: [2, 15], data_mb: 50}
  - {cell: [0, 3], data_mb: 10}
  - {cell: [6, 2], data_mb: 10}
  - {cell: [10, 6], data_mb: 50}
  - {cell: [2, 14], data_mb: 10}
  - {cell: [10, 9], data_mb: 10}
  - {cell: [2, 4], data_mb: 10}
  - {cell: [12, 11], data_mb: 10}
jammers:
  - {cell: [12, 8]}
  - {cell: [6, 1]}
