# Parameters of the iot_field node (see uav_sim.yaml for the format and the shared keys).
iot_field:
  ros__parameters:
    scenario: "1"
    config: ""
    # overrides: ["channel.bandwidth_hz=350000"]
    marker_rate_hz: 2.0                 # re-publish markers while data changes (0 = only at reset)
    sinr_grid_range_db: [-50.0, 70.0]   # SINR range mapped to 0..100 in iot_field/sinr_map
