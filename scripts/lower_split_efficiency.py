#!/usr/bin/env python3
"""How much of the slot reward a learned lower level keeps, against the reward-aware split.

    python scripts/lower_split_efficiency.py NAME=MODEL [NAME=MODEL ...] [--seed 77] [--out FILE]

The climb expert flies every layout of ``hdrl_planner.layouts.unseen_layouts`` (one episode, seed
``--seed``); in every slot each model's split and the reward-aware split are scored with the same
r_lo (eqs. 8, 12; ``iot_field.reward_split.slot_reward``) on the same channel, and the model's split
is the one applied (so the field evolves under it).  Prints and writes, per layout and model, the
sum of r_lo of the model's split / the sum for the reward-aware split.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def efficiency(policy, scenario, cfg, seed: int) -> float:
    from iot_field.reward_split import slot_reward
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.oracle import ClimbPolicy
    from hdrl_planner.policies import reward_split

    sim = MissionSim(scenario, cfg)
    climb = ClimbPolicy()
    sim.reset(seed)
    policy.reset(sim, seed)
    climb.reset(sim, seed)
    got = best = 0.0
    f = cfg.field
    while not sim.done:
        if sim.flight_step(climb.option(sim)).terminated:
            break
        while sim.in_period and not sim.done:
            ch, d = sim.slot_channel, sim.field.remaining_mb.copy()
            split = np.asarray(policy.split(sim))

            def r_lo(b):
                return slot_reward(b, ch.signal_w, ch.interference_w, d, cfg.channel.noise_psd_w_per_hz,
                                   ch.noise_factor, cfg.slot_s, f.growth_mb, f.storage_mb, f.threshold_mb,
                                   cfg.reward.collection_factor, cfg.reward.loss_penalty)

            got += r_lo(split)
            best += r_lo(reward_split(sim))
            sim.slot_step(split)
    return got / best


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model", nargs="+", metavar="NAME=MODEL")
    p.add_argument("--seed", type=int, default=77)
    p.add_argument("--out", default=str(ROOT / "docs" / "results" / "lower_split_efficiency.json"))
    args = p.parse_args()
    from hdrl_planner.config import load_config
    from hdrl_planner.layouts import unseen_layouts
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.scenario import load_scenario

    cfg = load_config()
    models = dict(spec.split("=", 1) for spec in args.model)
    layouts = [(f"scenario {k}", load_scenario(k, cfg)) for k in ("1", "2", "3")] + unseen_layouts(ROOT, cfg)
    out = {"seed": args.seed, "models": models, "layouts": {}}
    for label, sc in layouts:
        out["layouts"][label] = {n: efficiency(LearnedPolicy.load(m), sc, cfg, args.seed) for n, m in models.items()}
        print(f"{label:<22} " + "  ".join(f"{n} {v:.3f}" for n, v in out["layouts"][label].items()), flush=True)
    for n in models:
        v = [row[n] for row in out["layouts"].values()]
        print(f"{n}: median {np.median(v):.3f}, min {min(v):.3f}")
    Path(args.out).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
