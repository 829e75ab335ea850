# Random layout 0 of `hdrl layouts --seed 2026` (hdrl_planner.layouts):
# random_scenario_dict(171934624) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-2026-0
map:
  - "TT............LL"  # y=15
  - "TT............LL"  # y=14
  - ".......FF......."  # y=13
  - ".......FF......."  # y=12
  - "..............BB"  # y=11
  - ".........CCC..BB"  # y=10
  - "......CCCCCC..BB"  # y=9
  - "......CCCCCC...."  # y=8
  - "......CCC......."  # y=7
  - "................"  # y=6
  - "..FF............"  # y=5
  - "..FF............"  # y=4
  - "..FF............"  # y=3
  - "................"  # y=2
  - "................"  # y=1
  - "................"  # y=0
iot_nodes:  # node 1 first
  - {cell: [13, 4], data_mb: 50}
  - {cell: [5, 13], data_mb: 10}
  - {cell: [14, 4], data_mb: 10}
  - {cell: [5, 8], data_mb: 10}
  - {cell: [10, 13], data_mb: 10}
  - {cell: [10, 15], data_mb: 10}
  - {cell: [9, 4], data_mb: 50}
jammers:
  - {cell: [10, 7]}
  - {cell: [9, 12]}
