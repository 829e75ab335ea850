"""Old home of the algorithm names: re-exports :data:`.algorithms.ALGOS` (the names of the one
registry, :data:`.algorithms.ALGORITHMS`; no torch, so the CLI starts fast)."""

from .algorithms import ALGOS  # noqa: F401
