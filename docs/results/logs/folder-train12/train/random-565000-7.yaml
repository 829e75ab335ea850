# Random layout 7 of `hdrl layouts --seed 565000 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(1837878916, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565000-7
map:
  - "BBB............."  # y=15
  - "BBB........BB..."  # y=14
  - "...........BB..."  # y=13
  - "................"  # y=12
  - "......FF........"  # y=11
  - "......FF........"  # y=10
  - "................"  # y=9
  - ".........FF....."  # y=8
  - "....FFF..FF....."  # y=7
  - "....FFF........."  # y=6
  - "BBB.FFF........."  # y=5
  - "BBB............."  # y=4
  - "BBB.FFF........."  # y=3
  - "....FFF...CC...."  # y=2
  - "TT........CC..LL"  # y=1
  - "TT........CC..LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [7, 6], data_mb: 50}
  - {cell: [1, 9], data_mb: 10}
  - {cell: [6, 8], data_mb: 50}
  - {cell: [3, 7], data_mb: 10}
  - {cell: [8, 12], data_mb: 50}
  - {cell: [12, 6], data_mb: 10}
  - {cell: [4, 9], data_mb: 10}
  - {cell: [11, 15], data_mb: 50}
  - {cell: [9, 15], data_mb: 50}
  - {cell: [0, 10], data_mb: 50}
  - {cell: [5, 9], data_mb: 50}
  - {cell: [12, 11], data_mb: 10}
jammers:
  - {cell: [1, 12]}
  - {cell: [8, 5]}
