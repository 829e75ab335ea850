"""Re-exports :mod:`hdrl_interfaces.scenario`, its one home since issue 9:
scenario files, their loader and the fingerprint."""

from hdrl_interfaces.scenario import *  # noqa: F401,F403
from hdrl_interfaces.scenario import BUILTIN, Scenario, load_scenario, scenario_from_dict  # noqa: F401
