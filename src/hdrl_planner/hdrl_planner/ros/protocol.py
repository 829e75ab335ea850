"""Re-exports :mod:`hdrl_interfaces.records`, its one home since issue 9:
the lockstep records, sim time and the fingerprint."""

from hdrl_interfaces.records import *  # noqa: F401,F403
from hdrl_interfaces.records import HEADER, SimTime, fingerprint, scenario_to_dict  # noqa: F401
