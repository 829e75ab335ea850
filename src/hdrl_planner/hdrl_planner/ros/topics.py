"""The topic table (names, types, QoS, publishers): re-exported from :mod:`hdrl_interfaces.topics`, their one home (issue 9)."""

from hdrl_interfaces.topics import *  # noqa: F401,F403
from hdrl_interfaces.topics import REPLAY_TOPICS, TOPICS  # noqa: F401
