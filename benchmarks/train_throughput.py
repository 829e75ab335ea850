#!/usr/bin/env python3
"""Training throughput: TBH-DDPG updates/s and episodes/min on both backends, and the floor.

    python benchmarks/train_throughput.py [--episodes 3] [--backends direct ros ros-field ros-none]
        [--preset paper|default] [--scenario 1|random] [--set KEY=VALUE ...]

* floor: the same updates (one upper + one lower DDPG update per flight period, Table 4 sizes,
  our feature sizes) on random tensors, no environment, no encoder;
* direct / ros: full training episodes (Algorithm 1 with both levels updating from the start, i.e.
  learning_starts small, at the preset's ``update_every``: every period for the paper preset, every
  8th for the default one) through the in-process cores or the ROS 2 nodes in lockstep, the two
  backends alternating episode by episode (the ratio is the median over the paired episodes).
  ``ros`` is ``make_ros_sim``'s default (``mirror="all"``: the planner waits for no node within an
  episode); ``ros-field`` and ``ros-none`` the other mirror modes (channels and flights awaited;
  every reply awaited).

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


def make_trainer(backend: str, episodes: int, workdir: Path, preset: str = "paper", scenario: str = "1",
                 overrides: tuple[str, ...] = ()):
    """A Trainer on ``backend`` writing to ``workdir``, past learning_starts (its first two episodes flown)."""
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.presets import preset_overrides
    from hdrl_planner.learning.train import TrainArgs, Trainer

    # the preset, with updates from the third episode on and the learner flying (no demonstrations)
    cfg = load_config(overrides=preset_overrides(preset) + ["agent.upper.learning_starts=128",
                                                           "agent.lower.learning_starts=128",
                                                           "agent.expert_episodes=0", *overrides])
    backend, _, mirror = backend.partition("-")
    t = Trainer(TrainArgs(algo="tbh-ddpg", scenario=scenario, episodes=episodes + 2, backend=backend,
                          tensorboard=False), cfg, workdir, {"mirror": mirror} if mirror else None)
    for e in range(2):  # fill past learning_starts
        t.run_episode(e)
    return t


def timed_episode(trainer, e: int) -> tuple[float, int]:
    """(seconds, updates) of training episode ``e``."""
    t0 = time.perf_counter()
    row = trainer.run_episode(e)
    return time.perf_counter() - t0, row["upper_updates"] + row["lower_updates"]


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
    trainers = {}
    tmp = tempfile.TemporaryDirectory(prefix="throughput-")
    for backend in args.backends:
        try:
            trainers[backend] = make_trainer(backend, args.episodes, Path(tmp.name) / backend, args.preset,
                                             args.scenario, tuple(args.overrides))
        except Exception as exc:  # the ros backend needs rclpy and working local DDS
            print(f"{backend:>6}: unavailable ({exc})")
    # The backends train the same episodes (training over ROS equals direct training bit for bit), so
    # episode e is the same work on each: they alternate episode by episode, and the ros / direct
    # ratio is the median of the per-episode ratios, which a machine whose speed drifts (this one)
    # does not bias the way one backend's block after the other's does.
    times: dict[str, list[float]] = {b: [] for b in trainers}
    ups: dict[str, list[float]] = {b: [] for b in trainers}
    try:
        for e in range(2, args.episodes + 2):
            for backend, trainer in trainers.items():
                dt, n = timed_episode(trainer, e)
                times[backend].append(dt)
                ups[backend].append(n / dt)
    finally:
        for trainer in trainers.values():
            trainer.close()
        tmp.cleanup()
    for backend in trainers:
        rate = statistics.median(60.0 / dt for dt in times[backend])
        print(f"{backend:>6}: {rate:8.2f} episodes/min, {statistics.median(ups[backend]):8.1f} updates/s "
              f"(1500 episodes at this rate: {1500 / rate:.0f} min)")
    for backend in [b for b in times if b.startswith("ros")] if "direct" in times else []:
        ratios = sorted(r / d for r, d in zip(times[backend], times["direct"]))
        print(f"{backend} / direct time ratio: {statistics.median(ratios):.2f} (median of {len(ratios)} paired "
              f"episodes; range {ratios[0]:.2f}-{ratios[-1]:.2f})")

if __name__ == "__main__":
    main()
