"""The node runtime helpers (parameters, LockstepServer, run_node): re-exported from :mod:`hdrl_interfaces.runtime`, their one home (issue 9)."""

from hdrl_interfaces.runtime import *  # noqa: F401,F403
from hdrl_interfaces.runtime import LockstepServer, declare, declare_mission, run_node  # noqa: F401
