# Hand-written test layout A (tests/planner/test_layouts.py): take-off in the south-east corner, landing in
# the north-west one; long no-fly walls, an L-shaped high-rise, thin communication strips.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: hand-a
map:
  - "LL.............."  # y=15
  - "LL.....CCCC....."  # y=14
  - "................"  # y=13
  - "...B............"  # y=12
  - "...B.....FFFFFF."  # y=11
  - "...BBB.........."  # y=10
  - "................"  # y=9
  - "FFFFFF....C....."  # y=8
  - "..........C....."  # y=7
  - "..........C..BB."  # y=6
  - "....CC.......BB."  # y=5
  - "....CC.........."  # y=4
  - "................"  # y=3
  - ".........FFF...."  # y=2
  - "..............TT"  # y=1
  - "..............TT"  # y=0
iot_nodes:  # node 1 first
  - {cell: [1, 10], data_mb: 50}
  - {cell: [7, 12], data_mb: 10}
  - {cell: [13, 13], data_mb: 50}
  - {cell: [6, 6], data_mb: 10}
  - {cell: [12, 8], data_mb: 50}
  - {cell: [2, 3], data_mb: 10}
  - {cell: [8, 1], data_mb: 50}
jammers:
  - {cell: [8, 9]}
  - {cell: [3, 6]}
