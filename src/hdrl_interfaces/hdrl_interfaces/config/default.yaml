# Default configuration: every parameter of the paper's Tables 2 and 4, and every choice MODEL.md
# makes beyond the paper.  Override per run with `--config FILE` and/or `--set section.key=value`.
# Unknown keys are errors.  Units are in the names (_m, _mps, _w, _hz, _mb, _db).

uav:                              # Table 2, MODEL.md 1 and 6
  altitude_m: 30.0                # H
  speed_mps: 20.0                 # v; one move = one cell = d_cell / v = 1 s flight period
  energy_max: 90.0                # E_max, normalised: one hover period costs 1, one move P(v)/P(0)
  rotorcraft:                     # eq. (7), Table 2
    blade_profile_power_w: 79.85  # P0
    induced_power_w: 88.62        # P1
    rotor_tip_speed_mps: 120.0    # u_tip
    mean_induced_speed_mps: 4.03  # v0
    fuselage_drag_ratio: 0.6      # d0
    air_density_kgpm3: 1.225      # rho
    rotor_solidity: 0.05          # s0
    rotor_disk_area_m2: 0.503     # A_r

channel:                          # Table 2, eqs. (1)-(5), MODEL.md 4
  node_tx_power_w: 0.1            # P_i
  noise_psd_w_per_hz: 1.0e-17     # S_N
  bandwidth_hz: 500000.0          # B = 0.5 MHz
  alpha_los: 2.27
  alpha_nlos: 3.64
  shadowing_var_los_db2: 2.0      # sigma^2_LoS
  shadowing_var_nlos_db2: 5.0     # sigma^2_NLoS
  path_loss_factor: 10.0          # MODEL.md 4: L = 10 * alpha * log10(d) + eta (eq. 1 omits the 10)
  isotropic_gain: 1.0             # G_s
  jammer_power_dbm_choices: [10.0, 20.0, 30.0, 40.0, 50.0]   # drawn per episode and jammer
  jammer_beamwidth_deg_choices: [30.0, 60.0, 90.0]           # drawn per episode and jammer
  jammer_layer_inr_db_max: 150.0  # observation jammer layer: INR (dB, over B) / this, clipped to [0, 1]
  delta_csi_db: 0.0               # robustness variant (4.2.8): max CSI error in dB; 0 = off
  delta_inf: 0.0                  # robustness variant: mean residual interference factor a; 0 = off

field:                            # Table 2
  growth_mb: 0.2                  # d_inc, per slot and node, after collection
  storage_mb: 65.0                # D_max; above it data is lost (counted)
  threshold_mb: 0.001             # xi of eq. (8)

episode:                          # MODEL.md 1-3
  d_cell_m: 20.0                  # cell side
  slots_per_period: 4             # M; slot length = d_cell / v / M = 0.25 s
  randomize_start: false          # MODEL.md 2: start on a random take-off cell instead of the one nearest the centre

reward:                           # Table 4, eqs. (10)-(16), MODEL.md 7
  collection_factor: 1.5          # epsilon_cen
  loss_penalty: -1.0              # r_ls, per node holding D_max after growth
  collision_penalty: -7.0         # r_csn
  return_factor: 10.0             # epsilon_re
  return_threshold: 10.0          # E_tsd
  crash_factor_distance: -10.0    # epsilon_ld1
  crash_factor_constant: -100.0   # epsilon_ld2

agent:                            # Table 4, MODEL.md 9
  batch_size: 128
  hidden_size: 128
  sac_lower_action_scale: 5.0     # TBH-SAC lower level: scores = scale * tanh(u), then softmax (our choice)
  upper:
    buffer_size: 30000            # U
    gamma: 0.99
    tau: 0.005                    # soft update epsilon, eq. (17)
    actor_lr: 0.0001
    critic_lr: 0.0001
    exploration_noise: 3.0        # N(0, 3^2) added to the 6 option scores
    learning_starts: 30000        # Algorithm 1: update once the buffer holds U transitions
  lower:
    buffer_size: 30000            # L
    gamma: 0.995
    tau: 0.00001
    actor_lr: 0.0001
    critic_lr: 0.0001
    exploration_noise: 1.0        # N(0, 1^2) added to the 7 bandwidth scores
    learning_starts: 30000
