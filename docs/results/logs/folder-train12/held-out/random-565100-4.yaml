# Random layout 4 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(241556154, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-4
map:
  - "TT............LL"  # y=15
  - "TT............LL"  # y=14
  - ".CC..FF........."  # y=13
  - ".CC..FF........."  # y=12
  - ".BBB.FF........."  # y=11
  - ".BBB.CCC........"  # y=10
  - ".BBB.CCC........"  # y=9
  - "..BBB..........."  # y=8
  - "..BBB..........."  # y=7
  - "..BBB.BBB......."  # y=6
  - "......BBB...CC.."  # y=5
  - "......BBB...CC.."  # y=4
  - "............CC.."  # y=3
  - "................"  # y=2
  - "................"  # y=1
  - "................"  # y=0
iot_nodes:  # node 1 first
  - {cell: [5, 0], data_mb: 10}
  - {cell: [12, 1], data_mb: 50}
  - {cell: [0, 1], data_mb: 10}
  - {cell: [15, 2], data_mb: 50}
  - {cell: [1, 0], data_mb: 50}
  - {cell: [8, 15], data_mb: 50}
  - {cell: [9, 7], data_mb: 50}
  - {cell: [11, 1], data_mb: 50}
  - {cell: [5, 5], data_mb: 10}
  - {cell: [11, 4], data_mb: 50}
  - {cell: [11, 8], data_mb: 50}
  - {cell: [1, 4], data_mb: 50}
jammers:
  - {cell: [4, 4]}
  - {cell: [3, 4]}
