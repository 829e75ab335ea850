# Random layout 3 of `hdrl layouts --seed 777` (hdrl_planner.layouts):
# random_scenario_dict(180983134) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-777-3
map:
  - "TT..........FFLL"  # y=15
  - "TT..........FFLL"  # y=14
  - ".FF............."  # y=13
  - ".FF............."  # y=12
  - "................"  # y=11
  - ".....FF........."  # y=10
  - ".....FF........."  # y=9
  - "..............FF"  # y=8
  - "..............FF"  # y=7
  - ".....FFF........"  # y=6
  - ".....FFF........"  # y=5
  - "................"  # y=4
  - "................"  # y=3
  - "................"  # y=2
  - "................"  # y=1
  - "................"  # y=0
iot_nodes:  # node 1 first
  - {cell: [9, 13], data_mb: 50}
  - {cell: [9, 1], data_mb: 10}
  - {cell: [3, 5], data_mb: 50}
  - {cell: [3, 4], data_mb: 10}
  - {cell: [0, 7], data_mb: 50}
  - {cell: [3, 13], data_mb: 10}
  - {cell: [7, 3], data_mb: 10}
jammers:
  - {cell: [12, 11]}
  - {cell: [8, 6]}
