# Random layout 4 of `hdrl layouts --seed 565000 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(1180678322, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565000-4
map:
  - "..............TT"  # y=15
  - "..........BBB.TT"  # y=14
  - "...FFF....BBB..."  # y=13
  - "...FFFCCC.BBB..."  # y=12
  - "......CCC......."  # y=11
  - "......CCC......."  # y=10
  - ".......BB......."  # y=9
  - "....FFFBB......."  # y=8
  - "....FFF........."  # y=7
  - "....FFF....CCC.."  # y=6
  - "...........CCC.."  # y=5
  - "...........CCC.."  # y=4
  - "....BBB........."  # y=3
  - "....BBB....BB..."  # y=2
  - "....BBB....BB.LL"  # y=1
  - "...........BB.LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [1, 11], data_mb: 50}
  - {cell: [2, 12], data_mb: 10}
  - {cell: [9, 3], data_mb: 50}
  - {cell: [2, 15], data_mb: 10}
  - {cell: [0, 12], data_mb: 50}
  - {cell: [13, 9], data_mb: 50}
  - {cell: [15, 7], data_mb: 50}
  - {cell: [0, 0], data_mb: 10}
  - {cell: [13, 15], data_mb: 50}
  - {cell: [13, 12], data_mb: 50}
  - {cell: [4, 11], data_mb: 10}
  - {cell: [6, 14], data_mb: 10}
jammers:
  - {cell: [13, 2]}
  - {cell: [1, 1]}
