#!/usr/bin/env python3
"""Decision latency of a learned planner: time per slot spent in the policy (inputs + actors).

    python benchmarks/decision_latency.py [MODEL] [--scenario 1] [--episodes 3]

Per flight period the upper actor runs once (``option``), per slot the lower actor (``split``);
the per-slot cost is (sum of option times + sum of split times) / slots, on one thread.  Reports the
median over episodes and the 99th percentile of single split calls.  Target: <= 1 ms per slot.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np
import torch


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("model", nargs="?", default=None, help="actors file (default: the shipped planner)")
    ap.add_argument("--scenario", default="1")
    ap.add_argument("--episodes", type=int, default=3)
    args = ap.parse_args()
    torch.set_num_threads(1)
    from hdrl_planner.envs import make_sim
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.learning.default_model import default_model_path

    path = args.model or default_model_path()
    policy = LearnedPolicy.load(path)
    sim = make_sim(args.scenario)
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")
    print(f"date {time.strftime('%Y-%m-%d %H:%M:%S %Z')}  machine {platform.node()}  {os.cpu_count()} cores  {cpu}")
    print(f"load average {os.getloadavg()[0]:.2f}, model {path}")
    per_slot, split_calls = [], []
    for e in range(args.episodes):
        sim.reset(1_000_000 + e)
        policy.reset(sim, e)
        spent, slots = 0.0, 0
        while not sim.done:
            t0 = time.perf_counter()
            option = policy.option(sim)
            spent += time.perf_counter() - t0
            if sim.flight_step(option).terminated:
                break
            while sim.in_period:
                t0 = time.perf_counter()
                b = policy.split(sim)
                dt = time.perf_counter() - t0
                spent += dt
                split_calls.append(dt)
                sim.slot_step(b)
                slots += 1
        per_slot.append(spent / max(slots, 1))
    print(f"per slot (option share included): median {1e3 * statistics.median(per_slot):.3f} ms over "
          f"{args.episodes} episodes; single split p99 {1e3 * float(np.percentile(split_calls, 99)):.3f} ms")


if __name__ == "__main__":
    main()
