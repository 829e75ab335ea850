#!/usr/bin/env python3
"""What training over several node counts costs on a 7-node layout: the same training episodes of
scenario 1 with the inputs of 7 nodes, and padded to MAX nodes with the node mask
(``agent.random_layout_nodes``, features.NodePadding), alternating episode by episode.

    python benchmarks/node_padding_cost.py [--episodes 3] [--max-nodes 32]

The default preset with the pooled upper actor; both levels update from the first period
(learning_starts 128) at the preset's update_every.  One process, one thread; the ratio is the
median over the paired episodes (this machine is noisy: compare ratios from one run).
"""

from __future__ import annotations

import argparse
import platform
import statistics
import tempfile
import time
from pathlib import Path


def trainer(max_nodes: int, out: Path):
    from hdrl_interfaces.scenario import load_scenario
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.presets import preset_overrides
    from hdrl_planner.learning.train import TrainArgs, Trainer

    extra = ["agent.upper_actor=per_option_land_pooled", "agent.expert_episodes=0",
             "agent.upper.learning_starts=128", "agent.lower.learning_starts=128"]
    if max_nodes != 7:
        extra.append(f"agent.random_layout_nodes=[7, {max_nodes}]")
    cfg = load_config(None, preset_overrides("default") + extra)
    t = Trainer(TrainArgs(scenario="random", backend="direct", tensorboard=False, episodes=10_000), cfg, out)
    scenario1 = load_scenario("1", cfg)
    t._layout = lambda episode: scenario1  # every episode on scenario 1 (7 nodes)
    return t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--max-nodes", type=int, default=32)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        plain, padded = trainer(7, Path(tmp) / "plain"), trainer(a.max_nodes, Path(tmp) / "padded")
        for t in (plain, padded):  # fill the buffers past learning_starts
            t.run_episode(0)
        times: dict[str, list[float]] = {"plain": [], "padded": []}
        for k in range(1, a.episodes + 1):
            for name, t in (("plain", plain), ("padded", padded)):
                t0 = time.perf_counter()
                t.run_episode(k)
                times[name].append(time.perf_counter() - t0)
    ratios = [p / q for p, q in zip(times["padded"], times["plain"])]
    print(f"machine: {platform.processor() or platform.machine()}, {a.episodes} paired episodes of scenario 1")
    for name, ts in times.items():
        print(f"  {name:7s} median {statistics.median(ts):.2f} s per episode  ({', '.join(f'{x:.2f}' for x in ts)})")
    print(f"  padded to {a.max_nodes} nodes / 7 nodes: median ratio {statistics.median(ratios):.2f}")


if __name__ == "__main__":
    main()
