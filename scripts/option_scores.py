#!/usr/bin/env python3
"""A learned planner's upper-actor scores, flight period by flight period, on one episode.

    python scripts/option_scores.py MODEL [--scenario 1|PATH] [--seed 424242] [--energy-below E]

Per flight period: the period, the UAV's cell, its energy E, the land-now flag (on an L cell with
E <= 1), the option the planner takes and the six noise-free scores (N, E, S, W, hover, land); the
last line is the mission's outcome.  ``--energy-below`` prints only the periods with E below it (the
landing).  This is how the drift of the upper scores was found (2026-12-23): every model trained
with the raw-score critic scored its options at about 3e5, and on an unfamiliar layout the land-now
flag did not lift the land score above hover's (README, ``agent.upper_critic_input``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def option_scores(model: str | Path, scenario: str, seed: int, energy_below: float = float("inf")) -> tuple[list, dict]:
    """(rows, summary): per printed period (period, cell, energy, land flag, option, scores [6])."""
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.learned import LearnedPolicy
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.policies import land_now
    from hdrl_planner.scenario import load_scenario

    cfg = load_config()
    policy = LearnedPolicy.load(Path(model), cfg.agent)
    sim = MissionSim(load_scenario(scenario, cfg), cfg)
    sim.reset(seed)
    policy.reset(sim, seed)
    rows, period = [], 0
    while not sim.done:
        scores = policy.agent.upper.act(policy.inputs.upper(sim), explore=False)
        option = policy.option(sim)
        if sim.energy < energy_below:
            rows.append((period, tuple(sim.cell), float(sim.energy), bool(land_now(sim)), int(option),
                         np.asarray(scores, dtype=float)))
        step = sim.flight_step(option)
        period += 1
        if step.terminated:
            break
        done = False
        while not done:
            done = sim.slot_step(policy.split(sim)).period_done
    return rows, sim.summary()


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model", help="actors file (hdrl train's actors.pt)")
    p.add_argument("--scenario", default="1", help="1, 2, 3 or a scenario YAML path")
    p.add_argument("--seed", type=int, default=424242)
    p.add_argument("--energy-below", type=float, default=float("inf"), metavar="E")
    a = p.parse_args()
    from hdrl_interfaces.inputs import ConfigError

    try:
        rows, summary = option_scores(a.model, a.scenario, a.seed, a.energy_below)
    except (ConfigError, ValueError, OSError) as exc:
        print(f"option_scores: {exc}", file=sys.stderr)
        return 2
    print("period  cell      E      land  option  scores N, E, S, W, hover, land")
    for period, cell, energy, flag, option, scores in rows:
        print(f"{period:6d}  {str(cell):8s} {energy:6.2f}  {int(flag):4d}  {option:6d}  "
              + " ".join(f"{s:10.2f}" for s in scores))
    outcome = "landed" if summary["landed"] else ("CRASHED" if summary["crashed"] else "running")
    print(f"{outcome}: reward {summary['reward']:.2f}, energy left {summary['energy_left']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
