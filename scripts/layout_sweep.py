#!/usr/bin/env python3
"""One planner over the generalisation layouts, beside greedy and the oracle on the same seeds.

    python scripts/layout_sweep.py (--model ACTORS | --policy NAME) [--split-model ACTORS]
        [--layouts unseen|design|generator [--first-seed K] [--count N] [--nodes I]] [--set KEY=VALUE ...]
        [--episodes 5] [--seed 424242] [--limit N] [--json OUT]

``--layouts unseen`` (default) is ``hdrl_planner.layouts.unseen_layouts`` (the 36 layouts of the
learner reports), ``design`` the 20 generator layouts the rules' constants were chosen on
(``design_layouts``), ``generator`` the generator layouts of seeds K, K + 1, ... (``--first-seed``,
``--count``; a seed range no one has looked at is a fresh held-out set; ``--nodes``: I IoT nodes each).  ``--policy`` takes any reference policy (``field``, ``reach``, ...);
``--set`` overrides the config for the planner and the references alike (e.g. the field-rule
options ``agent.potential_horizons_slots=[4,8]``).  ``--split-model`` is the proxy used to tell the
two levels apart without training: the options of the planner, the bandwidth split of those actors.

Per layout it prints the mean reward, greedy, oracle, and flags a layout below greedy, below 95% of
the oracle, or with a crash (not every episode landed, or a collision); the last line counts them
(the generalisation criteria of the learned-planner issue).  ``--json`` writes the rows.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from hdrl_planner.layouts import ORACLE_SHARE, generalisation_misses

ROOT = Path(__file__).resolve().parents[1]


class SplitFrom:
    """The options of ``upper``, the bandwidth split of ``lower`` (two policies, one mission)."""

    def __init__(self, upper, lower) -> None:
        self.upper, self.lower = upper, lower

    def reset(self, sim, seed: int) -> None:
        self.upper.reset(sim, seed)
        self.lower.reset(sim, seed)

    def option(self, sim) -> int:
        return self.upper.option(sim)

    def split(self, sim) -> np.ndarray:
        return self.lower.split(sim)


def tally(rows: list[dict]) -> dict:
    """Counts over the rows (each with ``misses`` from ``generalisation_misses`` and ``reward``)."""
    n = len(rows)
    return {"layouts": n,
            "at_least_greedy": sum("below greedy" not in r["misses"] for r in rows),
            "at_least_oracle_share": sum(not any(m.endswith("oracle") for m in r["misses"]) for r in rows),
            "no_crash": sum("crash" not in r["misses"] for r in rows),
            "mean_reward": float(np.mean([r["reward"] for r in rows])) if rows else None}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument("--model", help="actors file (hdrl train's actors.pt)")
    who.add_argument("--policy", help="a reference policy: field, reach, greedy, ...")
    p.add_argument("--split-model", help="fly the planner's options with these actors' split")
    p.add_argument("--layouts", choices=("unseen", "design", "generator"), default="unseen")
    p.add_argument("--first-seed", type=int, default=558_000, help="with --layouts generator")
    p.add_argument("--count", type=int, default=20, help="with --layouts generator")
    p.add_argument("--nodes", type=int, default=7, help="with --layouts generator: IoT nodes per layout")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides")
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--seed", type=int, default=424242)
    p.add_argument("--limit", type=int, default=0, help="only the first N layouts (0: all)")
    p.add_argument("--json", type=Path, help="write the rows and the counts here")
    a = p.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    from hdrl_interfaces.inputs import ConfigError
    from hdrl_planner.config import load_config
    from hdrl_planner.layouts import design_layouts, generator_layouts, unseen_layouts
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.learning.learned import LearnedPolicy
    from hdrl_planner.policies import make_policy

    try:
        cfg = load_config(None, a.overrides)
        planner = (LearnedPolicy.load(Path(a.model), cfg.agent) if a.model else make_policy(a.policy))
        if a.split_model:
            planner = SplitFrom(planner, LearnedPolicy.load(Path(a.split_model), cfg.agent))
    except (ConfigError, ValueError, OSError) as exc:
        print(f"layout_sweep: {exc}", file=sys.stderr)
        return 2
    if a.layouts == "generator":
        layouts = generator_layouts(a.first_seed, a.count, cfg, num_nodes=a.nodes)
    else:
        layouts = unseen_layouts(ROOT, cfg) if a.layouts == "unseen" else design_layouts(cfg)
    if a.limit:
        layouts = layouts[:a.limit]
    rows, start = [], time.monotonic()
    for k, (label, scenario) in enumerate(layouts):
        r = evaluate_policy(planner, scenario, cfg, a.episodes, a.seed)
        ref = {name: evaluate_policy(make_policy(name), scenario, cfg, a.episodes, a.seed)["reward"]["mean"]
               for name in ("greedy", "oracle")}
        row = {"layout": label, "reward": r["reward"]["mean"], **ref, "landed_rate": r["landed_rate"],
               "collisions": r["collisions"]["mean"]}
        row["misses"] = generalisation_misses(row["reward"], row["greedy"], row["oracle"], row["landed_rate"], row["collisions"])
        rows.append(row)
        eta = (time.monotonic() - start) / (k + 1) * (len(layouts) - k - 1)
        print(f"[{k + 1}/{len(layouts)}] {label:26s} {row['reward']:8.1f}  greedy {row['greedy']:8.1f}  "
              f"oracle {row['oracle']:8.1f}  {', '.join(row['misses'])}  (ETA {eta:.0f} s)", flush=True)
    counts = tally(rows)
    print(f"{counts['layouts']} layouts: >= greedy {counts['at_least_greedy']}, >= {ORACLE_SHARE:.0%} oracle "
          f"{counts['at_least_oracle_share']}, no crash {counts['no_crash']}, mean reward {counts['mean_reward']:.1f}")
    if a.json:
        a.json.write_text(json.dumps({"args": {k: str(v) for k, v in vars(a).items()}, "counts": counts,
                                      "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
