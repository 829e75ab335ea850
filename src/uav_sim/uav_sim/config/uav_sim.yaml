# Parameters of the uav_sim node (ROS 2 params-file format; `hdrl bringup` passes it as
# --params-file, after which its own options, e.g. --scenario, win as -p overrides).
# scenario / config / overrides must be the same in uav_sim.yaml, iot_field.yaml and planner.yaml
# (the planner checks a fingerprint of scenario + config at reset and refuses a mismatch).
uav_sim:
  ros__parameters:
    scenario: "1"          # 1, 2, 3 (built-in) or a scenario YAML path
    config: ""             # config YAML path ("" = the packaged default.yaml)
    # overrides: ["channel.bandwidth_hz=350000"]   # KEY=VALUE list; omit for none (ROS 2 params
    #                                               # files cannot give an empty list a type)
    viewer_rate_hz: 0.0    # re-publish pose and battery at this wall-clock rate (0 = only on events)
    path_rate_hz: 2.0      # publish uav/path at most this often (0 = every period)
    # At a session's first reset, wait (at most 3 s) until each topic of this node has this many
    # subscribers besides the planner (a bag recorder). `hdrl bringup` sets 1 (0 with --no-record).
    extra_subscribers: 0
    # At a session's first reset, wait (at most 3 s) until each topic of this node has this many
    # subscribers besides the planner (a bag recorder). `hdrl bringup` sets 1 (0 with --no-record).
    extra_subscribers: 0
