"""Re-exports :mod:`hdrl_interfaces.config` (the config tree, loader and validation), its one home since issue 9."""

from hdrl_interfaces.config import *  # noqa: F401,F403
from hdrl_interfaces.config import MAX_FLIGHT_PERIODS, RANGES, Config, ConfigError, default_config_path, read_yaml  # noqa: F401
