# Random layout 2 of `hdrl layouts --seed 777` (hdrl_planner.layouts):
# random_scenario_dict(851260367) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-777-2
map:
  - "TT.............."  # y=15
  - "TT.............."  # y=14
  - "................"  # y=13
  - "................"  # y=12
  - "................"  # y=11
  - "FF............BB"  # y=10
  - "FF.......FFF..BB"  # y=9
  - "FF.BBB...FFF..BB"  # y=8
  - "...BBB.........."  # y=7
  - "...BBB.........."  # y=6
  - "................"  # y=5
  - "................"  # y=4
  - "...........FFF.."  # y=3
  - "...........FFF.."  # y=2
  - "LL.........FFF.."  # y=1
  - "LL.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [6, 12], data_mb: 10}
  - {cell: [6, 9], data_mb: 50}
  - {cell: [9, 14], data_mb: 50}
  - {cell: [5, 10], data_mb: 50}
  - {cell: [4, 14], data_mb: 50}
  - {cell: [1, 4], data_mb: 50}
  - {cell: [9, 11], data_mb: 50}
jammers:
  - {cell: [14, 12]}
  - {cell: [13, 13]}
