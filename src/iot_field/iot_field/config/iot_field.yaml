# Parameters of the iot_field node (see uav_sim.yaml for the format and the shared keys).
iot_field:
  ros__parameters:
    scenario: "1"
    config: ""
    # overrides: ["channel.bandwidth_hz=350000"]
    marker_rate_hz: 2.0                 # re-publish markers while data changes (0 = only at reset)
    sinr_grid_range_db: [-50.0, 70.0]   # SINR range mapped to 0..100 in iot_field/sinr_map
    # At a session's first reset, wait (at most 3 s) until each topic of this node has this many
    # subscribers besides the planner (a bag recorder). `hdrl bringup` sets 1 (0 with --no-record).
    extra_subscribers: 0
    # At a session's first reset, wait (at most 3 s) until each topic of this node has this many
    # subscribers besides the planner (a bag recorder). `hdrl bringup` sets 1 (0 with --no-record).
    extra_subscribers: 0
