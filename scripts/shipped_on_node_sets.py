#!/usr/bin/env python3
"""The shipped planner, not retrained, on Fig. 11's node sets, beside the default-preset TBH-DDPG
retrained for each node count (the committed ``full`` trials of ``hdrl reproduce``).

    python scripts/shipped_on_node_sets.py [--model ACTORS] [--json docs/results/shipped_on_node_sets.json]

Each node set is ``layouts.node_count_scenario_dict(scenario 1, n, plan.NODE_SET_SEED)``, as the
trials train on; the shipped planner flies the trial's evaluation episodes and seed, so its reward
stands beside the trial's learned, greedy and oracle rewards on the same episodes.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COUNTS = (3, 5, 7, 9, 11)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model", help="actors file (default: the shipped planner)")
    p.add_argument("--json", type=Path, default=ROOT / "docs" / "results" / "shipped_on_node_sets.json")
    a = p.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    from hdrl_planner.config import load_config
    from hdrl_planner.layouts import builtin_scenario_dict, node_count_scenario_dict
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.learning.learned import LearnedPolicy, default_model_path
    from hdrl_planner.reproduce.plan import NODE_SET_SEED
    from hdrl_planner.scenario import scenario_from_dict

    cfg = load_config()
    model = Path(a.model) if a.model else default_model_path()
    policy = LearnedPolicy.load(model, cfg.agent)
    rows = []
    for n in COUNTS:
        trial = f"default-tbh-ddpg-s1{'' if n == 7 else f'n{n}'}-seed0-e1500"
        path = ROOT / "docs" / "results" / "reproduce" / "fig11" / trial / "eval.json"
        if not path.is_file():
            print(f"shipped_on_node_sets: {path} is missing (hdrl reproduce --run --only fig11)", file=sys.stderr)
            return 1
        ev = json.loads(path.read_text())
        got = ev["settings"][0]
        scenario = scenario_from_dict(node_count_scenario_dict(builtin_scenario_dict("1"), n, NODE_SET_SEED),
                                      f"scenario-1-nodes{n}", cfg)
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
