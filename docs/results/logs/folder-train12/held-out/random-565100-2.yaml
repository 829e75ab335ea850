# Random layout 2 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(549188552, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-2
map:
  - ".....CCC......TT"  # y=15
  - ".....CCC......TT"  # y=14
  - ".........FFF...."  # y=13
  - ".........FFF...."  # y=12
  - ".........FFF.CCC"  # y=11
  - ".............CCC"  # y=10
  - ".............CCC"  # y=9
  - "................"  # y=8
  - "................"  # y=7
  - "................"  # y=6
  - "......BBB......."  # y=5
  - "......BBB......."  # y=4
  - "......BBB......."  # y=3
  - ".CCC............"  # y=2
  - ".CCC..........LL"  # y=1
  - ".CCC..........LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [11, 3], data_mb: 10}
  - {cell: [1, 9], data_mb: 10}
  - {cell: [3, 15], data_mb: 10}
  - {cell: [7, 0], data_mb: 10}
  - {cell: [2, 14], data_mb: 10}
  - {cell: [2, 15], data_mb: 50}
  - {cell: [3, 4], data_mb: 50}
  - {cell: [9, 14], data_mb: 10}
  - {cell: [9, 2], data_mb: 50}
  - {cell: [9, 5], data_mb: 50}
  - {cell: [3, 12], data_mb: 10}
  - {cell: [4, 12], data_mb: 10}
jammers:
  - {cell: [9, 15]}
  - {cell: [0, 0]}
