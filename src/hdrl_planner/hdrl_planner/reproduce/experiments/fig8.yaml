# Fig. 8 of the paper (section 4.2.3): data loss against the data growth per communication slot.
experiment: fig8
title: Data loss against data growth per slot
paper_item: Fig. 8
kind: loss_vs_growth
order: 3
description: >-
  The scenario-1 models of Fig. 6 (all seeds) are evaluated noise-free with the data growth per slot
  d_inc set to each value below (field.growth_mb; trained at Table 2's value). The paper does not say whether
  it retrained per growth value; we evaluate the trained models, which isolates the policy's
  bandwidth allocation (TDMA gives the whole band to one node per slot).
train:
  algorithms: [tbh-ddpg, tbjn-ddpg, tbh-sac, tdma-ddpg]
  scenarios: ["1"]
  training_presets: [paper, default]
reproduction:
  quick: {seeds: [0], episodes: {paper: 100, default: 60}}
  full: {seeds: [0, 1, 2, 3, 4], episodes: {paper: 2500, default: 1500}}
evaluate:
  episodes: {quick: 3, full: 20}
  metrics: false
  settings:
    - {label: "d_inc = 0.1 Mb", x: 0.1, overrides: [field.growth_mb=0.1]}
    - {label: "d_inc = 0.2 Mb", x: 0.2, overrides: [field.growth_mb=0.2]}
    - {label: "d_inc = 0.3 Mb", x: 0.3, overrides: [field.growth_mb=0.3]}
    - {label: "d_inc = 0.4 Mb", x: 0.4, overrides: [field.growth_mb=0.4]}
    - {label: "d_inc = 0.5 Mb", x: 0.5, overrides: [field.growth_mb=0.5]}
paper:
  claims:
    - {text: "The data loss of TDMA-DDPG increases significantly with the data growth per slot", check: monotone, metric: lost_mb, algorithm: tdma-ddpg, direction: increasing}
    - {text: "TDMA-DDPG loses the most data (the others keep it low by serving several nodes per slot)", check: highest, metric: lost_mb, algorithm: tdma-ddpg}
