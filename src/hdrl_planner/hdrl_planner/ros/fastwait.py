"""Re-exports :mod:`hdrl_interfaces.fastwait` (DirectWaiter and spin_lockstep), its one home since issue 9."""

from hdrl_interfaces.fastwait import *  # noqa: F401,F403
from hdrl_interfaces.fastwait import DirectWaiter, shutdown_ends, spin_lockstep  # noqa: F401
