# Scenario 3 of the paper (Table 3); layout from MODEL.md section 2.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: scenario-3
map:
  - "..............TT"  # y=15
  - "..............TT"  # y=14
  - "................"  # y=13
  - "...CC..........."  # y=12
  - "...CC.....FFF..."  # y=11
  - "..........FFF..."  # y=10
  - "..........FFF..."  # y=9
  - "..FF...BB......."  # y=8
  - "..FF...BB......."  # y=7
  - "..FF...BB...BB.."  # y=6
  - "............BB.."  # y=5
  - "................"  # y=4
  - "..........CC...."  # y=3
  - "..........CC...."  # y=2
  - "LL.............."  # y=1
  - "LL.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [9, 13], data_mb: 10}
  - {cell: [8, 10], data_mb: 10}
  - {cell: [6, 3], data_mb: 10}
  - {cell: [5, 6], data_mb: 50}
  - {cell: [5, 10], data_mb: 50}
  - {cell: [9, 4], data_mb: 50}
  - {cell: [3, 2], data_mb: 50}
jammers:
  - {cell: [4, 4]}
  - {cell: [7, 12]}
