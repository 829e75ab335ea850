"""Helpers for the ROS infrastructure tests (supervisor, recorder, colcon): a tiny talker node,
an environment fixture and a supervisor driver script.  Not part of the installed packages."""
