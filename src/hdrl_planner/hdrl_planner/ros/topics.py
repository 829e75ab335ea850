"""Re-exports :mod:`hdrl_interfaces.topics`, its one home since issue 9:
the topic table (names, types, QoS, publishers)."""

from hdrl_interfaces.topics import *  # noqa: F401,F403
from hdrl_interfaces.topics import REPLAY_TOPICS, TOPICS  # noqa: F401
