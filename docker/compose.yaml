# One ROS 2 node per container on one DDS network: the deployment where the planner flies on
# the UAV (with uav_sim standing in for the vehicle) and the IoT field runs elsewhere.
#     docker compose -f docker/compose.yaml up --build      # Ctrl-C / `down` stops the recorder cleanly
# Bags and logs land in ./runs/<timestamp>/ of the repository.  See docker/README.md.
name: uav-hdrl

x-node: &node
  image: uav-hdrl:jazzy
  init: true
  networks: [dds]
  working_dir: /data
  volumes:
    - ../runs:/data/runs
  stop_signal: SIGINT          # the nodes and the recorder shut down cleanly on SIGINT
  stop_grace_period: 10s
  environment:
    ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-21}
    # Across containers, discovery has to use the compose network: SUBNET, not LOCALHOST.
    # Our entry points force LOCALHOST unless HDRL_DISCOVERY_RANGE says SUBNET (only set here).
    ROS_AUTOMATIC_DISCOVERY_RANGE: SUBNET
    HDRL_DISCOVERY_RANGE: SUBNET
    # Containers on one host would otherwise try Fast DDS shared memory with each other.
    FASTDDS_BUILTIN_TRANSPORTS: UDPv4

services:
  recorder:
    <<: *node
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command: [python3, -m, hdrl_planner.bag.recorder, --preset, hdrl]

  uav_sim:
    <<: *node
    depends_on: [recorder]
    command: [ros2, run, uav_sim, uav_sim_node, --ros-args, --params-file, /ws/config/uav_sim.yaml]

  iot_field:
    <<: *node
    depends_on: [recorder]
    command: [ros2, run, iot_field, iot_field_node, --ros-args, --params-file, /ws/config/iot_field.yaml]

  planner:
    <<: *node
    depends_on: [uav_sim, iot_field]
    # waits up to startup_timeout_s for the other nodes, flies one mission, exits 0
    command: [ros2, run, hdrl_planner, planner, --ros-args, --params-file, /ws/config/planner.yaml]

networks:
  dds:
    driver: bridge
