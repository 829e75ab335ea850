# Random layout 3 of `hdrl layouts --seed 565200 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(624659031, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565200-3
map:
  - "................"  # y=15
  - "................"  # y=14
  - "................"  # y=13
  - "..........BBB..."  # y=12
  - "..........BBB..."  # y=11
  - "..........BBB..."  # y=10
  - ".....FF.....CCC."  # y=9
  - ".....FF.....CCC."  # y=8
  - ".....FF........."  # y=7
  - "........CCC....."  # y=6
  - "........CCC....."  # y=5
  - "................"  # y=4
  - "................"  # y=3
  - "..........FFF..."  # y=2
  - "LL........FFF.TT"  # y=1
  - "LL............TT"  # y=0
iot_nodes:  # node 1 first
  - {cell: [3, 6], data_mb: 50}
  - {cell: [1, 6], data_mb: 50}
  - {cell: [15, 7], data_mb: 10}
  - {cell: [12, 15], data_mb: 10}
  - {cell: [0, 11], data_mb: 50}
  - {cell: [6, 5], data_mb: 10}
  - {cell: [9, 2], data_mb: 50}
  - {cell: [2, 4], data_mb: 10}
  - {cell: [7, 0], data_mb: 10}
  - {cell: [15, 12], data_mb: 50}
  - {cell: [2, 5], data_mb: 10}
  - {cell: [11, 5], data_mb: 50}
jammers:
  - {cell: [10, 15]}
  - {cell: [4, 8]}
