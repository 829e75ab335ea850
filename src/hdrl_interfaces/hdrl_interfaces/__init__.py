"""What the uav_sim, iot_field and planner nodes must agree on: map, parameters, config, scenario, topics, records.

The modules below the line import no ROS: ``world`` (GridMap, cell codes), ``params`` (the core
parameter dataclasses), ``energy`` (eq. 7, the unit of the normalised energy), ``inputs`` (the one
YAML reader), ``config``, ``scenario`` (with the fingerprint), ``rosenv`` (the ROS environment
variables).  ``topics``, ``records``, ``fastwait`` and ``runtime`` import rclpy / message packages.
This package imports no other package of the project (tests/planner/test_layers.py checks it).
"""

from pathlib import Path

#: The installed package folder: config/default.yaml and scenarios/*.yaml live under it.
PACKAGE_DIR = Path(__file__).resolve().parent

__version__ = "0.1.0"
