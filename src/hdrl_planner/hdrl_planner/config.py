"""The config tree, loader and validation: re-exported from :mod:`hdrl_interfaces.config`, their one home (issue 9)."""

from hdrl_interfaces.config import *  # noqa: F401,F403
from hdrl_interfaces.config import MAX_FLIGHT_PERIODS, RANGES, Config, ConfigError, default_config_path, read_yaml  # noqa: F401
