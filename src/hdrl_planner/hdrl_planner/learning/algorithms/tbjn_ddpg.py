"""TBJN-DDPG, the joint baseline (section 4): one DDPG learner for both decisions, once per flight period.

Its actor gives 6 option scores and then M blocks of I bandwidth scores (6 + M * I = 34): the option
is the argmax of the first 6, slot m's split the softmax of block m (``block_softmax`` for the
critic).  One transition per flight period, in the upper buffer; no lower learner.

Exploration: N(0, 3^2) on the 6 flight scores and N(0, 1^2) on the bandwidth scores, the two TBH
levels' noises, added here from the agent's own generator (so the learner's noise is off, and
nothing is annealed); the learner uses the upper level's gamma, tau and learning rates.

Expert shaping (the default preset; off in the paper's, whose ``expert_weight`` is 0): with the upper
level's ``expert_weight``, the joint action's label is the upper expert's option (one-hot) followed
by the reward-aware split of each slot the period flew, and the imitation loss is a cross-entropy
per block (the option and each slot's split, ``ddpg.imitation_loss``), as TBH-DDPG's two levels
have on theirs.  The joint actor chooses the period's M splits before it sees their channels, so
it learns the expert's split in expectation.
"""

from __future__ import annotations

import numpy as np

from uav_sim.flight import NUM_OPTIONS

from ..actions import bandwidth_ratios, select_option
from .base import HierarchicalAgent, LevelSpec, make_learner


class TbjnDdpg(HierarchicalAgent):
    algo = "tbjn-ddpg"
    expert_levels = frozenset({"upper"})
    splits_in_upper_label = True

    @classmethod
    def levels(cls, upper_in, lower_in, num_options=NUM_OPTIONS, num_nodes=7, num_slots=4):
        return [LevelSpec("joint", "ddpg", upper_in, num_options + num_slots * num_nodes, 1)]

    def build(self, joint, lower):
        c, i, m = self.config, self.dims.num_nodes, self.dims.num_slots
        learner = make_learner(joint, c.upper, c, self.seed, f"block_softmax:{NUM_OPTIONS}:{i}", exploration_noise=0.0,
                               imitation_blocks=(NUM_OPTIONS,) + (i,) * m)
        self._noise_std = np.concatenate([np.full(NUM_OPTIONS, c.upper.exploration_noise),
                                          np.full(m * i, c.lower.exploration_noise)])
        self._joint_scores: np.ndarray | None = None  # this period's scores, read slot by slot
        return learner, None

    def act_upper(self, features, explore):
        a = self.upper.act(features, explore=False)
        if explore:
            a = (a + self.rng.normal(0.0, 1.0, a.shape) * self._noise_std).astype(np.float32)
        self._joint_scores = a
        return select_option(a[:NUM_OPTIONS]), a

    def act_lower(self, features, slot, explore, sim=None):
        i = self.dims.num_nodes
        scores = self._joint_scores[NUM_OPTIONS + slot * i: NUM_OPTIONS + (slot + 1) * i]
        return bandwidth_ratios(scores), None

    def set_episode(self, episode):
        """The noise is the agent's (``_noise_std``, fixed), not the learner's: no noise to anneal;
        the joint learner's imitation weight follows ``agent.upper`` (``expert_anneal_episodes``)."""
        self.anneal_expert_weights(episode)
