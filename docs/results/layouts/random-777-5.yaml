# Random layout 5 of `hdrl layouts --seed 777` (hdrl_planner.layouts):
# random_scenario_dict(393001805) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-777-5
map:
  - "................"  # y=15
  - "................"  # y=14
  - "................"  # y=13
  - "................"  # y=12
  - "..CC.....FF....."  # y=11
  - "..CC..CC.FF....."  # y=10
  - "..CC..CC.CCC...."  # y=9
  - "......CC.CCC...."  # y=8
  - "FF...CC........."  # y=7
  - "FF...CC........."  # y=6
  - ".CCC.CC........."  # y=5
  - ".CCC............"  # y=4
  - ".CCC............"  # y=3
  - "................"  # y=2
  - "TT............LL"  # y=1
  - "TT............LL"  # y=0
iot_nodes:  # node 1 first
  - {cell: [14, 10], data_mb: 10}
  - {cell: [7, 6], data_mb: 10}
  - {cell: [13, 0], data_mb: 50}
  - {cell: [6, 3], data_mb: 50}
  - {cell: [1, 15], data_mb: 50}
  - {cell: [8, 2], data_mb: 50}
  - {cell: [3, 2], data_mb: 10}
jammers:
  - {cell: [13, 3]}
  - {cell: [11, 2]}
