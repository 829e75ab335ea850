# Random layout 1 of `hdrl layouts --seed 565000 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(740381438, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565000-1
map:
  - "LL...FFF........"  # y=15
  - "LL...FFF........"  # y=14
  - ".....FFF........"  # y=13
  - "................"  # y=12
  - "................"  # y=11
  - "........FFF....."  # y=10
  - "........FFF....."  # y=9
  - "................"  # y=8
  - "................"  # y=7
  - "................"  # y=6
  - ".........FF....."  # y=5
  - ".........FF....."  # y=4
  - "........CCC....."  # y=3
  - "........CCC....."  # y=2
  - "..............TT"  # y=1
  - "..............TT"  # y=0
iot_nodes:  # node 1 first
  - {cell: [13, 2], data_mb: 50}
  - {cell: [2, 11], data_mb: 50}
  - {cell: [15, 11], data_mb: 50}
  - {cell: [8, 12], data_mb: 50}
  - {cell: [0, 2], data_mb: 10}
  - {cell: [9, 1], data_mb: 50}
  - {cell: [1, 7], data_mb: 10}
  - {cell: [0, 12], data_mb: 10}
  - {cell: [12, 10], data_mb: 10}
  - {cell: [14, 5], data_mb: 50}
  - {cell: [7, 0], data_mb: 50}
  - {cell: [12, 3], data_mb: 50}
jammers:
  - {cell: [13, 4]}
  - {cell: [0, 6]}
