# Random layout 6 of `hdrl layouts --seed 777` (hdrl_planner.layouts):
# random_scenario_dict(1559833402) renamed; generator rules in the layouts module docstring.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: random-777-6
map:
  - "........FFF...LL"  # y=15
  - ".FFF....FFF...LL"  # y=14
  - ".FFF....FFFBBB.."  # y=13
  - "...........BBB.."  # y=12
  - "...BBB.........."  # y=11
  - "...BBB.........."  # y=10
  - "...BBB.........."  # y=9
  - "...........BB..."  # y=8
  - "...........BB..."  # y=7
  - "...........BB..."  # y=6
  - "....FFF....CC..."  # y=5
  - "....FFF....CC..."  # y=4
  - "....FFF........."  # y=3
  - "..BB............"  # y=2
  - "..BB..........TT"  # y=1
  - "..BB..........TT"  # y=0
iot_nodes:  # node 1 first
  - {cell: [7, 6], data_mb: 50}
  - {cell: [8, 2], data_mb: 50}
  - {cell: [14, 13], data_mb: 50}
  - {cell: [1, 15], data_mb: 10}
  - {cell: [3, 7], data_mb: 10}
  - {cell: [15, 7], data_mb: 10}
  - {cell: [14, 9], data_mb: 10}
jammers:
  - {cell: [8, 12]}
  - {cell: [0, 14]}
