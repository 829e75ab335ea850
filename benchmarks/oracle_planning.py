#!/usr/bin/env python3
"""Oracle planning time per episode: the one-waypoint search alone against the search plus the
rollout check (``OraclePolicy.choose_by_rollout``: the plan, greedy and the reach rule each fly the
episode once in a twin with the mean channel).

    python benchmarks/oracle_planning.py [--layouts 10] [--repeats 3]

Layouts: generator layouts 557000 + k (the held-out group).  Times ``OraclePolicy.reset`` right after
``MissionSim.reset``, one thread, median over layouts x repeats, both variants in this one process.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import torch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layouts", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    torch.set_num_threads(1)
    from hdrl_interfaces.scenario import scenario_from_dict
    from hdrl_planner.config import load_config
    from hdrl_planner.layouts import HELD_OUT_LAYOUT_SEED, random_scenario_dict
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.oracle import OraclePolicy

    cfg = load_config()
    times: dict[str, list[float]] = {"plan only": [], "plan + rollout check": []}
    for k in range(args.layouts):
        sc = scenario_from_dict(random_scenario_dict(HELD_OUT_LAYOUT_SEED + k), f"held-out-{k}", cfg)
        sim = MissionSim(sc, cfg)
        for r in range(args.repeats):
            for name, alternatives in (("plan only", ()), ("plan + rollout check", None)):
                policy = OraclePolicy() if alternatives is None else OraclePolicy(alternatives=alternatives)
                sim.reset(1000 + r)
                t0 = time.perf_counter()
                policy.reset(sim, 1000 + r)
                times[name].append(time.perf_counter() - t0)
    print(f"{platform.node()} {platform.processor() or platform.machine()}, {args.layouts} layouts x {args.repeats}")
    base = statistics.median(times["plan only"])
    for name, t in times.items():
        m = statistics.median(t)
        print(f"{name:<22} median {1000 * m:7.1f} ms per episode  ({m / base:.1f}x)")


if __name__ == "__main__":
    main()
