# Fig. 10 of the paper (section 4.2.4): TBH-DDPG trajectories on scenarios 2 and 3.
experiment: fig10
title: TBH-DDPG trajectories on scenarios 2 and 3
paper_item: Fig. 10
kind: trajectories
order: 5
description: >-
  The TBH-DDPG models trained on scenarios 2 and 3 (the Fig. 9 trials) fly one noise-free episode
  each (the first evaluation seed).
train:
  algorithms: [tbh-ddpg]
  scenarios: ["2", "3"]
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
    - {text: "TBH-DDPG avoids the obstacles and reaches the landing zone in scenarios 2 and 3", check: landed, algorithm: tbh-ddpg}
  notes: >-
    The paper adds that the trajectories approach the data-dense regions.
