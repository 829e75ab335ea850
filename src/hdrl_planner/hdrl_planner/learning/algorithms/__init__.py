"""The algorithms of section 4, one module each, behind one registry (:data:`ALGORITHMS`).

=============  ==========================================  ========================================
algorithm      upper level (once per flight period)         lower level (once per slot)
=============  ==========================================  ========================================
tbh-ddpg       DDPG, 6 option scores (+N(0,3^2)), argmax    DDPG, I scores (+N(0,1^2)), softmax
tbjn-ddpg      one DDPG: 6 option scores + M x I bandwidth scores per period, one transition/period
tbh-sac        SAC, categorical over 6 options              SAC, squashed Gaussian over I scores,
                                                            softmax when executed
tdma-ddpg      DDPG, as tbh-ddpg                            none: whole band to the node with the
                                                            best achievable rate (TDMA)
=============  ==========================================  ========================================

Each module declares one :class:`~.base.HierarchicalAgent` subclass: its learners (``levels``:
what the agent builds, what ``learning/cost.py`` counts and what an actors file must hold), how
they are built and how it acts.  Add an algorithm: a new module here and one line in
:data:`ALGORITHMS`.  The CLI's ``--algo`` choices, the training loop, the actors-file checks and
the cost table all read this registry.  Nothing here imports torch (the learners are imported when
an agent is built).
"""

from __future__ import annotations

from hdrl_interfaces.config import AgentConfig
from .base import Dims, HierarchicalAgent, LevelSpec
from .tbh_ddpg import TbhDdpg
from .tbh_sac import TbhSac
from .tbjn_ddpg import TbjnDdpg
from .tdma_ddpg import TdmaDdpg

#: The one list of algorithms: name -> class, in the paper's order.
ALGORITHMS: dict[str, type[HierarchicalAgent]] = {cls.algo: cls for cls in (TbhDdpg, TbjnDdpg, TbhSac, TdmaDdpg)}
ALGOS: tuple[str, ...] = tuple(ALGORITHMS)  # the names

__all__ = ["ALGORITHMS", "ALGOS", "Dims", "HierarchicalAgent", "LevelSpec", "algorithm_class", "make_agent"]


def algorithm_class(algo: str) -> type[HierarchicalAgent]:
    """The class of ``algo``, or ValueError naming the known ones."""
    try:
        return ALGORITHMS[algo]
    except (KeyError, TypeError):
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGORITHMS)}") from None


def make_agent(algo: str, dims: Dims, config: AgentConfig, seed: int = 0) -> HierarchicalAgent:
    """A new agent of ``algo`` (learners, buffers) at ``dims``, seeded by ``seed``."""
    return algorithm_class(algo)(dims, config, seed)
