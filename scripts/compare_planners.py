#!/usr/bin/env python3
"""Learned planners against greedy, oracle and the ceiling, on the paper's layouts and unseen ones.

    python scripts/compare_planners.py --model NAME=PATH [--model ...] [--episodes 5] [--seed 424242]
        [--layouts 4] [--out docs/results/planner_comparison.json] [--md docs/PLANNERS.md] [--only-models]

Layouts: scenarios 1-3 and the unseen set of ``hdrl_planner.layouts.unseen_layouts``: ``--layouts``
generator layouts of seed 555000 + k, the hand-written layouts in ``tests/data/layouts`` and the
generator layouts in ``docs/results/layouts`` (written by ``hdrl layouts --seed 777 --count 8`` and
``--seed 2026 --count 1``).  Every policy sees the same episode seeds (``hdrl eval`` seeds).  Writes the
raw numbers as JSON and a markdown table; the markdown is regenerated from the JSON alone with
``--from-json``.  ``--only-models`` evaluates only the ``--model`` planners and keeps the other
columns of ``--out`` (a new shipped model: the references are slow, the oracle most).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def layouts(count: int, cfg):
    from hdrl_planner.layouts import unseen_layouts
    from hdrl_planner.scenario import load_scenario

    return [(f"scenario {k}", load_scenario(k, cfg)) for k in ("1", "2", "3")] + unseen_layouts(ROOT, cfg, count)


def run(args) -> dict:
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.policies import make_policy

    cfg = load_config()
    policies = {name: (lambda n=name: make_policy(n)) for name in ("greedy", "climb", "reach", "field", "oracle")}
    previous = None
    if args.only_models:  # the other columns (same episodes, seed and layouts) come from --out
        previous = json.loads(Path(args.out).read_text())
        if (previous["episodes"], previous["seed"]) != (args.episodes, args.seed):
            raise SystemExit(f"{args.out}: recorded with {previous['episodes']} episodes and seed {previous['seed']}; "
                             f"--only-models needs the same --episodes and --seed")
        policies = {}
    for spec in args.model:
        name, path = spec.split("=", 1)
        policies[name] = (lambda p=path: LearnedPolicy.load(p))
    result = {"episodes": args.episodes, "seed": args.seed, "layouts": {}}
    t0 = time.monotonic()
    for label, sc in layouts(args.layouts, cfg):
        row = {}
        if previous is not None:
            if label not in previous["layouts"]:
                raise SystemExit(f"{args.out}: no row for layout {label!r}; run without --only-models")
            row = dict(previous["layouts"][label])
        for name, make in policies.items():
            r = evaluate_policy(make(), sc, cfg, args.episodes, args.seed)
            row[name] = {"reward_mean": r["reward"]["mean"], "reward_std": r["reward"]["std"],
                         "per_episode": r["per_episode_reward"], "landed_rate": r["landed_rate"],
                         "collisions_mean": r["collisions"]["mean"], "ceiling": r["ceiling"]}
        result["layouts"][label] = row
        print(f"{label:<22} " + "  ".join(f"{n} {v['reward_mean']:7.1f}" for n, v in row.items())
              + f"  ({time.monotonic() - t0:.0f} s)", file=sys.stderr, flush=True)
    return result


def markdown(result: dict) -> str:
    layouts_ = result["layouts"]
    names = list(next(iter(layouts_.values())).keys())
    lines = [f"Mean reward over {result['episodes']} episodes per layout (`hdrl eval` seeds, seed "
             f"{result['seed']}); landed % / mean collisions in brackets; ceiling from `bounds.py`.", "",
             "| layout | ceiling | " + " | ".join(names) + " |",
             "|---|---|" + "---|" * len(names)]
    for label, row in layouts_.items():
        ceiling = next(iter(row.values()))["ceiling"]
        cells = [f"{v['reward_mean']:.1f} ({100 * v['landed_rate']:.0f}% / {v['collisions_mean']:.1f})"
                 for v in row.values()]
        lines.append(f"| {label} | {ceiling:.1f} | " + " | ".join(cells) + " |")
    unseen = [row for label, row in layouts_.items() if not label.startswith("scenario")]
    references = ("greedy", "oracle")
    if all(r in names for r in references) and unseen:
        lines += ["", f"On the {len(unseen)} unseen layouts (every row but scenarios 1-3):", ""]
        for name in names:
            if name in references:
                continue
            ge = sum(row[name]["reward_mean"] >= row["greedy"]["reward_mean"] for row in unseen)
            near = sum(row[name]["reward_mean"] >= 0.95 * row["oracle"]["reward_mean"] for row in unseen)
            landed = sum(row[name]["landed_rate"] == 1.0 and row[name]["collisions_mean"] == 0.0 for row in unseen)
            lines.append(f"* {name}: at least greedy on {ge}, at least 95% of the oracle on {near}, "
                         f"every episode landed without a collision on {landed}")
    return "\n".join(lines) + "\n"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", action="append", default=[], metavar="NAME=PATH")
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--seed", type=int, default=424242)
    p.add_argument("--layouts", type=int, default=4)
    p.add_argument("--out", default=str(ROOT / "docs" / "results" / "planner_comparison.json"))
    p.add_argument("--md", default=str(ROOT / "docs" / "PLANNERS.md"))
    p.add_argument("--from-json", action="store_true", help="only regenerate the markdown from --out")
    p.add_argument("--only-models", action="store_true",
                   help="evaluate only the --model planners; the other columns are kept from --out")
    args = p.parse_args()
    if args.from_json:
        result = json.loads(Path(args.out).read_text())
    else:
        result = run(args)
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(result, indent=1))
    header = ("# Learned planners against the references\n\n"
              "Generated by `python scripts/compare_planners.py` from `docs/results/planner_comparison.json`.\n\n")
    Path(args.md).write_text(header + markdown(result))
    print(f"wrote {args.out} and {args.md}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
