"""Run whole episodes with a policy, optionally keeping a trace for plots."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .mission import MissionSim
from .policies import Policy


@dataclass
class EpisodeTrace:
    """What the Fig. 7 row needs: the flown cells and, per slot, collected data and bandwidth shares."""

    cells: list[tuple[int, int]] = field(default_factory=list)  # start, then one per flight period
    cumulative_collected_mb: list[np.ndarray] = field(default_factory=list)  # per slot, [I]
    bandwidth_ratio: list[np.ndarray] = field(default_factory=list)  # per slot, [I], sums to 1

    def arrays(self) -> dict[str, np.ndarray]:
        n = len(self.cumulative_collected_mb[0]) if self.cumulative_collected_mb else 0
        return {
            "cells": np.asarray(self.cells, dtype=int).reshape(-1, 2),
            "cumulative_collected_mb": np.asarray(self.cumulative_collected_mb).reshape(-1, n),
            "bandwidth_ratio": np.asarray(self.bandwidth_ratio).reshape(-1, n),
        }


def run_episode(sim: MissionSim, policy: Policy, seed: int, trace: EpisodeTrace | None = None) -> dict:
    """One episode from reset to landing or crash; returns :meth:`MissionSim.summary`."""
    sim.reset(seed)
    policy.reset(sim, seed)
    if trace is not None:
        trace.cells.append(sim.cell)
    while not sim.done:
        step = sim.flight_step(policy.option(sim))
        if trace is not None:
            trace.cells.append(sim.cell)
        if step.terminated:
            break
        period_done = False
        while not period_done:
            b = policy.split(sim)
            slot = sim.slot_step(b)
            period_done = slot.period_done
            if trace is not None:
                trace.cumulative_collected_mb.append(sim.field.collected_total_mb.copy())
                trace.bandwidth_ratio.append(np.asarray(b) / sim.bandwidth_hz)
    return sim.summary()


def format_summary(s: dict[str, Any]) -> str:
    """The mission summary of :meth:`MissionSim.summary` (``run_episode``'s result) as a few lines of text
    (``hdrl episode``, ``hdrl bag replay``, the planner node's log)."""
    per_node = ", ".join(f"{v:.1f}" for v in s["per_node_collected_mb"])
    outcome = "landed" if s["landed"] else ("CRASHED (battery empty)" if s["crashed"] else "running")
    return "\n".join([
        f"mission summary: {s['scenario']} seed {s['seed']}",
        f"  outcome        {outcome} after {s['flight_periods']} flight periods ({s['slots']} slots), "
        f"{s['collisions']} collisions, energy left {s['energy_left']:.2f}",
        f"  reward         {s['reward']:.2f}"
        + (f" ({100 * s['reward_fraction_of_ceiling']:.1f}% of the ceiling {s['ceiling']:.1f})"
           if s.get("reward_fraction_of_ceiling") is not None else ""),
        f"  data (Mb)      collected {s['collected_mb']:.2f}, lost {s['lost_mb']:.2f}, "
        f"remaining {s['remaining_mb']:.2f} (initial {s['initial_mb']:.1f} + generated {s['generated_mb']:.1f})",
        f"  per node (Mb)  {per_node}",
    ])
