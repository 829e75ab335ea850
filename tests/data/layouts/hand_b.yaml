# Hand-written test layout B (tests/planner/test_layouts.py): take-off in the south-west corner, landing in
# the south-east one; vertical no-fly walls, a high-rise hook, a wide communication block.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: hand-b
map:
  - "................"  # y=15
  - "..CCCCC........."  # y=14
  - "........F......."  # y=13
  - "..B.....F...BBB."  # y=12
  - "..B.....F...B..."  # y=11
  - "..B.....F...B..."  # y=10
  - "................"  # y=9
  - "....FFFF........"  # y=8
  - "...........CCC.."  # y=7
  - "...........CCC.."  # y=6
  - "..BB............"  # y=5
  - "..BB......F....."  # y=4
  - "..........F....."  # y=3
  - ".....C....F....."  # y=2
  - "TT...C........LL"  # y=1
  - "TT............LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [4, 12], data_mb: 10}
  - {cell: [10, 11], data_mb: 50}
  - {cell: [14, 10], data_mb: 50}
  - {cell: [6, 6], data_mb: 10}
  - {cell: [13, 4], data_mb: 50}
  - {cell: [7, 3], data_mb: 10}
  - {cell: [1, 8], data_mb: 50}
jammers:
  - {cell: [9, 14]}
  - {cell: [4, 2]}
