# Fig. 11 of the paper (section 4.2.5): total data collected against the number of IoT nodes.
experiment: fig11
title: Total data collected against the number of IoT nodes
paper_item: Fig. 11
kind: nodes
order: 6
description: >-
  Every algorithm is retrained for each node count on scenario 1's map and jammers. The node sets
  come from the documented generator hdrl_planner.layouts.node_count_scenario_dict (its seed is
  hdrl_planner.reproduce.plan.NODE_SET_SEED): a set keeps scenario 1's first nodes in order and adds
  nodes on free cells, so the sets are nested and the set of scenario 1's own size is scenario 1
  itself (those trials are Fig. 6's). The files are in hdrl_planner/reproduce/scenarios/. The paper
  does not list its node counts; it names five as a small number.
train:
  algorithms: [tbh-ddpg, tbjn-ddpg, tbh-sac, tdma-ddpg]
  scenarios: ["1"]
  training_presets: [paper, default]
  variants:
    - {tag: n3, label: "3 nodes", nodes: 3, x: 3}
    - {tag: n5, label: "5 nodes", nodes: 5, x: 5}
    - {tag: n7, label: "7 nodes", nodes: 7, x: 7}
    - {tag: n9, label: "9 nodes", nodes: 9, x: 9}
    - {tag: n11, label: "11 nodes", nodes: 11, x: 11}
reproduction:
  quick: {seeds: [0], episodes: {paper: 100, default: 60}, only: {variants: [n5, n7, n9]}}
  full: {seeds: [0], episodes: {paper: 2500, default: 1500}}
evaluate:
  episodes: {quick: 3, full: 20}
  metrics: true
paper:
  claims:
    - {text: "The total data collected grows with the number of IoT nodes, for every algorithm", check: monotone, metric: collected_mb, direction: increasing}
    - {text: "TBH-DDPG collects more than TBH-SAC", check: order, metric: collected_mb, algorithm: tbh-ddpg, other: tbh-sac, direction: greater}
    - {text: "TBH-DDPG collects more than TDMA-DDPG", check: order, metric: collected_mb, algorithm: tbh-ddpg, other: tdma-ddpg, direction: greater}
  notes: >-
    The paper also finds TBH-DDPG nearly equal to TBJN-DDPG, and TDMA-DDPG comparable to the others
    with only five nodes (the UAV has time to visit them all), falling behind as nodes are added.
