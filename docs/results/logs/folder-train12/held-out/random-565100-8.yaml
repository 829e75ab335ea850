# Random layout 8 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(1134198240, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-8
map:
  - "LL.......FF....."  # y=15
  - "LL.......FF....."  # y=14
  - "................"  # y=13
  - "................"  # y=12
  - "................"  # y=11
  - "................"  # y=10
  - "................"  # y=9
  - ".......BBB......"  # y=8
  - ".......BBB...FFF"  # y=7
  - ".............FFF"  # y=6
  - ".............FFF"  # y=5
  - ".............FF."  # y=4
  - ".............FF."  # y=3
  - "................"  # y=2
  - "TT.............."  # y=1
  - "TT.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [7, 6], data_mb: 50}
  - {cell: [9, 1], data_mb: 10}
  - {cell: [10, 7], data_mb: 10}
  - {cell: [6, 9], data_mb: 10}
  - {cell: [2, 1], data_mb: 10}
  - {cell: [2, 7], data_mb: 50}
  - {cell: [0, 6], data_mb: 50}
  - {cell: [0, 9], data_mb: 10}
  - {cell: [5, 15], data_mb: 50}
  - {cell: [0, 10], data_mb: 50}
  - {cell: [3, 6], data_mb: 10}
  - {cell: [4, 9], data_mb: 10}
jammers:
  - {cell: [3, 15]}
  - {cell: [8, 9]}
