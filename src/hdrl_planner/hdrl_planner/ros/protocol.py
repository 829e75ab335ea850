"""The lockstep records, sim time and the fingerprint: re-exported from :mod:`hdrl_interfaces.records`, their one home (issue 9)."""

from hdrl_interfaces.records import *  # noqa: F401,F403
from hdrl_interfaces.records import HEADER, SimTime, fingerprint, scenario_to_dict  # noqa: F401
