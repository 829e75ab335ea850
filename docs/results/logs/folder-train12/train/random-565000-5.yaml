# Random layout 5 of `hdrl layouts --seed 565000 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(1352212556, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565000-5
map:
  - "LL.............."  # y=15
  - "LL.............."  # y=14
  - "................"  # y=13
  - "................"  # y=12
  - "...........BBB.."  # y=11
  - "......BBB..BBBCC"  # y=10
  - "......BBB..BBBCC"  # y=9
  - "................"  # y=8
  - "................"  # y=7
  - "..BBB..CC......."  # y=6
  - "..BBB..CC.....BB"  # y=5
  - "..BBB.........BB"  # y=4
  - "................"  # y=3
  - "................"  # y=2
  - "TT.............."  # y=1
  - "TT.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [12, 15], data_mb: 50}
  - {cell: [13, 3], data_mb: 50}
  - {cell: [8, 8], data_mb: 50}
  - {cell: [8, 13], data_mb: 50}
  - {cell: [5, 2], data_mb: 10}
  - {cell: [14, 11], data_mb: 10}
  - {cell: [9, 2], data_mb: 10}
  - {cell: [10, 2], data_mb: 10}
  - {cell: [5, 5], data_mb: 50}
  - {cell: [6, 5], data_mb: 10}
  - {cell: [12, 0], data_mb: 50}
  - {cell: [11, 14], data_mb: 10}
jammers:
  - {cell: [9, 4]}
  - {cell: [10, 15]}
