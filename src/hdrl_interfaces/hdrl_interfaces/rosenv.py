"""The ROS 2 environment variables every process of this project sets before ``rclpy.init``.

Every process of this project that calls ``rclpy.init`` first calls :func:`ros_env` (or sets the
same variables itself).  DDS discovery range: a user's ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is
respected (OFF, LOCALHOST, SUBNET, SYSTEM_DEFAULT); only when it is unset (or empty) does this
project choose, and it chooses ``LOCALHOST`` -- discovery stays on the loopback interface unless
someone asked for more.  ``HDRL_DISCOVERY_RANGE`` (the older opt-in of the docker deployment) is
still read when ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is unset.  The Makefile, ``.ci/run`` and every
test set ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` explicitly.  Imports no ROS.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from pathlib import Path

#: Values of ``ROS_AUTOMATIC_DISCOVERY_RANGE`` that rmw understands (rmw/discovery_options.h).
DISCOVERY_RANGES = ("OFF", "LOCALHOST", "SUBNET", "SYSTEM_DEFAULT")
#: What this project uses when the user has not set ``ROS_AUTOMATIC_DISCOVERY_RANGE``.
DEFAULT_DISCOVERY_RANGE = "LOCALHOST"


def discovery_range(env: MutableMapping[str, str] | None = None) -> str:
    """The user's ``ROS_AUTOMATIC_DISCOVERY_RANGE`` if set, else ``HDRL_DISCOVERY_RANGE`` if set,
    else LOCALHOST.  ValueError for a value rmw does not know (rather than rmw's silent default)."""
    env = os.environ if env is None else env
    for var in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "HDRL_DISCOVERY_RANGE"):
        wanted = env.get(var, "").strip().upper()
        if wanted:
            if wanted not in DISCOVERY_RANGES:
                raise ValueError(f"{var} must be one of {', '.join(DISCOVERY_RANGES)}, got {env[var]!r}")
            return wanted
    return DEFAULT_DISCOVERY_RANGE


def ros_env(domain_id: int | None = None, log_dir: str | os.PathLike | None = None,
            env: MutableMapping[str, str] | None = None) -> MutableMapping[str, str]:
    """Set the ROS 2 environment variables in ``env`` (default: ``os.environ``) and return it.

    - ``ROS_AUTOMATIC_DISCOVERY_RANGE`` = :func:`discovery_range` (the user's value is kept;
      LOCALHOST when unset),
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
