# Random layout 3 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(12751079, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-3
map:
  - "LL.........CCC.."  # y=15
  - "LL.........CCC.."  # y=14
  - "....BBB........."  # y=13
  - "....BBB...BBB..."  # y=12
  - ".......BBBBBB..."  # y=11
  - ".......BBB......"  # y=10
  - ".......BBB.CCC.."  # y=9
  - "...........CCC.."  # y=8
  - "..FF.......CCC.."  # y=7
  - "..FF............"  # y=6
  - "................"  # y=5
  - ".CCC............"  # y=4
  - ".CCC...CCC......"  # y=3
  - ".CCC...CCC......"  # y=2
  - "TT.............."  # y=1
  - "TT.............."  # y=0
iot_nodes:  # node 1 first
  - {cell: [9, 4], data_mb: 50}
  - {cell: [8, 5], data_mb: 50}
  - {cell: [10, 0], data_mb: 50}
  - {cell: [2, 1], data_mb: 10}
  - {cell: [0, 3], data_mb: 10}
  - {cell: [5, 9], data_mb: 10}
  - {cell: [8, 15], data_mb: 10}
  - {cell: [0, 5], data_mb: 10}
  - {cell: [4, 4], data_mb: 50}
  - {cell: [3, 1], data_mb: 50}
  - {cell: [12, 10], data_mb: 10}
  - {cell: [4, 0], data_mb: 50}
jammers:
  - {cell: [13, 3]}
  - {cell: [1, 11]}
