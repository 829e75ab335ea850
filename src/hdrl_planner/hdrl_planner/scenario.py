"""Scenario files, their loader and the fingerprint: re-exported from :mod:`hdrl_interfaces.scenario`, their one home (issue 9)."""

from hdrl_interfaces.scenario import *  # noqa: F401,F403
from hdrl_interfaces.scenario import BUILTIN, Scenario, load_scenario, scenario_from_dict  # noqa: F401
