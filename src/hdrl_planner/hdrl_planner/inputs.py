"""The one YAML reader and the input errors (UsageError, ConfigError): re-exported from :mod:`hdrl_interfaces.inputs`, their one home (issue 9)."""

from hdrl_interfaces.inputs import *  # noqa: F401,F403
from hdrl_interfaces.inputs import MAX_FILE_BYTES, MAX_NODES, ConfigError, UsageError, short  # noqa: F401
