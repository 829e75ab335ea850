# Random layout 1 of `hdrl layouts --seed 777` (hdrl_planner.layouts):
# random_scenario_dict(44718617) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-777-1
map:
  - "CCC............."  # y=15
  - "CCC......CCC...."  # y=14
  - ".........CCC..CC"  # y=13
  - ".........CCC..CC"  # y=12
  - "................"  # y=11
  - ".FFF............"  # y=10
  - ".FFF............"  # y=9
  - "...........BB..."  # y=8
  - ".CCC.......BB..."  # y=7
  - ".CCC.......BB..."  # y=6
  - ".CCC.BB........."  # y=5
  - ".....BB........."  # y=4
  - ".....BB........."  # y=3
  - "....CCC........."  # y=2
  - "LL..CCC.......TT"  # y=1
  - "LL..CCC.......TT"  # y=0
iot_nodes:  # node 1 first
  - {cell: [8, 4], data_mb: 50}
  - {cell: [13, 5], data_mb: 10}
  - {cell: [9, 0], data_mb: 50}
  - {cell: [1, 2], data_mb: 50}
  - {cell: [8, 9], data_mb: 50}
  - {cell: [2, 12], data_mb: 10}
  - {cell: [10, 10], data_mb: 50}
jammers:
  - {cell: [8, 5]}
  - {cell: [6, 9]}
