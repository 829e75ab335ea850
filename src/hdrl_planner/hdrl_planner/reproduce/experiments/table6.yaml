# Table 6 of the paper (section 4.2.7): soft update, exploration noise and discount factor ablations
# of TBH-DDPG.
experiment: table6
title: Impact of the key hyper-parameters on TBH-DDPG
paper_item: Table 6
kind: ablation
order: 8
description: >-
  TBH-DDPG on scenario 1 with the upper and lower values of each row (agent.upper.* and
  agent.lower.*; the proposed row is the preset itself, so its trials are Fig. 6's). For the default
  preset the rows replace the preset's own values (its noise is annealed from the row's value).
train:
  algorithms: [tbh-ddpg]
  scenarios: ["1"]
  training_presets: [paper, default]
  variants:
    - {tag: proposed, label: "proposed"}
    - {tag: tau-large, label: "tau 0.01 / 0.0001", group: tau, overrides: [agent.upper.tau=0.01, agent.lower.tau=0.0001]}
    - {tag: tau-small, label: "tau 0.001 / 0.000001", group: tau, overrides: [agent.upper.tau=0.001, agent.lower.tau=0.000001]}
    - {tag: noise-low, label: "noise 1 / 0.5", group: noise, overrides: [agent.upper.exploration_noise=1, agent.lower.exploration_noise=0.5]}
    - {tag: noise-high, label: "noise 5 / 2", group: noise, overrides: [agent.upper.exploration_noise=5, agent.lower.exploration_noise=2]}
    - {tag: gamma-low, label: "gamma 0.9 / 0.9", group: gamma, overrides: [agent.upper.gamma=0.9, agent.lower.gamma=0.9]}
    - {tag: gamma-high, label: "gamma 0.999 / 0.999", group: gamma, overrides: [agent.upper.gamma=0.999, agent.lower.gamma=0.999]}
reproduction:
  quick: {seeds: [0], episodes: {paper: 100, default: 60}}
  full: {seeds: [0, 1, 2, 3, 4], episodes: {paper: 2500, default: 1500}}
evaluate:
  episodes: {quick: 5, full: 20}
paper:
  values:
    - {variant: proposed, reward: 1009.91, converged: [1100, 1400]}
    - {variant: tau-large, reward: 944.35, converged: [1200, 1500]}
    - {variant: tau-small, reward: 1014.75, converged: [1900, 2100]}
    - {variant: noise-low, reward: 900.67, converged: [1600, 1900]}
    - {variant: noise-high, reward: 1015.16, converged: [1600, 1900]}
    - {variant: gamma-low, reward: 1003.91, converged: [1100, 1400]}
    - {variant: gamma-high, reward: 1010.20, converged: [1400, 1700]}
  claims:
    - {text: "A larger tau lowers the average reward", check: order, metric: final_reward, variant: tau-large, other_variant: proposed, direction: less}
    - {text: "A smaller tau delays convergence", check: order, metric: converged_episode, variant: tau-small, other_variant: proposed, direction: greater}
    - {text: "Too little exploration noise lowers the reward", check: order, metric: final_reward, variant: noise-low, other_variant: proposed, direction: less}
    - {text: "Too much exploration noise delays convergence", check: order, metric: converged_episode, variant: noise-high, other_variant: proposed, direction: greater}
    - {text: "A smaller gamma slightly lowers the reward", check: order, metric: final_reward, variant: gamma-low, other_variant: proposed, direction: less}
    - {text: "A larger gamma delays convergence", check: order, metric: converged_episode, variant: gamma-high, other_variant: proposed, direction: greater}
