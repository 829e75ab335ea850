"""Per-call cost floor of the learning library on one CPU thread.

Times (median of N calls after a warm-up) one learner update at Table 4 sizes (batch 128, hidden
128) with our encoder's feature sizes (upper 393, lower 397), one act() and one encode().  Reports
wall time and thread CPU time: on a shared machine the CPU time is the steadier number.

    .venv/bin/python benchmarks/update_floor.py [--n 200] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src" / "hdrl_planner"))

from hdrl_planner.learning import (  # noqa: E402
    DDPGLearner, ObservationEncoder, ReplayBuffer, SACConfig, SACLearner, set_single_thread, table4_lower,
    table4_upper,
)


def timed(fn, n: int, warmup: int = 20) -> dict[str, float]:
    for _ in range(warmup):
        fn()
    wall, cpu = [], []
    for _ in range(n):
        t0, c0 = time.perf_counter(), time.thread_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
    return {"wall_median_us": float(np.median(wall) * 1e6), "cpu_median_us": float(np.median(cpu) * 1e6),
            "wall_min_us": float(np.min(wall) * 1e6)}


def filled_buffer(obs_dim: int, action_dim: int, rng: np.random.Generator, one_hot: bool = False) -> ReplayBuffer:
    buf = ReplayBuffer(obs_dim, action_dim, capacity=2000, seed=0)
    for _ in range(2000):
        a = np.eye(action_dim)[rng.integers(action_dim)] if one_hot else rng.standard_normal(action_dim)
        buf.add(rng.random(obs_dim), a, float(rng.standard_normal()), rng.random(obs_dim), rng.random() < 0.01)
    return buf


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args()
    set_single_thread()
    rng = np.random.default_rng(0)
    enc = ObservationEncoder()
    up_dim, lo_dim = enc.feature_dim, enc.lower_feature_dim(4)
    results: dict[str, dict] = {}

    cases = {
        "ddpg_upper_update": (DDPGLearner(table4_upper(up_dim)), filled_buffer(up_dim, 6, rng)),
        "ddpg_lower_update": (DDPGLearner(table4_lower(lo_dim)), filled_buffer(lo_dim, 7, rng)),
        "ddpg_tbjn_update": (DDPGLearner(table4_upper(up_dim, action_dim=34, action_transform="block_softmax:6:7")),
                             filled_buffer(up_dim, 34, rng)),
        "sac_discrete_update": (SACLearner(SACConfig(obs_dim=up_dim, action_dim=6, mode="discrete")),
                                filled_buffer(up_dim, 6, rng, one_hot=True)),
        "sac_continuous_update": (SACLearner(SACConfig(obs_dim=lo_dim, action_dim=7, mode="continuous")),
                                  filled_buffer(lo_dim, 7, rng)),
    }
    for name, (learner, buf) in cases.items():
        batch = buf.sample(128)
        results[name] = timed(lambda: learner.update(batch), args.n)
        results[name.replace("_update", "_sample_and_update")] = timed(
            lambda: learner.update(buf.sample(128)), args.n)
    learner = cases["ddpg_upper_update"][0]
    feat = rng.random(up_dim).astype(np.float32)
    results["ddpg_act"] = timed(lambda: learner.act(feat, explore=True), args.n)
    m = rng.random((5, 31, 31)).astype(np.float32)
    results["encode_single"] = timed(lambda: enc.encode(m, 0.5), args.n)
    mb = rng.random((128, 5, 31, 31)).astype(np.float32)
    results["encode_batch128_per_map"] = {k: v / 128 for k, v in timed(lambda: enc.encode(mb, 0.5), 50).items()}

    meta = {"torch": torch.__version__, "threads": torch.get_num_threads(), "python": platform.python_version(),
            "machine": platform.processor() or platform.machine(), "n": args.n,
            "feature_dim": {"upper": up_dim, "lower": lo_dim}, "batch": 128, "hidden": 128}
    width = max(map(len, results))
    print(json.dumps(meta))
    for name, r in results.items():
        print(f"{name:<{width}}  wall {r['wall_median_us']:9.1f} us  cpu {r['cpu_median_us']:9.1f} us  "
              f"(wall min {r['wall_min_us']:8.1f})")
    if args.json:
        args.json.write_text(json.dumps({"meta": meta, "results": results}, indent=2))


if __name__ == "__main__":
    main()
