# Random layout 0 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(1271116404, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-0
map:
  - "LL.............."  # y=15
  - "LL.............."  # y=14
  - ".........BBB...."  # y=13
  - "...CCC...BBB...."  # y=12
  - "...CCC.........."  # y=11
  - "........BB......"  # y=10
  - "........BB......"  # y=9
  - "........BB......"  # y=8
  - "................"  # y=7
  - "................"  # y=6
  - "..............BB"  # y=5
  - "..............BB"  # y=4
  - "................"  # y=3
  - "...CCC.........."  # y=2
  - "...CCC........TT"  # y=1
  - "...CCC........TT"  # y=0
iot_nodes:  # node 1 first
  - {cell: [13, 13], data_mb: 10}
  - {cell: [2, 2], data_mb: 10}
  - {cell: [13, 15], data_mb: 50}
  - {cell: [11, 0], data_mb: 50}
  - {cell: [7, 4], data_mb: 50}
  - {cell: [13, 6], data_mb: 50}
  - {cell: [2, 5], data_mb: 10}
  - {cell: [10, 6], data_mb: 50}
  - {cell: [4, 7], data_mb: 10}
  - {cell: [9, 2], data_mb: 50}
  - {cell: [8, 15], data_mb: 10}
  - {cell: [6, 12], data_mb: 10}
jammers:
  - {cell: [1, 2]}
  - {cell: [2, 0]}
