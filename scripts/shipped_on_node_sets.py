#!/usr/bin/env python3
"""The shipped planner, not retrained, on Fig. 11's node sets, beside the default-preset TBH-DDPG
retrained for each node count (the committed ``full`` trials of ``hdrl reproduce``).

    python scripts/shipped_on_node_sets.py [--model ACTORS] [--json docs/results/shipped_on_node_sets.json]

The trials are the ``full`` plan's default-preset TBH-DDPG trials of Fig. 11 (``reproduce.plan``),
and each node set is the scenario its trial trained on (``TrainSpec.scenario_ref``); the shipped
planner flies the trial's evaluation episodes and seed, so its reward stands beside the trial's
learned, greedy and oracle rewards on the same episodes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COUNTS = None  # the node counts to fly (None: every one of Fig. 11's)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model", help="actors file (default: the shipped planner)")
    p.add_argument("--json", type=Path, default=ROOT / "docs" / "results" / "shipped_on_node_sets.json")
    a = p.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.learning.learned import LearnedPolicy, default_model_path
    from hdrl_planner.reproduce.plan import make_plan, results_dir
    from hdrl_planner.reproduce.spec import load_experiments
    from hdrl_planner.scenario import load_scenario

    cfg = load_config()
    model = Path(a.model) if a.model else default_model_path()
    policy = LearnedPolicy.load(model, cfg.agent)
    trials = [(load_scenario(t.spec.scenario_ref(), cfg), t.trial_id)
              for t in make_plan(load_experiments(), "full").trials.values()
              if t.spec.training_preset == "default" and t.spec.algo == "tbh-ddpg"
              and any(u.experiment == "fig11" for u in t.uses)]
    rows = []
    for scenario, trial in sorted(trials, key=lambda st: st[0].num_nodes):
        n = scenario.num_nodes
        if COUNTS is not None and n not in COUNTS:
            continue
        path = results_dir(ROOT, "fig11", trial) / "eval.json"
        if not path.is_file():
            print(f"shipped_on_node_sets: {path} is missing (hdrl reproduce --run --only fig11)", file=sys.stderr)
            return 1
        ev = json.loads(path.read_text())
        got = ev["settings"][0]
        r = evaluate_policy(policy, scenario, cfg, ev["eval_episodes"], ev["eval_seed"])
        row = {"nodes": n, "episodes": ev["eval_episodes"], "shipped_reward": r["reward"]["mean"],
               "shipped_landed_rate": r["landed_rate"], "shipped_collisions": r["collisions"]["mean"],
               "retrained_trial": trial, "retrained_reward": got["learned"]["reward"]["mean"],
               "greedy_reward": got["greedy"]["reward"]["mean"], "oracle_reward": got["oracle"]["reward"]["mean"],
               "ceiling": got["ceiling"]}
        rows.append(row)
        print(f"{n:2d} nodes: shipped {row['shipped_reward']:7.1f} (landed {100 * row['shipped_landed_rate']:.0f}%)  "
              f"retrained {row['retrained_reward']:7.1f}  greedy {row['greedy_reward']:7.1f}  "
              f"oracle {row['oracle_reward']:7.1f}  ceiling {row['ceiling']:7.1f}", flush=True)
    a.json.write_text(json.dumps({"model": str(model.relative_to(ROOT) if model.is_relative_to(ROOT) else model),
                                  "rows": rows}, indent=1) + "\n")
    print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
