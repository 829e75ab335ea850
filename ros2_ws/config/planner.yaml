# Parameters of the planner node (see uav_sim.yaml for the format and the shared keys).
planner:
  ros__parameters:
    scenario: "1"
    config: ""
    # overrides: ["channel.bandwidth_hz=350000"]
    seed: 0                  # episode seed (jammer draw, shadowing, random policy)
    policy: "greedy"         # hover, random, greedy, learned or package.module:factory
    model_path: ""           # trained actors for policy "learned" ("" = the shipped model)
    real_time_factor: 1.0    # 1 = wall-clock pace (1 s per flight period), 0 = as fast as lockstep allows
    step_timeout_s: 5.0      # max wait for a node's answer to one step
    startup_timeout_s: 30.0  # max wait for uav_sim and iot_field to come up
