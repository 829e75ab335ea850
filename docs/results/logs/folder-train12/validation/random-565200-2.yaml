# Random layout 2 of `hdrl layouts --seed 565200 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(571144170, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565200-2
map:
  - "..............TT"  # y=15
  - "..............TT"  # y=14
  - "................"  # y=13
  - "..CCBBB.CC......"  # y=12
  - "..CCBBB.CC......"  # y=11
  - "..CC....CC......"  # y=10
  - "................"  # y=9
  - "................"  # y=8
  - "..CC............"  # y=7
  - "..CC............"  # y=6
  - "..CC............"  # y=5
  - "................"  # y=4
  - "................"  # y=3
  - "................"  # y=2
  - "LL.............."  # y=1
  - "LL.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [8, 2], data_mb: 50}
  - {cell: [7, 9], data_mb: 10}
  - {cell: [12, 9], data_mb: 10}
  - {cell: [0, 9], data_mb: 10}
  - {cell: [3, 1], data_mb: 10}
  - {cell: [8, 6], data_mb: 10}
  - {cell: [4, 15], data_mb: 10}
  - {cell: [11, 15], data_mb: 50}
  - {cell: [10, 5], data_mb: 10}
  - {cell: [5, 0], data_mb: 50}
  - {cell: [4, 13], data_mb: 10}
  - {cell: [15, 6], data_mb: 10}
jammers:
  - {cell: [6, 10]}
  - {cell: [11, 12]}
