"""Old home of the agents: re-exports.  The algorithms live in :mod:`.algorithms` (one module each,
the registry ``ALGORITHMS``), the flying of trained actors in :mod:`.learned`."""

from .algorithms import ALGOS, Dims, HierarchicalAgent, make_agent  # noqa: F401
from .learned import LearnedPolicy, read_actors  # noqa: F401

Agent = make_agent  # Agent(algo, dims, config, seed): the agent of one algorithm
