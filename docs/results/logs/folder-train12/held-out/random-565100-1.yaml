# Random layout 1 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(143209449, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-1
map:
  - "LL............TT"  # y=15
  - "LL............TT"  # y=14
  - ".........FFF...."  # y=13
  - ".........FFF...."  # y=12
  - "................"  # y=11
  - ".BBB............"  # y=10
  - ".BBB.........BB."  # y=9
  - ".BBB.........BB."  # y=8
  - "................"  # y=7
  - "................"  # y=6
  - "................"  # y=5
  - "......CC........"  # y=4
  - "......CC........"  # y=3
  - "......CC........"  # y=2
  - "................"  # y=1
  - "................"  # y=0
iot_nodes:  # node 1 first
  - {cell: [5, 1], data_mb: 10}
  - {cell: [13, 12], data_mb: 10}
  - {cell: [3, 11], data_mb: 50}
  - {cell: [15, 10], data_mb: 50}
  - {cell: [2, 3], data_mb: 10}
  - {cell: [13, 15], data_mb: 50}
  - {cell: [7, 8], data_mb: 50}
  - {cell: [3, 3], data_mb: 10}
  - {cell: [11, 6], data_mb: 50}
  - {cell: [5, 13], data_mb: 50}
  - {cell: [2, 4], data_mb: 50}
  - {cell: [2, 5], data_mb: 10}
jammers:
  - {cell: [9, 1]}
  - {cell: [1, 12]}
