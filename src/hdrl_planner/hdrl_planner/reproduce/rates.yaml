# Written by `hdrl reproduce --calibrate` (hdrl_planner.reproduce.compute): seconds per training
# episode with both levels updating (learning_starts 200), one trial at a time on one torch thread,
# and seconds per noise-free evaluation episode.  Do not edit by hand; rerun the calibration.
measured: '2026-12-20'
cpu_count: 2
load_average:
- 0.92
- 1.01
episodes: 8
learning_starts: 200
reference_s_per_episode:
  greedy: 0.0759
  oracle: 0.2472
rates:
- training_preset: default
  algo: tbh-ddpg
  hidden: 128
  train_s_per_episode: 0.33
  eval_s_per_episode: 0.148
- training_preset: default
  algo: tbh-ddpg
  hidden: 256
  train_s_per_episode: 0.394
  eval_s_per_episode: 0.131
- training_preset: default
  algo: tbh-ddpg
  hidden: 512
  train_s_per_episode: 0.816
  eval_s_per_episode: 0.141
- training_preset: default
  algo: tbh-ddpg
  hidden: 1024
  train_s_per_episode: 2.617
  eval_s_per_episode: 0.365
- training_preset: default
  algo: tbh-sac
  hidden: 128
  train_s_per_episode: 0.262
  eval_s_per_episode: 0.091
- training_preset: default
  algo: tbjn-ddpg
  hidden: 128
  train_s_per_episode: 0.108
  eval_s_per_episode: 0.032
- training_preset: default
  algo: tbjn-ddpg
  hidden: 256
  train_s_per_episode: 0.143
  eval_s_per_episode: 0.031
- training_preset: default
  algo: tbjn-ddpg
  hidden: 512
  train_s_per_episode: 0.225
  eval_s_per_episode: 0.031
- training_preset: default
  algo: tbjn-ddpg
  hidden: 1024
  train_s_per_episode: 0.53
  eval_s_per_episode: 0.038
- training_preset: default
  algo: tdma-ddpg
  hidden: 128
  train_s_per_episode: 0.064
  eval_s_per_episode: 0.036
- training_preset: paper
  algo: tbh-ddpg
  hidden: 128
  train_s_per_episode: 0.734
  eval_s_per_episode: 0.109
- training_preset: paper
  algo: tbh-ddpg
  hidden: 256
  train_s_per_episode: 1.398
  eval_s_per_episode: 0.095
- training_preset: paper
  algo: tbh-ddpg
  hidden: 512
  train_s_per_episode: 3.318
  eval_s_per_episode: 0.157
- training_preset: paper
  algo: tbh-ddpg
  hidden: 1024
  train_s_per_episode: 9.411
  eval_s_per_episode: 0.18
- training_preset: paper
  algo: tbh-sac
  hidden: 128
  train_s_per_episode: 1.289
  eval_s_per_episode: 0.113
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 128
  train_s_per_episode: 0.476
  eval_s_per_episode: 0.054
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 256
  train_s_per_episode: 0.869
  eval_s_per_episode: 0.038
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 512
  train_s_per_episode: 1.659
  eval_s_per_episode: 0.044
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 1024
  train_s_per_episode: 4.322
  eval_s_per_episode: 0.066
- training_preset: paper
  algo: tdma-ddpg
  hidden: 128
  train_s_per_episode: 0.373
  eval_s_per_episode: 0.065
