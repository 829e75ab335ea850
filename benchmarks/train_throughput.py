#!/usr/bin/env python3
"""Training throughput: TBH-DDPG updates/s and episodes/min on both backends, and the floor.

    python benchmarks/train_throughput.py [--episodes 3] [--backends direct ros] [--preset paper|default]
        [--scenario 1|random] [--set KEY=VALUE ...]

* floor: the same updates (one upper + one lower DDPG update per flight period, Table 4 sizes,
  our feature sizes) on random tensors, no environment, no encoder;
* direct / ros: full training episodes (Algorithm 1 with both levels updating from the start, i.e.
  learning_starts small, at the preset's ``update_every``: every period for the paper preset, every
  8th for the default one) through the in-process cores or the ROS 2 nodes in lockstep.

Everything runs in this one process, one thread (torch.set_num_threads(1)), so the numbers are
comparable as ratios.  The 1500-episode estimate assumes the updates run from the first episode
(the paper's learning_starts = 30000 skips them in the first ~90 / ~350 episodes, and the default
preset's first 40 episodes are flown by the experts, so real runs are faster).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch


def floor_updates_per_s(repeats: int = 200) -> float:
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.agents import Agent, Dims
    from hdrl_planner.learning.encoder import ObservationEncoder

    enc = ObservationEncoder()
    cfg = load_config()
    agent = Agent("tbh-ddpg", Dims(enc.feature_dim, enc.lower_feature_dim(4), 7, 4), cfg.agent, seed=0)
    g = torch.Generator().manual_seed(0)

    def batch(obs_dim, act_dim):
        b = cfg.agent.batch_size
        return {"obs": torch.randn(b, obs_dim, generator=g), "action": torch.randn(b, act_dim, generator=g),
                "reward": torch.randn(b, generator=g), "next_obs": torch.randn(b, obs_dim, generator=g),
                "done": torch.zeros(b)}

    up, lo = batch(enc.feature_dim, 6), batch(enc.lower_feature_dim(4), 7)
    for _ in range(10):
        agent.upper.update(up)
        agent.lower.update(lo)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        agent.upper.update(up)
        agent.lower.update(lo)
        times.append(time.perf_counter() - t0)
    return 2.0 / statistics.median(times)


def episodes_per_min(backend: str, episodes: int, preset: str = "paper", scenario: str = "1",
                     overrides: tuple[str, ...] = ()) -> tuple[float, float]:
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.presets import preset_overrides
    from hdrl_planner.learning.train import TrainArgs, Trainer

    # the preset, with updates from the third episode on and the learner flying (no demonstrations)
    cfg = load_config(overrides=preset_overrides(preset) + ["agent.upper.learning_starts=128",
                                                           "agent.lower.learning_starts=128",
                                                           "agent.expert_episodes=0", *overrides])
    with tempfile.TemporaryDirectory() as tmp:
        t = Trainer(TrainArgs(algo="tbh-ddpg", scenario=scenario, episodes=episodes + 2, backend=backend,
                              tensorboard=False), cfg, Path(tmp))
        try:
            for e in range(2):  # fill past learning_starts
                t.run_episode(e)
            rates, ups = [], []
            for e in range(2, episodes + 2):
                t0 = time.perf_counter()
                row = t.run_episode(e)
                dt = time.perf_counter() - t0
                rates.append(60.0 / dt)
                ups.append((row["upper_updates"] + row["lower_updates"]) / dt)
        finally:
            t.close()
    return statistics.median(rates), statistics.median(ups)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--backends", nargs="+", default=["direct", "ros"])
    ap.add_argument("--preset", default="paper", choices=("paper", "default"))
    ap.add_argument("--scenario", default="1", help="1, 2, 3 or random (a new layout per episode, direct only)")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                    help="config override after the preset, e.g. agent.lower.update_every=2 (repeatable)")
    args = ap.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    torch.set_num_threads(1)
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo") if ln.startswith("model name")), "?")
    print(f"date {time.strftime('%Y-%m-%d %H:%M:%S %Z')}  machine {platform.node()}  {os.cpu_count()} cores  {cpu}")
    print(f"torch {torch.__version__}, threads {torch.get_num_threads()}, load average {os.getloadavg()[0]:.2f}, "
          f"preset {args.preset}, scenario {args.scenario}" + (f", set {' '.join(args.overrides)}" if args.overrides else ""))
    floor = floor_updates_per_s()
    print(f"floor (random tensors, no env): {floor:8.1f} updates/s  ({2000.0 / floor:.2f} ms per upper+lower pair)")
    results = {}
    for backend in args.backends:
        try:
            rate, ups = episodes_per_min(backend, args.episodes, args.preset, args.scenario, tuple(args.overrides))
        except Exception as exc:  # the ros backend needs rclpy and working local DDS
            print(f"{backend:>6}: unavailable ({exc})")
            continue
        results[backend] = rate
        print(f"{backend:>6}: {rate:8.2f} episodes/min, {ups:8.1f} updates/s "
              f"(1500 episodes at this rate: {1500 / rate:.0f} min)")
    if "direct" in results and "ros" in results:
        print(f"ros / direct time ratio: {results['direct'] / results['ros']:.2f}")


if __name__ == "__main__":
    main()
