# Written by `hdrl reproduce --calibrate` (hdrl_planner.reproduce.compute): seconds per training
# episode with both levels updating (learning_starts 200), one trial at a time on one torch thread,
# and seconds per noise-free evaluation episode.  Do not edit by hand; rerun the calibration.
measured: '2026-12-15'
cpu_count: 2
load_average:
- 3.71
- 3.24
episodes: 8
learning_starts: 200
reference_s_per_episode:
  greedy: 0.0539
  oracle: 0.0815
rates:
- training_preset: default
  algo: tbh-ddpg
  hidden: 128
  train_s_per_episode: 1.688
  eval_s_per_episode: 0.183
- training_preset: default
  algo: tbh-ddpg
  hidden: 256
  train_s_per_episode: 2.961
  eval_s_per_episode: 0.225
- training_preset: default
  algo: tbh-ddpg
  hidden: 512
  train_s_per_episode: 6.903
  eval_s_per_episode: 0.373
- training_preset: default
  algo: tbh-ddpg
  hidden: 1024
  train_s_per_episode: 21.443
  eval_s_per_episode: 0.552
- training_preset: default
  algo: tbh-sac
  hidden: 128
  train_s_per_episode: 1.305
  eval_s_per_episode: 0.186
- training_preset: default
  algo: tbjn-ddpg
  hidden: 128
  train_s_per_episode: 0.433
  eval_s_per_episode: 0.055
- training_preset: default
  algo: tbjn-ddpg
  hidden: 256
  train_s_per_episode: 0.532
  eval_s_per_episode: 0.058
- training_preset: default
  algo: tbjn-ddpg
  hidden: 512
  train_s_per_episode: 1.103
  eval_s_per_episode: 0.06
- training_preset: default
  algo: tbjn-ddpg
  hidden: 1024
  train_s_per_episode: 3.18
  eval_s_per_episode: 0.094
- training_preset: default
  algo: tdma-ddpg
  hidden: 128
  train_s_per_episode: 0.319
  eval_s_per_episode: 0.054
- training_preset: paper
  algo: tbh-ddpg
  hidden: 128
  train_s_per_episode: 1.028
  eval_s_per_episode: 0.162
- training_preset: paper
  algo: tbh-ddpg
  hidden: 256
  train_s_per_episode: 1.457
  eval_s_per_episode: 0.187
- training_preset: paper
  algo: tbh-ddpg
  hidden: 512
  train_s_per_episode: 2.763
  eval_s_per_episode: 0.22
- training_preset: paper
  algo: tbh-ddpg
  hidden: 1024
  train_s_per_episode: 8.28
  eval_s_per_episode: 0.36
- training_preset: paper
  algo: tbh-sac
  hidden: 128
  train_s_per_episode: 1.332
  eval_s_per_episode: 0.192
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 128
  train_s_per_episode: 0.405
  eval_s_per_episode: 0.051
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 256
  train_s_per_episode: 0.625
  eval_s_per_episode: 0.058
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 512
  train_s_per_episode: 1.352
  eval_s_per_episode: 0.072
- training_preset: paper
  algo: tbjn-ddpg
  hidden: 1024
  train_s_per_episode: 4.213
  eval_s_per_episode: 0.082
- training_preset: paper
  algo: tdma-ddpg
  hidden: 128
  train_s_per_episode: 0.346
  eval_s_per_episode: 0.06
