#!/usr/bin/env python3
"""Where a learned planner loses reward: its upper and lower levels mixed with the references.

    python scripts/gap_decomposition.py MODEL [--scenario 1] [--episodes 10] [--seed 424242]

Rows: learned + learned, learned upper + reward-aware split, learned upper + equal split, greedy
flight + learned split, and the lower level's per-slot efficiency (data it collects / what the
throughput-optimal split collects in the same slot).
"""

from __future__ import annotations

import argparse
import sys

import numpy as np


class Mixed:
    """The option of one policy, the split of another."""

    def __init__(self, upper, lower) -> None:
        self.upper, self.lower = upper, lower

    def reset(self, sim, seed):
        self.upper.reset(sim, seed)
        if self.lower is not self.upper:
            self.lower.reset(sim, seed)

    def option(self, sim):
        return self.upper.option(sim)

    def split(self, sim):
        return self.lower.split(sim)


class EfficiencyMeter:
    """Wraps a split policy and records collected / optimal-split collected per slot."""

    def __init__(self, inner) -> None:
        self.inner, self.ratios = inner, []

    def reset(self, sim, seed):
        self.inner.reset(sim, seed)

    def split(self, sim):
        from iot_field.bandwidth import slot_data_mb
        from hdrl_planner.policies import best_split

        b = self.inner.split(sim)
        ch, cfg, d = sim.slot_channel, sim.config, sim.field.remaining_mb

        def got(x):
            q = slot_data_mb(x, ch.signal_w, ch.interference_w, cfg.channel.noise_psd_w_per_hz, ch.noise_factor,
                             cfg.slot_s)
            return float(np.minimum(q, d).sum())

        best = got(best_split(sim))
        if best > 1e-6:
            self.ratios.append(got(b) / best)
        return b


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("model")
    p.add_argument("--scenario", default="1")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--seed", type=int, default=424242)
    args = p.parse_args()
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.policies import make_policy

    cfg = load_config()
    learned = LearnedPolicy.load(args.model)

    class Split:
        def __init__(self, fn):
            self.fn = fn

        def reset(self, sim, seed):
            pass

        def split(self, sim):
            return self.fn(sim)

    from hdrl_planner.policies import equal_split, reward_split

    meter, greedy_meter, equal_meter = EfficiencyMeter(learned), EfficiencyMeter(learned), EfficiencyMeter(Split(equal_split))
    rows = [("learned + learned", Mixed(learned, meter)),
            ("learned + reward-aware split", Mixed(learned, Split(reward_split))),
            ("learned + equal split", Mixed(learned, Split(equal_split))),
            ("greedy flight + learned split", Mixed(make_policy("greedy"), greedy_meter)),
            ("greedy flight + equal split", Mixed(make_policy("greedy"), equal_meter))]
    for name, pol in rows:
        r = evaluate_policy(pol, args.scenario, cfg, args.episodes, args.seed)
        print(f"{name:<32} {r['reward']['mean']:8.1f} +- {r['reward']['std']:.1f}  landed {100 * r['landed_rate']:.0f}%")
    for name, m in (("learned + learned", meter), ("greedy flight + learned split", greedy_meter),
                    ("greedy flight + equal split", equal_meter)):
        print(f"per-slot efficiency of the split ({name}): {np.mean(m.ratios):.3f} over {len(m.ratios)} slots")
    return 0


if __name__ == "__main__":
    sys.exit(main())
