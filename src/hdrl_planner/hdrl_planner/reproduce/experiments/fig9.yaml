# Fig. 9 of the paper (section 4.2.4): mean collisions over 500 tests per scenario and algorithm.
experiment: fig9
title: Mean collisions over 500 tests, per scenario and algorithm
paper_item: Fig. 9
kind: collisions
order: 4
description: >-
  Each algorithm is trained on each scenario (per-scenario models; the scenario-1 ones are the
  seed-0 trials of Fig. 6) and tested noise-free on the scenario it was trained on.
train:
  algorithms: [tbh-ddpg, tbjn-ddpg, tbh-sac, tdma-ddpg]
  scenarios: ["1", "2", "3"]
  training_presets: [paper, default]
reproduction:
  quick: {seeds: [0], episodes: {paper: 100, default: 60}}
  full: {seeds: [0], episodes: {paper: 2500, default: 1500}}
evaluate:
  episodes: {quick: 20, full: 500}
  metrics: true
paper:
  values:
    - {algorithm: tbh-ddpg, collisions_at_most: 0, text: "avoids collisions and completes the task in every scenario"}
    - {algorithm: tbjn-ddpg, collisions_at_most: 0, text: "avoids collisions and completes the task in every scenario"}
    - {algorithm: tbh-sac, collisions_below: 1, text: "a few collisions, fewer than 1 on average"}
    - {algorithm: tdma-ddpg, collisions_below: 1, text: "a few collisions, fewer than 1 on average"}
  claims:
    - {text: "TBH-DDPG has no collisions in any scenario", check: at_most, metric: collisions, algorithm: tbh-ddpg, value: 0}
    - {text: "TBJN-DDPG has no collisions in any scenario", check: at_most, metric: collisions, algorithm: tbjn-ddpg, value: 0}
    - {text: "TBH-SAC has fewer than 1 collision on average", check: below, metric: collisions, algorithm: tbh-sac, value: 1}
    - {text: "TDMA-DDPG has fewer than 1 collision on average", check: below, metric: collisions, algorithm: tdma-ddpg, value: 1}
