# Random layout 7 of `hdrl layouts --seed 777` (hdrl_planner.layouts):
# random_scenario_dict(1169273724) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-777-7
map:
  - "..............TT"  # y=15
  - ".....BBB......TT"  # y=14
  - ".....BBB........"  # y=13
  - ".....BBB........"  # y=12
  - "......CC........"  # y=11
  - "......CC........"  # y=10
  - "......CC......BB"  # y=9
  - "..............BB"  # y=8
  - "................"  # y=7
  - "................"  # y=6
  - "....CCC........."  # y=5
  - "....CCC........."  # y=4
  - "................"  # y=3
  - "........BBB....."  # y=2
  - "LL......BBB....."  # y=1
  - "LL......BBB....."  # y=0
iot_nodes:  # node 1 first
  - {cell: [0, 11], data_mb: 50}
  - {cell: [13, 1], data_mb: 50}
  - {cell: [10, 3], data_mb: 50}
  - {cell: [12, 11], data_mb: 10}
  - {cell: [1, 4], data_mb: 50}
  - {cell: [9, 5], data_mb: 10}
  - {cell: [14, 11], data_mb: 10}
jammers:
  - {cell: [11, 15]}
  - {cell: [1, 13]}
