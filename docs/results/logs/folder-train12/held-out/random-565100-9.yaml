# Random layout 9 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(229712470, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-9
map:
  - "LL.............."  # y=15
  - "LL.............."  # y=14
  - "................"  # y=13
  - "...BB..........."  # y=12
  - "...BB..........."  # y=11
  - "...BB....CCFF..."  # y=10
  - ".........CCFF..."  # y=9
  - "...........FF..."  # y=8
  - "...BBB.........."  # y=7
  - "...BBB.........."  # y=6
  - ".....CC........."  # y=5
  - ".....CC........."  # y=4
  - "................"  # y=3
  - "................"  # y=2
  - "TT.............."  # y=1
  - "TT.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [11, 7], data_mb: 50}
  - {cell: [7, 0], data_mb: 10}
  - {cell: [2, 1], data_mb: 10}
  - {cell: [2, 4], data_mb: 50}
  - {cell: [15, 15], data_mb: 50}
  - {cell: [2, 3], data_mb: 50}
  - {cell: [6, 2], data_mb: 10}
  - {cell: [12, 13], data_mb: 10}
  - {cell: [15, 8], data_mb: 50}
  - {cell: [6, 11], data_mb: 10}
  - {cell: [5, 9], data_mb: 10}
  - {cell: [8, 13], data_mb: 10}
jammers:
  - {cell: [4, 15]}
  - {cell: [13, 4]}
