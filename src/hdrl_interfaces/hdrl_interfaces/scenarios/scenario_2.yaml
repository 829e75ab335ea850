# Scenario 2 of the paper (Table 3); layout from MODEL.md section 2.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: scenario-2
map:
  - "..............LL"  # y=15
  - "..FF..........LL"  # y=14
  - "..FF....CC......"  # y=13
  - "..FF....CC......"  # y=12
  - "............FFF."  # y=11
  - "............FFF."  # y=10
  - "............FFF."  # y=9
  - "....BB.........."  # y=8
  - "....BB.........."  # y=7
  - "................"  # y=6
  - "...........CC..."  # y=5
  - "...........CC..."  # y=4
  - "................"  # y=3
  - "......BB........"  # y=2
  - "TT....BB........"  # y=1
  - "TT.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [3, 10], data_mb: 50}
  - {cell: [6, 12], data_mb: 50}
  - {cell: [8, 10], data_mb: 10}
  - {cell: [7, 7], data_mb: 10}
  - {cell: [10, 9], data_mb: 50}
  - {cell: [9, 3], data_mb: 50}
  - {cell: [6, 5], data_mb: 10}
jammers:
  - {cell: [6, 9]}
  - {cell: [10, 7]}
