# Random layout 4 of `hdrl layouts --seed 777` (hdrl_planner.layouts):
# random_scenario_dict(2108920056) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-777-4
map:
  - "TT.............."  # y=15
  - "TT..CC........BB"  # y=14
  - "....CC........BB"  # y=13
  - "....CC........BB"  # y=12
  - "................"  # y=11
  - ".....CCC........"  # y=10
  - ".....CCC.CCC...."  # y=9
  - "...FFF...CCC...."  # y=8
  - "...FFF...CCC...."  # y=7
  - "......FF........"  # y=6
  - "......FF........"  # y=5
  - "............FFF."  # y=4
  - ".......FFF..FFF."  # y=3
  - ".......FFF......"  # y=2
  - "LL.............."  # y=1
  - "LL.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [3, 11], data_mb: 10}
  - {cell: [6, 1], data_mb: 50}
  - {cell: [14, 8], data_mb: 50}
  - {cell: [14, 9], data_mb: 50}
  - {cell: [12, 9], data_mb: 10}
  - {cell: [6, 2], data_mb: 50}
  - {cell: [10, 2], data_mb: 10}
jammers:
  - {cell: [5, 0]}
  - {cell: [11, 14]}
