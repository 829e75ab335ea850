# Written by `hdrl reproduce --calibrate` (hdrl_planner.reproduce.compute): seconds per training
# episode with both levels updating (learning_starts 200), one trial at a time on one torch thread,
# and seconds per noise-free evaluation episode.  Do not edit by hand; rerun the calibration.
measured: '2026-12-24'
cpu_count: 2
load_average:
- 1.59
- 1.65
episodes: 8
learning_starts: 200
reference_s_per_episode:
  greedy: 0.102
  oracle: 0.5775
rates:
- training_preset: default
  algo: tbh-ddpg
  hidden: 128
  train_s_per_episode: 0.501
  eval_s_per_episode: 0.187
- training_preset: default
  algo: tbh-ddpg
  hidden: 256
  train_s_per_episode: 0.622
  eval_s_per_episode: 0.209
- training_preset: default
  algo: tbh-ddpg
  hidden: 512
  train_s_per_episode: 1.332
  eval_s_per_episode: 0.307
- training_preset: default
  algo: tbh-ddpg
  hidden: 1024
  train_s_per_episode: 4.367
  eval_s_per_episode: 0.512
- training_preset: default
  algo: tbh-sac
  hidden: 128
  train_s_per_episode: 0.464
  eval_s_per_episode: 0.182
- training_preset: default
  algo: tbjn-ddpg
  hidden: 128
  train_s_per_episode: 0.309
  eval_s_per_episode: 0.125
- training_preset: default
  algo: tbjn-ddpg
  hidden: 256
  train_s_per_episode: 0.376
  eval_s_per_episode: 0.124
- training_preset: default
  algo: tbjn-ddpg
  hidden: 512
  train_s_per_episode: 0.542
  eval_s_per_episode: 0.16
- training_preset: default
  algo: tbjn-ddpg
  hidden: 1024
  train_s_per_episode: 1.094
  eval_s_per_episode: 0.177
- training_preset: default
  algo: tdma-ddpg
  hidden: 128
  train_s_per_episode: 0.314
  eval_s_per_episode: 0.129
- training_preset: paper
  algo: tbh-ddpg
  hidden: 128
  train_s_per_episode: 1.385
  eval_s_per_episode: 0.236
- training_preset: paper
  algo: tbh-ddpg
  hidden: 256
  train_s_per_episode: 2.395
  eval_s_per_episode: 0.228
- training_preset: paper
  algo: tbh-ddpg
  hidden: 512
  train_s_per_episode: 4.096
  eval_s_per_episode: 0.394
- training_preset: paper
  algo: tbh-ddpg
  hidden: 1024
  train_s_per_episode: 10.349
  eval_s_per_episode: 0.294
- training_preset: paper
  algo: tbh-sac
  hidden: 128
  train_s_per_episode: 1.723
  eval_s_per_episode: 0.209
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 128
  train_s_per_episode: 0.511
  eval_s_per_episode: 0.08
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 256
  train_s_per_episode: 0.853
  eval_s_per_episode: 0.073
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 512
  train_s_per_episode: 1.764
  eval_s_per_episode: 0.081
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 1024
  train_s_per_episode: 5.165
  eval_s_per_episode: 0.096
- training_preset: paper
  algo: tdma-ddpg
  hidden: 128
  train_s_per_episode: 0.514
  eval_s_per_episode: 0.089
