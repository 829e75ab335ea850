# Fig. 7 of the paper (section 4.2.2): trajectory, cumulative data per node and the bandwidth
# ratio per 12 slots of each trained algorithm on scenario 1.
experiment: fig7
title: Trajectories, cumulative data per node and bandwidth ratios
paper_item: Fig. 7
kind: trajectories
order: 2
description: >-
  The first seed's model of each algorithm (the Fig. 6 trials) flies one noise-free episode on
  scenario 1 (the first evaluation seed); the rows show its trajectory, the data collected from each
  node after every communication slot and the bandwidth shares averaged over blocks of slots (the
  paper averages every 12 slots).
train:
  algorithms: [tbh-ddpg, tbjn-ddpg, tbh-sac, tdma-ddpg]
  scenarios: ["1"]
  training_presets: [paper, default]
reproduction:
  quick: {seeds: [0], episodes: {paper: 100, default: 60}}
  full: {seeds: [0], episodes: {paper: 2500, default: 1500}}
evaluate:
  episodes: {quick: 1, full: 5}
  trace: true
  keep_actors: true
  metrics: false
paper:
  claims:
    - {text: "Under TBH-DDPG the UAV completes the task (lands without collisions)", check: landed, algorithm: tbh-ddpg}
    - {text: "Under TBJN-DDPG the UAV completes the task (lands without collisions)", check: landed, algorithm: tbjn-ddpg}
  notes: >-
    The paper describes the figure in words: under TBH-DDPG and TBJN-DDPG the UAV first collects
    from nodes 1, 2, 3 and 5 (close, much data), then from 4, 6 and 7 as it moves to the centre, and
    finally gives the spare band to the far nodes; TBH-SAC favours nodes with much data over near
    ones; TDMA-DDPG converges to a suboptimal policy.
