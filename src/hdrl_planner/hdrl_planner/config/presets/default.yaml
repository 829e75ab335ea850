# Preset "default" (`hdrl train`, or `--preset default`): the best settings we measured.  Each key
# below is a documented config option (README, "Learning: presets"); remove a line to fall back to
# the paper's value (config/presets/paper.yaml keeps Table 4 and Algorithm 1 exactly).
agent:
  upper_inputs: planner+field+land  # moves to L, energy margin, per-move and per-node features (no CNN maps),
                                  # per-move change of the distance-discounted potential, scaled (the field rule's terms),
                                  # land-now flag (planner+scaled+land with climb: the previous default; planner+reach+land
                                  # with reach: tried, worse; docs/LEARNER.md)
  lower_inputs: nodes+risk        # per-node remaining data, this slot's CSI and the storage / data caps
  lower_actor: per_node           # one network scores every node (equivariant in the node order)
  upper_actor: per_option_land    # one network scores every move (equivariant in the move direction);
                                  # the land option's own inputs hold the land-now flag
  upper_critic_input: softmax     # the upper critic sees softmax(scores) (paper: the raw scores, which drifted to ~3e5)
  expert_episodes: 40             # the first 40 episodes are flown by the experts (demonstrations)
  upper_expert: field             # label the upper level with the field rule (learnable from the inputs)
  potential_horizons_slots: [4.0, 8.0]  # the collection potential: mean over T = 4 and 8 slots (paper: n/a; 16)
  field_step_weight: 0.3          # the field gains plus 0.3 x each move's one-step change of the potential
  field_return: best              # the way home: the shortest move with the largest field gain
  lower_expert_margin_mb: 0.1     # the lower label saves a node at the cap to 0.1 Mb below D_max
                                  # (these four, 2026-12-22: at least greedy on all 36 unseen layouts, 3 seeds; README)
  field_stay: true                # the field rule hovers where hovering until the return empties every node (README)
  field_stay_check: band_split    # ... each node with its own share of the band (paper: n/a; full_band: in turn, README)
  lower_expert_save: steady       # the lower label picks the nodes it saves as if each held D_max - margin (README)
  potential_normalised: true      # the potential divided by its maximum over the cells (band-limited layouts, README)
  field_move_cost: 0.02           # the field rule's charge per move, in normalised potential (paper: n/a; 0.01 raw)
  field_step_cap: 0.25            # the step term clipped to +-0.25 move costs: it orders tied moves only (README)
  upper:
    learning_starts: 1000         # paper: 30000 (first update at episode ~344)
    update_every: 8               # paper: 1 (an update after every flight period); same scores, 1/3 of the time
    actor_lr: 0.001               # paper: 1e-4 (the imitation term learns 10x faster)
    exploration_noise: 0.5        # paper: 3.0 (changed 22% of the options at the end)
    noise_anneal_episodes: 200
    exploration_noise_final: 0.05
    expert_weight: 50.0           # cross-entropy toward the expert's option (DAgger labels)
  lower:
    learning_starts: 1000
    update_every: 8
    tau: 0.005                    # paper: 1e-5 (30% of the target weights never moved)
    actor_lr: 0.001
    exploration_noise: 0.3
    noise_anneal_episodes: 200
    exploration_noise_final: 0.05
    expert_weight: 50.0           # cross-entropy toward the reward-aware split
