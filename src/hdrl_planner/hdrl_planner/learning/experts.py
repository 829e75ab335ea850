"""The upper level's training expert (``agent.upper_expert``): who labels the states the learner
visits (DAgger) and flies the demonstration episodes.

* a reference policy by name (``oracle``, ``climb``, ``reach``, ``field``: :mod:`hdrl_planner.policies`);
* ``A+B`` (e.g. ``field+greedy``): :class:`BestOfExperts`, per episode the better of the reference
  policies A and B.

Experts only shape training: a learned planner flies its actors alone at run time.  The best-of
expert is privileged (it flies each candidate over the episode's own layout and seed before the
episode, so it knows how that episode turns out for each); no planner could do that at run time.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..policies import Policy, make_policy


class BestOfExperts:
    """Per episode, the candidate reference policy with the higher episode reward.

    :meth:`reset` flies every candidate over a fresh in-process :class:`MissionSim` of the
    episode's scenario and config with the episode's seed (what the episode itself will draw),
    keeps the best (the first on a tie) and resets it on ``sim``; :meth:`option` and :meth:`split`
    are then the chosen policy's.  ``choices`` records the index chosen in each episode.
    """

    def __init__(self, names: Sequence[str]) -> None:
        if len(names) < 2:
            raise ValueError(f"BestOfExperts needs at least two reference policies, got {list(names)}")
        self.names = tuple(names)
        self.candidates: list[Policy] = [make_policy(n) for n in self.names]
        self.chosen: Policy = self.candidates[0]
        self.choices: list[int] = []

    def reset(self, sim, seed: int) -> None:
        from ..mission import MissionSim
        from ..runner import run_episode

        rewards = [run_episode(MissionSim(sim.scenario, sim.config), p, seed)["reward"] for p in self.candidates]
        k = int(np.argmax(rewards))  # np.argmax: the first of equal rewards
        self.chosen = self.candidates[k]
        self.choices.append(k)
        self.chosen.reset(sim, seed)

    def option(self, sim) -> int:
        return self.chosen.option(sim)

    def split(self, sim) -> np.ndarray:
        return self.chosen.split(sim)


def make_upper_expert(name: str) -> Policy:
    """The expert ``agent.upper_expert`` names (see the module docstring)."""
    if "+" in name:
        return BestOfExperts(name.split("+"))
    return make_policy(name)
