"""Re-exports :mod:`hdrl_interfaces.inputs`, its one home since issue 9:
the one YAML reader and the input errors (UsageError, ConfigError)."""

from hdrl_interfaces.inputs import *  # noqa: F401,F403
from hdrl_interfaces.inputs import MAX_FILE_BYTES, MAX_NODES, ConfigError, UsageError, short  # noqa: F401
