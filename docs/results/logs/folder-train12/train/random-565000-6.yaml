# Random layout 6 of `hdrl layouts --seed 565000 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(1282661389, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565000-6
map:
  - "LL..FF.........."  # y=15
  - "LL..FF.......CC."  # y=14
  - ".............CC."  # y=13
  - ".............CC."  # y=12
  - "................"  # y=11
  - ".........FF....."  # y=10
  - ".........FF....."  # y=9
  - "................"  # y=8
  - "...CC.FFF..FFF.."  # y=7
  - "...CC.FFF..FFF.."  # y=6
  - "........FFFFFF.."  # y=5
  - "........FFF....."  # y=4
  - "........FFF.CC.."  # y=3
  - "............CC.."  # y=2
  - "TT.............."  # y=1
  - "TT.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [11, 8], data_mb: 50}
  - {cell: [15, 11], data_mb: 50}
  - {cell: [2, 7], data_mb: 10}
  - {cell: [13, 4], data_mb: 10}
  - {cell: [5, 0], data_mb: 50}
  - {cell: [6, 3], data_mb: 10}
  - {cell: [5, 9], data_mb: 50}
  - {cell: [8, 13], data_mb: 50}
  - {cell: [2, 4], data_mb: 10}
  - {cell: [9, 0], data_mb: 50}
  - {cell: [11, 15], data_mb: 10}
  - {cell: [2, 8], data_mb: 50}
jammers:
  - {cell: [2, 11]}
  - {cell: [6, 8]}
