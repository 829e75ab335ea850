# Fig. 6 of the paper (section 4.2.1): reward training curves, each algorithm run five times.
# Loaded by hdrl_planner.reproduce.spec; the format is in that module's docstring.
experiment: fig6
title: Reward training curves
paper_item: Fig. 6
kind: curves
order: 1
description: >-
  The four algorithms trained on scenario 1 with several seeds each, for both training presets. The
  curve is the mean over the seeds of each run's moving average of the training reward; the band is
  the mean plus and minus half a standard deviation across the seeds (the paper shades "the mean plus
  and minus 50% of the variance", which in reward units we read as spread). Convergence follows the
  rule stated at the top of this page.
train:
  algorithms: [tbh-ddpg, tbjn-ddpg, tbh-sac, tdma-ddpg]
  scenarios: ["1"]
  training_presets: [paper, default]
reproduction:
  quick: {seeds: [0], episodes: {paper: 100, default: 60}}
  # The paper's TBJN-DDPG converges in 2100-2400 episodes in this figure, so the paper preset runs 2500.
  full: {seeds: [0, 1, 2, 3, 4], episodes: {paper: 2500, default: 1500}}
evaluate:
  episodes: {quick: 5, full: 20}
  settings: [{label: "scenario 1, B = 0.5 MHz"}]
paper:
  values:
    - {algorithm: tbh-ddpg, reward: 1009.91, converged: [1100, 1400], text: "converges within 1100-1400 episodes; reward from Table 5 (hidden 128)"}
    - {algorithm: tbjn-ddpg, reward: 846.57, converged: [2100, 2400], text: "converges within 2100-2400 episodes; reward from Table 5 (hidden 128)"}
    - {algorithm: tbh-sac, text: "slightly lower reward than TBH-DDPG and TBJN-DDPG, convergence about as fast as TBH-DDPG"}
    - {algorithm: tdma-ddpg, text: "converges to a suboptimal reward"}
  claims:
    - {text: "TBH-DDPG converges faster than TBJN-DDPG (midpoints 1250 and 2250: 44.44% faster)", check: order, metric: converged_episode, algorithm: tbh-ddpg, other: tbjn-ddpg, direction: less}
    - {text: "TBH-DDPG ends above TBJN-DDPG (hidden 128)", check: order, metric: final_reward, algorithm: tbh-ddpg, other: tbjn-ddpg, direction: greater}
    - {text: "TBH-SAC ends slightly below TBH-DDPG", check: order, metric: final_reward, algorithm: tbh-sac, other: tbh-ddpg, direction: less}
    - {text: "TDMA-DDPG converges to the lowest reward of the four", check: lowest, metric: final_reward, algorithm: tdma-ddpg}
  notes: >-
    The paper does not give the number of training episodes of Fig. 6; its TBJN-DDPG convergence
    range ends at episode 2400, so the full preset trains the paper preset beyond that. The default
    preset (imitation of the experts, annealed noise) converges early, so it trains for fewer.
