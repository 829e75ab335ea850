# Random layout 7 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(1141273972, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-7
map:
  - "................"  # y=15
  - "................"  # y=14
  - ".....CC........."  # y=13
  - ".....CC........."  # y=12
  - ".....CC........."  # y=11
  - "................"  # y=10
  - "...FFF.........."  # y=9
  - "...FFF.........."  # y=8
  - "................"  # y=7
  - "................"  # y=6
  - "..FFF..........."  # y=5
  - "..FFF..........."  # y=4
  - "..FFF......FFF.."  # y=3
  - "......FFF..FFF.."  # y=2
  - "TT....FFF..FFFLL"  # y=1
  - "TT............LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [1, 3], data_mb: 50}
  - {cell: [2, 13], data_mb: 10}
  - {cell: [11, 10], data_mb: 10}
  - {cell: [13, 14], data_mb: 10}
  - {cell: [5, 7], data_mb: 10}
  - {cell: [14, 9], data_mb: 10}
  - {cell: [1, 14], data_mb: 10}
  - {cell: [11, 12], data_mb: 50}
  - {cell: [10, 3], data_mb: 10}
  - {cell: [11, 14], data_mb: 50}
  - {cell: [7, 0], data_mb: 10}
  - {cell: [8, 15], data_mb: 50}
jammers:
  - {cell: [0, 4]}
  - {cell: [12, 15]}
