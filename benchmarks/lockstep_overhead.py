#!/usr/bin/env python3
"""Lockstep overhead: one episode through the ROS graph (uav_sim and iot_field as separate
processes) versus the same episode in-process, and the per-slot round trip, in one run.

    .venv/bin/python benchmarks/lockstep_overhead.py [--scenario 1] [--policy hover] [--episodes 5]
        [--mirror all|field|none]

Prints, per episode, the wall time of the ROS and the in-process episode and the overhead per slot
((t_ros - t_direct) / slots), then the round trips the client measured (publish -> matching reply):
``uav/state`` = one flight (the period's channels are asked for beside it);
``iot_field/slot_channel (awaited)`` = the wait for those channels after the flight's reply;
``iot_field/slot (awaited)`` = the wait for the reply to a period's split record when it is
checked, at the next flight (the splits go out without waiting).  These are ``--mirror field``'s
(the planner node's mode).  With ``--mirror all`` (``make_ros_sim``'s default) nothing is awaited
within an episode: the "(awaited)" lines are the checks of each period's replies one period later.
Target: the ROS lockstep adds at most 1 ms per slot.  Both paths give identical summaries (checked).
Uses ROS_DOMAIN_ID 19 unless --domain-id says otherwise; DDS stays on loopback.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import sys
import tempfile
import time

import numpy as np

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # before anything imports rclpy


def machine() -> str:
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg() if hasattr(os, "getloadavg") else ("?",) * 3
    return (f"{platform.node()}: {cpu}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
            f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")


def cpu_s(pid: int | None = None) -> float:
    """User + system CPU seconds of a process (all its threads, DDS ones included)."""
    if pid is None:
        return time.process_time()
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def ms_stats(values) -> str:
    v = np.asarray(values) * 1e3
    return f"median {np.median(v):.3f} ms, p99 {np.percentile(v, 99):.3f} ms, mean {v.mean():.3f} ms (n={v.size})"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="1")
    p.add_argument("--policy", default="hover", help="hover (default: 360 slots), random or greedy")
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--domain-id", type=int, default=19)
    p.add_argument("--mirror", default="all", choices=("all", "field", "none"),
                   help="make_ros_sim(mirror=...): what the planner mirrors instead of waiting (default all)")
    p.add_argument("--json", action="store_true", help="also print the numbers as one JSON line")
    args = p.parse_args(argv)

    from hdrl_planner.ros import ros_env

    ros_env(args.domain_id, os.environ.get("ROS_LOG_DIR") or tempfile.mkdtemp(prefix="hdrl_bench_log_"))
    from hdrl_planner.config import load_config
    from hdrl_planner.envs import make_sim
    from hdrl_planner.policies import make_policy
    from hdrl_planner.runner import run_episode

    cfg = load_config()
    print(f"lockstep_overhead: {' '.join(sys.argv)}")
    print(f"date: {dt.datetime.now().isoformat(timespec='seconds')}")
    print(f"machine: {machine()}")
    t0 = time.perf_counter()
    ros = make_sim(args.scenario, cfg, "ros", domain_id=args.domain_id, mirror=args.mirror)
    startup = time.perf_counter() - t0
    direct = make_sim(args.scenario, cfg, "direct")
    print(f"scenario {ros.scenario.name}, policy {args.policy}, mirror {args.mirror}; node startup + discovery "
          f"{startup:.2f} s")
    rows, trips = [], []
    pids = ros.supervisor.pids()
    cpu = {"direct": 0.0}
    try:
        run_episode(ros, make_policy(args.policy), args.seed)  # warm-up
        cpu0 = {"client": cpu_s(), **{n: cpu_s(p) for n, p in pids.items()}}
        for k in range(args.episodes):
            seed = args.seed + k
            ros.link.round_trips = []
            t = time.perf_counter()
            s_ros = run_episode(ros, make_policy(args.policy), seed)
            t_ros = time.perf_counter() - t
            trips += ros.link.round_trips
            c = time.process_time()
            t = time.perf_counter()
            s_dir = run_episode(direct, make_policy(args.policy), seed)
            t_dir = time.perf_counter() - t
            cpu["direct"] += time.process_time() - c
            if json.dumps(s_ros) != json.dumps(s_dir):
                print(f"error: seed {seed}: the ROS summary differs from the in-process one", file=sys.stderr)
                return 1
            n = s_ros["slots"]
            rows.append((seed, n, t_ros, t_dir, (t_ros - t_dir) / n))
            print(f"  seed {seed}: {n} slots  ROS {t_ros * 1e3:8.1f} ms  in-process {t_dir * 1e3:7.1f} ms  "
                  f"overhead {(t_ros - t_dir) / n * 1e3:.3f} ms/slot")
        cpu.update({n: cpu_s(p) - cpu0[n] for n, p in pids.items()})
        cpu["client"] = cpu_s() - cpu0["client"] - cpu["direct"]
    finally:
        ros.close()
    slots = sum(r[1] for r in rows)
    t_ros, t_dir = sum(r[2] for r in rows), sum(r[3] for r in rows)
    per_slot = (t_ros - t_dir) / slots
    print(f"total: {slots} slots, ROS {t_ros:.3f} s ({t_ros / slots * 1e3:.3f} ms/slot), in-process "
          f"{t_dir:.3f} s ({t_dir / slots * 1e3:.3f} ms/slot)")
    print(f"lockstep overhead: {per_slot * 1e3:.3f} ms per slot (target <= 1 ms: "
          f"{'met' if per_slot <= 1e-3 else 'NOT met'})")
    ros_cpu = cpu["client"] + sum(cpu[n] for n in pids)
    print(f"CPU per slot: ROS {ros_cpu / slots * 1e3:.3f} ms (client {cpu['client'] / slots * 1e3:.3f}, "
          + ", ".join(f"{n} {cpu[n] / slots * 1e3:.3f}" for n in pids)
          + f"), in-process {cpu['direct'] / slots * 1e3:.3f} ms  (all threads, DDS included)")
    by_kind: dict[str, list[float]] = {}
    for key, sec in trips:
        by_kind.setdefault(key, []).append(sec)
    for key in sorted(by_kind):
        print(f"  round trip {key:<34} {ms_stats(by_kind[key])}")
    if args.json:
        print(json.dumps({"slots": slots, "ros_s": t_ros, "direct_s": t_dir, "overhead_ms_per_slot": per_slot * 1e3,
                          "cpu_ms_per_slot": {k: v / slots * 1e3 for k, v in cpu.items()},
                          "round_trip_ms": {k: {"median": float(np.median(v) * 1e3),
                                                "p99": float(np.percentile(v, 99) * 1e3)}
                                            for k, v in by_kind.items()}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
