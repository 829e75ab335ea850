"""TBH-DDPG, the paper's algorithm (section 3.3): one DDPG learner per level.

* upper, once per flight period: 6 option scores (+ N(0, 3^2) when exploring), the option is their
  argmax; the critic takes (state, scores) (MODEL.md 9);
* lower, once per slot: I bandwidth scores (+ N(0, 1^2)), the split lambda_b = softmax(scores),
  which the critic sees (section 3.3.2); a per-node actor where ``agent.lower_actor = per_node``.

Both levels keep the experts' labels when their ``expert_weight`` is on (DDPG's imitation loss).
"""

from __future__ import annotations

from uav_sim.flight import NUM_OPTIONS

from .base import HierarchicalAgent, LevelSpec, lower_layout, make_learner, upper_layout, upper_transform


class TbhDdpg(HierarchicalAgent):
    algo = "tbh-ddpg"
    expert_levels = frozenset({"upper", "lower"})
    configurable_actors = True

    @classmethod
    def levels(cls, upper_in, lower_in, num_options=NUM_OPTIONS, num_nodes=7, num_slots=4):
        return [LevelSpec("upper", "ddpg", upper_in, num_options, 1),
                LevelSpec("lower", "ddpg", lower_in, num_nodes, num_slots)]

    def build(self, upper, lower):
        c, d = self.config, self.dims
        return (make_learner(upper, c.upper, c, self.seed, upper_transform(c), option_layout=upper_layout(c, d)),
                make_learner(lower, c.lower, c, self.seed + 1, "softmax", node_layout=lower_layout(c, d)))
