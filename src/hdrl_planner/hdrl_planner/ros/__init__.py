"""ROS 2 layer of hdrl_planner: the planner node, lockstep client, process supervisor, ``hdrl run``.

The ROS environment (:func:`ros_env`, :func:`discovery_range`) lives in :mod:`hdrl_interfaces.rosenv`
(the nodes share it); it is re-exported here.  Imports no rclpy.
"""

from hdrl_interfaces.rosenv import DEFAULT_DISCOVERY_RANGE, DISCOVERY_RANGES, discovery_range, ros_env

__all__ = ["DEFAULT_DISCOVERY_RANGE", "DISCOVERY_RANGES", "discovery_range", "ros_env"]
