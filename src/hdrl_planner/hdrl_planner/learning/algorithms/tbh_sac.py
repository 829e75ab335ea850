"""TBH-SAC (section 4): the hierarchy of TBH-DDPG with one SAC learner per level.

* upper: a categorical policy over the 6 options (discrete SAC); the option is the argmax of its
  output;
* lower: a squashed Gaussian over I scores, scores = ``agent.sac_lower_action_scale`` * tanh(u)
  (with scale 1 one node could get at most ~55 % of the band), executed as their softmax.

SAC explores through its policies' entropy: no added noise, nothing to anneal.  With the default
preset's ``expert_weight`` both levels also learn toward the experts' labels, as TBH-DDPG's do
(``SACLearner.update``).
"""

from __future__ import annotations

from uav_sim.flight import NUM_OPTIONS

from .base import HierarchicalAgent, LevelSpec, make_learner


class TbhSac(HierarchicalAgent):
    algo = "tbh-sac"
    expert_levels = frozenset({"upper", "lower"})

    @classmethod
    def levels(cls, upper_in, lower_in, num_options=NUM_OPTIONS, num_nodes=7, num_slots=4):
        return [LevelSpec("upper", "sac_discrete", upper_in, num_options, 1),
                LevelSpec("lower", "sac_continuous", lower_in, num_nodes, num_slots)]

    def build(self, upper, lower):
        c = self.config
        return (make_learner(upper, c.upper, c, self.seed),
                make_learner(lower, c.lower, c, self.seed + 1, "softmax", action_scale=c.sac_lower_action_scale))
