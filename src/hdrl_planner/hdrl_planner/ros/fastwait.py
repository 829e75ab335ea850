"""DirectWaiter and spin_lockstep: re-exported from :mod:`hdrl_interfaces.fastwait`, their one home (issue 9)."""

from hdrl_interfaces.fastwait import *  # noqa: F401,F403
from hdrl_interfaces.fastwait import DirectWaiter, spin_lockstep  # noqa: F401
