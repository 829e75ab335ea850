"""What ``hdrl eval A B`` saves over ``hdrl eval A`` and ``hdrl eval B``: the comparison flies the
references (greedy, oracle) once per layout instead of once per model, and starts one process.

Times, alternately and ``--reps`` times each, the two single evaluations (run one after the other)
and the one comparison, on the same scenario and episodes, and prints the medians and their ratio.

    .venv/bin/python benchmarks/compare_cost.py [--scenario 1] [--episodes 5] [--reps 3] [A B]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import time

HDRL = [sys.executable, "-m", "hdrl_planner.cli"]


def seconds(argv: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(HDRL + argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE=os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE",
                                                                                       "LOCALHOST")))
    return time.perf_counter() - t0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("models", nargs="*", default=["default", "scenario1"])
    p.add_argument("--scenario", default="1")
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--reps", type=int, default=3)
    args = p.parse_args()
    common = ["--scenario", args.scenario, "--episodes", str(args.episodes), "--json"]
    singles, together = [], []
    for _ in range(args.reps):  # alternate, so that a load change hits both alike
        singles.append(sum(seconds(["eval", m, *common]) for m in args.models))
        together.append(seconds(["eval", *args.models, *common]))
    a, b = statistics.median(singles), statistics.median(together)
    print(f"{platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"{len(args.models)} models on scenario {args.scenario}, {args.episodes} episodes, references greedy and oracle")
    print(f"one evaluation per model, one after the other: median {a:.1f} s of {args.reps} ({', '.join(f'{x:.1f}' for x in singles)})")
    print(f"one comparison:                                median {b:.1f} s of {args.reps} ({', '.join(f'{x:.1f}' for x in together)})")
    print(f"ratio (separate / comparison): {a / b:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
