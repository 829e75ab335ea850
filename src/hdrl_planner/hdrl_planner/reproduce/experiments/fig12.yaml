# Fig. 12 of the paper (section 4.2.8): robustness to imperfect CSI and residual interference at
# B = 0.35 MHz, box plots of 100 episodes.
experiment: fig12
title: Robustness to imperfect CSI and residual interference
paper_item: Fig. 12
kind: robustness
order: 9
description: >-
  TBH-DDPG trained with the paper's reduced band B = 0.35 MHz under each condition
  (channel.delta_csi_db, channel.delta_inf; the robustness variant of MODEL.md 4). As in the paper,
  the box of a condition holds the rewards of its last training episodes (the paper: "100
  consecutive episodes in the stable convergence stage"); beside it, noise-free evaluation episodes
  of the trained model under the same condition. The condition without perturbation belongs to both
  panels.
train:
  algorithms: [tbh-ddpg]
  scenarios: ["1"]
  training_presets: [paper, default]
  overrides: [channel.bandwidth_hz=350000]
  variants:
    - {tag: base, label: "0", x: 0}
    - {tag: csi2, label: "2 dB", x: 2, group: csi, overrides: [channel.delta_csi_db=2]}
    - {tag: csi4, label: "4 dB", x: 4, group: csi, overrides: [channel.delta_csi_db=4]}
    - {tag: csi6, label: "6 dB", x: 6, group: csi, overrides: [channel.delta_csi_db=6]}
    - {tag: inf0.5, label: "0.5", x: 0.5, group: inf, overrides: [channel.delta_inf=0.5]}
    - {tag: inf1, label: "1", x: 1, group: inf, overrides: [channel.delta_inf=1]}
    - {tag: inf2, label: "2", x: 2, group: inf, overrides: [channel.delta_inf=2]}
reproduction:
  quick: {seeds: [0], episodes: {paper: 100, default: 60}, only: {variants: [base, csi6, inf2]}}
  full: {seeds: [0], episodes: {paper: 2500, default: 1500}}
evaluate:
  episodes: {quick: 20, full: 100}
paper:
  claims:
    - {text: "Increasing Delta_CSI from 0 to 6 dB gradually lowers the reward distribution (training episodes)", check: monotone, metric: train_median_reward, group: csi, direction: decreasing}
    - {text: "A larger Delta_INF lowers the median reward (training episodes)", check: monotone, metric: train_median_reward, group: inf, direction: decreasing}
    - {text: "Increasing Delta_CSI lowers the reward (noise-free evaluation)", check: monotone, metric: median_reward, group: csi, direction: decreasing}
    - {text: "A larger Delta_INF lowers the reward (noise-free evaluation)", check: monotone, metric: median_reward, group: inf, direction: decreasing}
  notes: >-
    The paper also finds that the spread of the rewards grows with Delta_CSI and that larger
    Delta_INF gives more low-reward episodes, while training stays stably convergent.
