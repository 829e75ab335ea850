# Random layout 5 of `hdrl layouts --seed 565100 --nodes 12` (hdrl_planner.layouts):
# random_scenario_dict(820900063, num_nodes=12) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-565100-5
map:
  - "LL............CC"  # y=15
  - "LL............CC"  # y=14
  - "..FFF.........CC"  # y=13
  - "..FFF..........."  # y=12
  - "................"  # y=11
  - "................"  # y=10
  - "................"  # y=9
  - ".FFF............"  # y=8
  - ".FFF............"  # y=7
  - "................"  # y=6
  - "................"  # y=5
  - "................"  # y=4
  - "................"  # y=3
  - ".....BB........."  # y=2
  - "TT...BB.FFF....."  # y=1
  - "TT......FFF....."  # y=0
iot_nodes:  # node 1 first
  - {cell: [13, 10], data_mb: 10}
  - {cell: [7, 15], data_mb: 50}
  - {cell: [4, 7], data_mb: 50}
  - {cell: [7, 14], data_mb: 10}
  - {cell: [15, 11], data_mb: 50}
  - {cell: [6, 9], data_mb: 50}
  - {cell: [7, 12], data_mb: 50}
  - {cell: [15, 1], data_mb: 10}
  - {cell: [12, 4], data_mb: 50}
  - {cell: [10, 7], data_mb: 50}
  - {cell: [0, 13], data_mb: 50}
  - {cell: [14, 3], data_mb: 50}
jammers:
  - {cell: [2, 14]}
  - {cell: [12, 15]}
