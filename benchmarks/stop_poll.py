"""What a Ray trial pays to ask the sweep's StopBoard whether a SIGTERM came (hdrl reproduce --run).

A Ray trial trains outside the main thread, so the driver catches the SIGTERM and posts it on a
StopBoard actor (reproduce/sweep.py); the trial asks it with one ``ray.get`` at most every
``STOP_POLL_S``.  This times that question (median and 90th percentile of N, after a warm-up) on a
local Ray, and compares it with the shortest and the median training episode of the committed
full-preset trials (seconds per episode of their ``eval.json``), asked after every episode and
throttled as the sweep does.

    .venv/bin/python benchmarks/stop_poll.py [--n 300]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src" / "hdrl_planner"))

from hdrl_planner.learning.stopping import StopBoard  # noqa: E402
from hdrl_planner.reproduce.compute import observed_rates  # noqa: E402
from hdrl_planner.reproduce.plan import make_plan  # noqa: E402
from hdrl_planner.reproduce.spec import load_experiments  # noqa: E402
from hdrl_planner.reproduce.sweep import STOP_POLL_S, init_ray  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300)
    args = ap.parse_args()
    per_episode = sorted(s for v in observed_rates(make_plan(load_experiments(), "full"), ROOT).values() for s in v)
    import ray

    init_ray(None, num_cpus=1)
    try:
        board = ray.remote(num_cpus=0)(StopBoard).remote()
        for _ in range(20):
            ray.get(board.requested.remote())
        ts = []
        for _ in range(args.n):
            t0 = time.perf_counter()
            ray.get(board.requested.remote())
            ts.append(time.perf_counter() - t0)
    finally:
        ray.shutdown()
    ts.sort()
    med, p90 = statistics.median(ts), ts[int(0.9 * (len(ts) - 1))]
    print(f"{platform.node()} ({platform.machine()}), {args.n} questions: median {med * 1e3:.2f} ms, "
          f"p90 {p90 * 1e3:.2f} ms")
    for name, ep in (("shortest", per_episode[0]), ("median", statistics.median(per_episode))):
        every = med / ep
        throttled = med / max(ep, STOP_POLL_S)
        print(f"{name} training episode of the done trials: {ep:.2f} s; asked after every episode "
              f"{every:.1%} of its time, every {STOP_POLL_S:g} s at most {throttled:.2%}")


if __name__ == "__main__":
    main()
