"""Re-exports :mod:`hdrl_interfaces.runtime`, its one home since issue 9:
the node runtime helpers (parameters, LockstepServer, run_node)."""

from hdrl_interfaces.runtime import *  # noqa: F401,F403
from hdrl_interfaces.runtime import LockstepServer, declare, declare_mission, run_node  # noqa: F401
