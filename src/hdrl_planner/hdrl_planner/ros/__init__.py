"""ROS 2 layer of hdrl_planner: nodes, lockstep, process supervisor, ``hdrl run``.

Every process of this project that calls ``rclpy.init`` first calls :func:`ros_env` (or sets the
same variables itself), so that DDS discovery never leaves the loopback interface.

The one exception is the multi-container deployment in ``docker/`` (each node in its own
container, one DDS network): there the containers set ``HDRL_DISCOVERY_RANGE=SUBNET``, which
:func:`ros_env` honours.  Nothing else in the project sets that variable.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from pathlib import Path

#: Values :func:`ros_env` accepts from ``HDRL_DISCOVERY_RANGE`` (docker/compose.yaml only).
DISCOVERY_RANGES = ("LOCALHOST", "SUBNET")


def discovery_range(env: MutableMapping[str, str] | None = None) -> str:
    """LOCALHOST, unless the environment explicitly opts into SUBNET via HDRL_DISCOVERY_RANGE."""
    env = os.environ if env is None else env
    wanted = env.get("HDRL_DISCOVERY_RANGE", "LOCALHOST").strip().upper() or "LOCALHOST"
    if wanted not in DISCOVERY_RANGES:
        raise ValueError(f"HDRL_DISCOVERY_RANGE must be one of {', '.join(DISCOVERY_RANGES)}, got {wanted!r}")
    return wanted


def ros_env(domain_id: int | None = None, log_dir: str | os.PathLike | None = None,
            env: MutableMapping[str, str] | None = None) -> MutableMapping[str, str]:
    """Set the ROS 2 environment variables in ``env`` (default: ``os.environ``) and return it.

    - ``ROS_AUTOMATIC_DISCOVERY_RANGE`` = LOCALHOST (always, overriding an inherited value; see
      the module docstring for the docker exception),
    - ``ROS_DOMAIN_ID`` = ``domain_id`` when given (else left as inherited),
    - ``ROS_LOG_DIR`` = ``log_dir`` when given (created).

    Call it before ``rclpy.init``.
    """
    env = os.environ if env is None else env
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = discovery_range(env)
    if domain_id is not None:
        domain_id = int(domain_id)
        if not 0 <= domain_id <= 232:
            raise ValueError(f"ROS_DOMAIN_ID must be in 0..232, got {domain_id}")
        env["ROS_DOMAIN_ID"] = str(domain_id)
    if log_dir is not None:
        Path(log_dir).mkdir(parents=True, exist_ok=True)
        env["ROS_LOG_DIR"] = str(log_dir)
    return env
