# Scenario 1 with 3 IoT nodes, for Fig. 11 (hdrl reproduce): written by
# hdrl_planner.reproduce.plan.write_node_sets from layouts.node_count_scenario_dict(scenario 1, 3, seed 11);
# the rule is in the layouts module docstring. Do not edit: tests/test_reproduce.py compares this file with the generator.
# Rows are north to south (first row is y = 15), columns west to east (x = 0..15).
# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.
name: scenario-1-nodes3
description: "scenario-1 with 3 IoT nodes (hdrl_planner.layouts.node_count_scenario_dict, seed 11)"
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
jammers:
  - {cell: [6, 4]}
  - {cell: [10, 7]}
