# Table 5 of the paper (section 4.2.6): hidden layer sizes of the non-hierarchical TBJN-DDPG and
# the hierarchical TBH-DDPG.
experiment: table5
title: Impact of the hidden layer size
paper_item: Table 5
kind: hidden
order: 7
description: >-
  TBJN-DDPG and TBH-DDPG trained on scenario 1 with the hidden sizes of the paper's table
  (agent.hidden_size; Table 4's size is the preset's own, so those trials are Fig. 6's). Average
  reward: the final moving average of the training reward, mean over the seeds, and the noise-free
  evaluation beside it; converged: the range of the seeds' convergence episodes. Saved size and
  actor FLOPs: hdrl_planner.learning.cost at the paper's input sizes (MODEL.md 8).
train:
  algorithms: [tbjn-ddpg, tbh-ddpg]
  scenarios: ["1"]
  training_presets: [paper, default]
  variants:
    - {tag: h1024, label: "1024", x: 1024, overrides: [agent.hidden_size=1024]}
    - {tag: h512, label: "512", x: 512, overrides: [agent.hidden_size=512]}
    - {tag: h256, label: "256", x: 256, overrides: [agent.hidden_size=256]}
    - {tag: h128, label: "128", x: 128}
reproduction:
  quick: {seeds: [0], episodes: {paper: 100, default: 60}, only: {variants: [h512, h256, h128]}}
  full: {seeds: [0, 1, 2, 3, 4], episodes: {paper: 2500, default: 1500}}
evaluate:
  episodes: {quick: 5, full: 20}
paper:
  values:
    - {algorithm: tbjn-ddpg, variant: h1024, reward: 1010.45, converged: [2100, 2400], saved_size: 91856566, actor_flops: 2865152}
    - {algorithm: tbjn-ddpg, variant: h512, reward: 970.31, converged: [2100, 2400], saved_size: 37584566, actor_flops: 1170432}
    - {algorithm: tbjn-ddpg, variant: h256, reward: 916.41, converged: [1900, 2200], saved_size: 16740022, actor_flops: 519680}
    - {algorithm: tbjn-ddpg, variant: h128, reward: 846.57, converged: [2000, 2300], saved_size: 7890486, actor_flops: 243456}
    - {algorithm: tbh-ddpg, variant: h1024, reward: 1020.44, converged: [1300, 1600], saved_size: 181991448, actor_flops: 14202880}
    - {algorithm: tbh-ddpg, variant: h512, reward: 1018.45, converged: [1200, 1500], saved_size: 74274456, actor_flops: 5790720}
    - {algorithm: tbh-ddpg, variant: h256, reward: 1013.79, converged: [1200, 1500], saved_size: 32999064, actor_flops: 2567680}
    - {algorithm: tbh-ddpg, variant: h128, reward: 1009.91, converged: [1100, 1400], saved_size: 15506968, actor_flops: 1201920}
  claims:
    - {text: "TBH-DDPG converges faster than TBJN-DDPG at every hidden size (1100-1600 against 1900-2400 episodes)", check: order, metric: converged_episode, algorithm: tbh-ddpg, other: tbjn-ddpg, direction: less}
    - {text: "TBH-DDPG reaches a higher average reward than TBJN-DDPG at every hidden size", check: order, metric: final_reward, algorithm: tbh-ddpg, other: tbjn-ddpg, direction: greater}
    - {text: "TBH-DDPG with 128 hidden units needs 58.05% fewer actor FLOPs than TBJN-DDPG with 1024 (the sizes of similar rewards)", check: cost_ratio, metric: actor_flops, algorithm: tbh-ddpg, variant: h128, other: tbjn-ddpg, other_variant: h1024}
    - {text: "TBH-DDPG with 128 hidden units saves a network about 6 times smaller than TBJN-DDPG with 1024", check: cost_ratio, metric: checkpoint_bytes, algorithm: tbh-ddpg, variant: h128, other: tbjn-ddpg, other_variant: h1024}
  notes: >-
    The paper's "saved network size (bit)" matches the byte size of a full DDPG training checkpoint
    (networks, targets and Adam moments: 16 bytes per parameter) at its input sizes, not bits
    (README, Model choices; hdrl_planner.learning.cost). Its FLOP columns are multiply-accumulates of
    the actors' linear layers per flight period (TBH: upper once, lower four times) and are
    reproduced exactly at its input sizes.
