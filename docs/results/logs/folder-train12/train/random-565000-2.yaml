# Random layout 2 of `hdrl layouts --seed 565000 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(150148386, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565000-2
map:
  - "..............TT"  # y=15
  - "CCC...........TT"  # y=14
  - "CCC............."  # y=13
  - "..FFF..........."  # y=12
  - "..FFF..........."  # y=11
  - "..FFF..........."  # y=10
  - "................"  # y=9
  - "....CCC........."  # y=8
  - "....CCC........."  # y=7
  - "...FFF.........."  # y=6
  - "...FFF.........."  # y=5
  - "...FFF.........."  # y=4
  - "................"  # y=3
  - "............FFF."  # y=2
  - "LL..........FFF."  # y=1
  - "LL..........FFF."  # y=0
iot_nodes:  # node 1 first
  - {cell: [4, 9], data_mb: 50}
  - {cell: [6, 13], data_mb: 10}
  - {cell: [10, 13], data_mb: 50}
  - {cell: [12, 12], data_mb: 50}
  - {cell: [14, 13], data_mb: 10}
  - {cell: [1, 8], data_mb: 10}
  - {cell: [9, 1], data_mb: 10}
  - {cell: [8, 7], data_mb: 10}
  - {cell: [12, 9], data_mb: 10}
  - {cell: [11, 4], data_mb: 50}
  - {cell: [5, 10], data_mb: 10}
  - {cell: [7, 13], data_mb: 50}
jammers:
  - {cell: [1, 6]}
  - {cell: [1, 11]}
