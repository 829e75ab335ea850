# Parameters of the planner node (see uav_sim.yaml for the format and the shared keys).
planner:
  ros__parameters:
    scenario: "1"
    config: ""
    # overrides: ["channel.bandwidth_hz=350000"]
    seed: 0                  # episode seed (jammer draw, shadowing, random policy)
    policy: "greedy"         # hover, random, greedy, learned or package.module:factory
    model_path: ""           # trained actors for policy "learned", or a shipped model's name ("" = the shipped planner)
    real_time_factor: 1.0    # 1 = wall-clock pace (1 s per flight period), 0 = as fast as lockstep allows
    step_timeout_s: 5.0      # max wait for a node's answer to one step
    startup_timeout_s: 30.0  # max wait for uav_sim and iot_field to come up
    # Before the first reset, wait until every lockstep and mission topic (/clock, mission/*, uav/cmd/*,
    # iot_field/cmd/*, the nodes' replies) has this many subscribers besides the planner and the
    # simulator nodes, so that a bag recorder gets the mission from its first message.  `hdrl bringup`
    # sets it to 1 (its recorder) and to 0 with --no-record.
    extra_subscribers: 0
    linger_s: 1.0            # stay up this long after mission/summary, s (late subscribers of the latched summary)
    # What the planner runs itself instead of waiting for the nodes (every reply is checked against
    # it, bit for bit): "field" (the splits; the flight and the channels come from the nodes),
    # "none" (nothing: nodes with their own UAV or field model) or "all" (docs/ROS_GRAPH.md).
    mirror: "field"
