# One ROS 2 node per container on one DDS network: the deployment where the planner flies on
# the UAV (with uav_sim standing in for the vehicle) and the IoT field runs elsewhere.
#     docker compose -f docker/compose.yaml up --build --abort-on-container-exit --exit-code-from planner
# Bags and logs land in ./runs/<timestamp>/ of the repository.  See docker/README.md.
name: uav-hdrl

x-node: &node
  image: uav-hdrl:jazzy
  init: true                   # tini as PID 1 forwards signals to the node (exec'd by the entrypoint)
  networks: [dds]
  working_dir: /data
  volumes:
    - ../runs:/data/runs
  stop_signal: SIGINT          # the nodes and the recorder shut down cleanly on SIGINT
  stop_grace_period: 10s
  environment:
    ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-21}
    # Across containers, discovery has to use the compose network.  Our entry points respect a
    # set ROS_AUTOMATIC_DISCOVERY_RANGE (LOCALHOST applies only when it is unset).
    ROS_AUTOMATIC_DISCOVERY_RANGE: SUBNET
    # Containers on one host would otherwise try Fast DDS shared memory with each other.
    FASTDDS_BUILTIN_TRANSPORTS: UDPv4

# Each command is the node executable itself (no `ros2 run` wrapper between tini and the node).
services:
  recorder:
    <<: *node
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command: [python, -m, hdrl_planner.bag.recorder, --preset, hdrl]
    healthcheck:               # healthy once the recorder node is in the graph
      test: [CMD, /hdrl_entrypoint.sh, bash, -c, "ros2 node list --no-daemon --spin-time 2 | grep -qx /hdrl_recorder"]
      interval: 3s
      timeout: 10s
      retries: 20
      start_period: 5s

  uav_sim:
    <<: *node
    depends_on:
      recorder: {condition: service_healthy}
    command: [/ws/install/uav_sim/lib/uav_sim/uav_sim_node, --ros-args,
              --params-file, /ws/install/uav_sim/share/uav_sim/config/uav_sim.yaml]

  iot_field:
    <<: *node
    depends_on:
      recorder: {condition: service_healthy}
    command: [/ws/install/iot_field/lib/iot_field/iot_field_node, --ros-args,
              --params-file, /ws/install/iot_field/share/iot_field/config/iot_field.yaml]

  planner:
    <<: *node
    depends_on:
      recorder: {condition: service_healthy}
      uav_sim: {condition: service_started}
      iot_field: {condition: service_started}
    # waits up to startup_timeout_s for the other nodes and (extra_subscribers 1) until the recorder
    # subscribes to every mission topic, flies one mission, exits 0
    command: [/ws/install/hdrl_planner/lib/hdrl_planner/planner, --ros-args,
              --params-file, /ws/install/hdrl_planner/share/hdrl_planner/config/planner.yaml,
              -p, "extra_subscribers:=1"]

networks:
  dds:
    driver: bridge
