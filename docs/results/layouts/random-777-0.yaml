# Random layout 0 of `hdrl layouts --seed 777` (hdrl_planner.layouts):
# random_scenario_dict(1895974828) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-777-0
map:
  - "..............TT"  # y=15
  - "..............TT"  # y=14
  - "..BBB..........."  # y=13
  - "..BBB..........."  # y=12
  - ".....CC........."  # y=11
  - ".....CC........."  # y=10
  - ".....CC........."  # y=9
  - "......FFF....FF."  # y=8
  - ".CCBBBFFF....FF."  # y=7
  - ".CCBBB.........."  # y=6
  - "................"  # y=5
  - "................"  # y=4
  - "................"  # y=3
  - "................"  # y=2
  - "LL.............."  # y=1
  - "LL.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [7, 14], data_mb: 50}
  - {cell: [8, 15], data_mb: 10}
  - {cell: [6, 2], data_mb: 50}
  - {cell: [2, 14], data_mb: 10}
  - {cell: [5, 2], data_mb: 10}
  - {cell: [8, 14], data_mb: 50}
  - {cell: [8, 2], data_mb: 50}
jammers:
  - {cell: [0, 5]}
  - {cell: [13, 4]}
