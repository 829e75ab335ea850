train:
  algo: tbh-ddpg
  scenario: random
  episodes: 600
  seed: 4
  backend: direct
  checkpoint_every: 50
  encoder_seed: 0
  tensorboard: false
  preset: default
  eval_every: 50
  eval_episodes: 2
  eval_scenario: ''
  init_from: many_nodes
config:
  uav:
    altitude_m: 30.0
    speed_mps: 20.0
    energy_max: 90.0
    rotorcraft:
      blade_profile_power_w: 79.85
      induced_power_w: 88.62
      rotor_tip_speed_mps: 120.0
      mean_induced_speed_mps: 4.03
      fuselage_drag_ratio: 0.6
      air_density_kgpm3: 1.225
      rotor_solidity: 0.05
      rotor_disk_area_m2: 0.503
  channel:
    node_tx_power_w: 0.1
    noise_psd_w_per_hz: 1.0e-17
    bandwidth_hz: 500000.0
    alpha_los: 2.27
    alpha_nlos: 3.64
    shadowing_var_los_db2: 2.0
    shadowing_var_nlos_db2: 5.0
    path_loss_factor: 10.0
    isotropic_gain: 1.0
    jammer_power_dbm_choices:
    - 10.0
    - 20.0
    - 30.0
    - 40.0
    - 50.0
    jammer_beamwidth_deg_choices:
    - 30.0
    - 60.0
    - 90.0
    jammer_layer_inr_db_max: 150.0
    delta_csi_db: 0.0
    delta_inf: 0.0
  field:
    growth_mb: 0.2
    storage_mb: 65.0
    threshold_mb: 0.001
  episode:
    d_cell_m: 20.0
    slots_per_period: 4
    randomize_start: false
  reward:
    collection_factor: 1.5
    loss_penalty: -1.0
    collision_penalty: -7.0
    return_factor: 10.0
    return_threshold: 10.0
    crash_factor_distance: -10.0
    crash_factor_constant: -100.0
  agent:
    batch_size: 128
    hidden_size: 128
    sac_lower_action_scale: 5.0
    upper_inputs: planner+field+land
    lower_inputs: nodes+risk
    lower_actor: per_node
    upper_actor: per_option_land_pooled
    upper_critic_input: softmax
    expert_episodes: 40
    upper_expert: field
    potential_horizons_slots:
    - 4.0
    - 8.0
    potential_normalised: true
    field_step_weight: 0.3
    field_move_cost: 0.02
    field_step_cap: 0.25
    field_return: best
    field_stay: true
    field_stay_check: band_split
    lower_expert_margin_mb: 0.1
    lower_expert_save: steady
    expert_flies_upper: false
    random_layout_nodes:
    - 3
    - 5
    - 7
    - 10
    - 12
    - 14
    - 20
    - 32
    upper:
      buffer_size: 30000
      gamma: 0.99
      tau: 0.005
      actor_lr: 0.001
      critic_lr: 0.0001
      exploration_noise: 0.5
      learning_starts: 1000
      noise_anneal_episodes: 200
      exploration_noise_final: 0.05
      expert_weight: 50.0
      expert_anneal_episodes: 0
      expert_weight_final: 0.0
      update_every: 8
    lower:
      buffer_size: 30000
      gamma: 0.995
      tau: 0.005
      actor_lr: 0.001
      critic_lr: 0.0001
      exploration_noise: 0.3
      learning_starts: 1000
      noise_anneal_episodes: 200
      exploration_noise_final: 0.05
      expert_weight: 50.0
      expert_anneal_episodes: 0
      expert_weight_final: 0.0
      update_every: 8
dims:
  upper_in: 199
  lower_in: 229
  num_nodes: 32
  num_slots: 4
torch: 2.13.0+cpu
