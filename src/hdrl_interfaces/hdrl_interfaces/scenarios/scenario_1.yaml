# Scenario 1 of the paper (Table 3); layout from MODEL.md section 2.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: scenario-1
map:
  - "TT.............."  # y=15
  - "TT......FF......"  # y=14
  - "........FF..CC.."  # y=13
  - "..CC........CC.."  # y=12
  - "..CC............"  # y=11
  - "...........BB..."  # y=10
  - "...........BB..."  # y=9
  - ".......CC..BB..."  # y=8
  - ".......CC......."  # y=7
  - "................"  # y=6
  - "..BB.......FFF.."  # y=5
  - "..BB.......FFF.."  # y=4
  - "...........FFF.."  # y=3
  - "......CC........"  # y=2
  - "......CC......LL"  # y=1
  - "..............LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [4, 11], data_mb: 50}
  - {cell: [3, 8], data_mb: 50}
  - {cell: [5, 9], data_mb: 10}
  - {cell: [5, 6], data_mb: 10}
  - {cell: [7, 10], data_mb: 50}
  - {cell: [10, 4], data_mb: 50}
  - {cell: [8, 6], data_mb: 10}
jammers:
  - {cell: [6, 4]}
  - {cell: [10, 7]}
