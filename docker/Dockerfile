# syntax=docker/dockerfile:1
# uav-hdrl's ROS 2 graph on the official ROS 2 Jazzy image (Ubuntu 24.04, Python 3.12).
# Build context = the repository root (docker/compose.yaml does this):
#     docker build -f docker/Dockerfile -t uav-hdrl:jazzy .
# Default command: the whole graph in this one container (`hdrl bringup`, loopback-only DDS);
# docker/compose.yaml instead runs one node per container.  See docker/README.md.
FROM ros:jazzy-ros-base

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive \
    PIP_BREAK_SYSTEM_PACKAGES=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_CONSTRAINT=/etc/hdrl-pip-constraints.txt \
    PYTHONUNBUFFERED=1 \
    MPLBACKEND=Agg

# numpy and PyYAML come from apt: the ROS message packages' C extensions are built against
# Ubuntu's NumPy 1.26 and do not load under NumPy 2 (the constraint keeps pip from upgrading it).
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
        python3-pip python3-numpy python3-yaml python3-colcon-common-extensions \
 && rm -rf /var/lib/apt/lists/* \
 && echo "numpy<2" > /etc/hdrl-pip-constraints.txt

# The rest of requirements.txt (same pins), torch as the CPU wheel; rosbags for the recorder.
RUN pip3 install gymnasium==1.4.0 matplotlib==3.11.2 rosbags==0.11.9 \
 && pip3 install --index-url https://download.pytorch.org/whl/cpu torch==2.13.0

# The colcon workspace, laid out as ros2_ws/ in the repository (src/ + config/).
WORKDIR /ws
COPY src/ src/
COPY ros2_ws/config/ config/
RUN source /opt/ros/jazzy/setup.bash \
 && colcon build --base-paths src \
 && rm -rf build log

# Every command runs with ROS Jazzy and our install space sourced (ros2 run finds our nodes).
RUN printf '%s\n' '#!/bin/bash' 'set -e' \
        'source /opt/ros/jazzy/setup.bash' 'source /ws/install/setup.bash' 'exec "$@"' \
        > /hdrl_entrypoint.sh \
 && chmod +x /hdrl_entrypoint.sh

ENV ROS_DOMAIN_ID=21
WORKDIR /data
ENTRYPOINT ["/hdrl_entrypoint.sh"]
# runs/<timestamp>/{bag,logs} under /data (mount a volume there to keep them)
CMD ["python3", "-m", "hdrl_planner.cli", "bringup", "--params-dir", "/ws/config", "--real-time-factor", "0"]
