# Random layout 0 of `hdrl layouts --seed 565200 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(1839933672, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565200-0
map:
  - "FFF............."  # y=15
  - "FFF............."  # y=14
  - "FFF............."  # y=13
  - "............BBB."  # y=12
  - "........FF..BBB."  # y=11
  - "........FF......"  # y=10
  - "........FF......"  # y=9
  - ".......FF...FF.."  # y=8
  - ".......FF...FF.."  # y=7
  - "................"  # y=6
  - "..........CC...."  # y=5
  - "..........CC...."  # y=4
  - "..CC............"  # y=3
  - "..CC....BBB....."  # y=2
  - "TTCC....BBB...LL"  # y=1
  - "TT......BBB...LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [9, 15], data_mb: 50}
  - {cell: [2, 0], data_mb: 10}
  - {cell: [14, 3], data_mb: 50}
  - {cell: [7, 14], data_mb: 50}
  - {cell: [3, 15], data_mb: 50}
  - {cell: [14, 9], data_mb: 50}
  - {cell: [2, 6], data_mb: 50}
  - {cell: [3, 7], data_mb: 10}
  - {cell: [1, 8], data_mb: 10}
  - {cell: [8, 6], data_mb: 50}
  - {cell: [5, 14], data_mb: 10}
  - {cell: [6, 8], data_mb: 50}
jammers:
  - {cell: [3, 9]}
  - {cell: [13, 14]}
