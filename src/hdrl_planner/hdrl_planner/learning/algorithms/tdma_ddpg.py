"""TDMA-DDPG (section 4): the TBH-DDPG upper level, and no lower learner.

Every slot the whole band goes to the node with the best achievable rate that still holds data
(:func:`hdrl_planner.policies.tdma_split`, time division instead of a learned split).
"""

from __future__ import annotations

from uav_sim.flight import NUM_OPTIONS

from ...policies import tdma_split
from .base import HierarchicalAgent, LevelSpec, make_learner, upper_layout, upper_transform


class TdmaDdpg(HierarchicalAgent):
    algo = "tdma-ddpg"
    expert_levels = frozenset({"upper"})
    configurable_actors = True

    @classmethod
    def levels(cls, upper_in, lower_in, num_options=NUM_OPTIONS, num_nodes=7, num_slots=4):
        return [LevelSpec("upper", "ddpg", upper_in, num_options, 1)]

    def build(self, upper, lower):
        c = self.config
        return make_learner(upper, c.upper, c, self.seed, upper_transform(c), option_layout=upper_layout(c, self.dims)), None

    def act_lower(self, features, slot, explore, sim=None):
        return tdma_split(sim) / sim.bandwidth_hz, None
