# Hand-written test layout C (tests/planner/test_layouts.py): take-off in the north-east corner, landing in
# the south-east one; L-shaped no-fly and high-rise zones, a high-rise bar, a no-fly wall before landing.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: hand-c
map:
  - "..............TT"  # y=15
  - "..............TT"  # y=14
  - "...FFF....C....."  # y=13
  - "...F......C....."  # y=12
  - "...F......C....."  # y=11
  - "........BBBB...."  # y=10
  - "................"  # y=9
  - ".CC............."  # y=8
  - ".CC.....FF......"  # y=7
  - "........FF...CC."  # y=6
  - "....BBB.FF...CC."  # y=5
  - "....B..........."  # y=4
  - "................"  # y=3
  - "..........FFFF.."  # y=2
  - "..............LL"  # y=1
  - "..............LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [5, 12], data_mb: 50}
  - {cell: [12, 12], data_mb: 10}
  - {cell: [4, 9], data_mb: 50}
  - {cell: [11, 7], data_mb: 10}
  - {cell: [6, 3], data_mb: 50}
  - {cell: [2, 1], data_mb: 10}
  - {cell: [13, 4], data_mb: 10}
jammers:
  - {cell: [7, 10]}
  - {cell: [10, 5]}
