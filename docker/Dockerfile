# syntax=docker/dockerfile:1
# uav-hdrl's ROS 2 graph on the official ROS 2 Jazzy image (Ubuntu 24.04, Python 3.12).
# Build context = the repository root (docker/compose.yaml does this):
#     docker build -f docker/Dockerfile -t uav-hdrl:jazzy .
# Default command: the whole graph in this one container (`hdrl bringup`, loopback-only DDS);
# docker/compose.yaml instead runs one node per container.  See docker/README.md.
# NOT built in this repository's CI (no Docker engine there): see docker/README.md.
FROM ros:jazzy-ros-base

SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV DEBIAN_FRONTEND=noninteractive \
    PIP_NO_CACHE_DIR=1 \
    PIP_CONSTRAINT=/etc/hdrl-pip-constraints.txt \
    PYTHONUNBUFFERED=1 \
    MPLBACKEND=Agg \
    HDRL_VENV=/opt/hdrl-venv

# The workspace's package.xml files (hdrl_interfaces, uav_sim, iot_field, hdrl_planner) name every dependency; rosdep installs the apt ones (rclpy,
# the message packages, launch_ros, ament_index_python, python3-numpy, python3-yaml, ...).  The
# python3-*-pip keys are skipped: they are installed pinned into the venv below.
WORKDIR /ws
COPY src/ src/
RUN apt-get update \
 && apt-get install -y --no-install-recommends python3-venv python3-pip python3-colcon-common-extensions \
 && rosdep update --rosdistro jazzy \
 && rosdep install --from-paths src --ignore-src --rosdistro jazzy -y \
        --skip-keys "python3-pytorch-pip python3-gymnasium-pip python3-rosbags-pip python3-ray-pip" \
 && rm -rf /var/lib/apt/lists/*

# A venv on top of the system site-packages (it sees apt's NumPy 1.26, which the ROS message
# packages' C extensions are built against, and colcon): pip never touches Debian-managed
# packages (installing into system site-packages fails on Ubuntu 24.04: typing-extensions 4.10
# has no RECORD file to uninstall, and torch 2.13 wants setuptools >= 77 where Ubuntu has 68).
RUN echo "numpy<2" > /etc/hdrl-pip-constraints.txt \
 && python3 -m venv --system-site-packages "$HDRL_VENV" \
 && "$HDRL_VENV/bin/pip" install "setuptools>=77" "typing-extensions>=4.12" \
 && "$HDRL_VENV/bin/pip" install gymnasium==1.4.0 matplotlib==3.11.2 rosbags==0.11.9 "ray[tune]==2.60.0" \
 && "$HDRL_VENV/bin/pip" install --index-url https://download.pytorch.org/whl/cpu torch==2.13.0
ENV PATH=$HDRL_VENV/bin:$PATH

# colcon under the venv's python: the node executables' shebangs are that python (torch,
# gymnasium found).  It builds hdrl_interfaces first (default.yaml and the scenarios are its package data).  Parameter files: share/<pkg>/config/<node>.yaml of the install space.
RUN source /opt/ros/jazzy/setup.bash \
 && python -m colcon build --base-paths src \
 && rm -rf build log

# Every command runs with ROS Jazzy and our install space sourced; `exec` so that the command
# (a node) is the process docker's init signals (SIGINT reaches the node, not a wrapper).
RUN printf '%s\n' '#!/bin/bash' 'set -e' \
        'source /opt/ros/jazzy/setup.bash' 'source /ws/install/setup.bash' 'exec "$@"' \
        > /hdrl_entrypoint.sh \
 && chmod +x /hdrl_entrypoint.sh

ENV ROS_DOMAIN_ID=21
WORKDIR /data
ENTRYPOINT ["/hdrl_entrypoint.sh"]
# runs/<timestamp>/{bag,logs} under /data (mount a volume there to keep them)
CMD ["python", "-m", "hdrl_planner.cli", "bringup", "--real-time-factor", "0"]
