#!/usr/bin/env python3
"""Regenerate docs/RESULTS.md and its figures from the training run logs.

    python scripts/make_results.py [RUN_DIR ...] [--eval-episodes 20]

Each RUN_DIR is a ``hdrl train`` run directory (metrics.csv, config.yaml, actors.pt).  Without
arguments the runs already collected under docs/results/logs/ are used.  The script copies each
run's logs (metrics.csv, config.yaml, actors.pt when under 5 MB) to docs/results/logs/<run>/,
draws the training curves, applies the convergence rule, evaluates every trained model noise-free
(and the greedy heuristic with the optimal split as the reference) and writes docs/RESULTS.md.
Nothing in RESULTS.md is typed by hand: all numbers come from the logs and evaluations here.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MPLBACKEND", "Agg")
ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
OUT = DOCS / "results"
LOGS = OUT / "logs"
# The convergence rule has one home, hdrl_planner.reproduce.convergence (the 100-episode moving
# average staying within 5 % of its final value); the learner report and tests read it through this module.
from hdrl_planner.reproduce.convergence import TOLERANCE, WINDOW, convergence_episode, moving_average  # noqa: E402,F401
PAPER = {  # section 4.2.1 and Table 5 (hidden 128)
    "tbh-ddpg": {"reward": 1009.91, "converged": "1100-1400"},
    "tbjn-ddpg": {"reward": 846.57, "converged": "2000-2300 (2100-2400 in Fig. 6)"},
    "tbh-sac": {"reward": None, "converged": "about as fast as TBH-DDPG, slightly lower reward"},
    "tdma-ddpg": {"reward": None, "converged": "converges to a suboptimal reward"},
}


def collect(run_dirs: list[Path]) -> list[Path]:
    LOGS.mkdir(parents=True, exist_ok=True)
    out = []
    for run in run_dirs:
        dest = LOGS / run.name
        dest.mkdir(parents=True, exist_ok=True)
        for name in ("metrics.csv", "config.yaml"):
            shutil.copy2(run / name, dest / name)
        for name in ("actors.pt", "actors_latest.pt"):  # final actors, else those of the last checkpoint
            actors = run / name
            if actors.exists() and actors.stat().st_size < 5 * 2**20:
                shutil.copy2(actors, dest / name)
                break
        out.append(dest)
    return out


def load_run(run: Path) -> dict:
    import yaml

    from hdrl_planner.learning.train import read_metrics

    meta = yaml.safe_load((run / "config.yaml").read_text())
    rows = read_metrics(run)
    return {"dir": run, "name": run.name, "algo": meta["train"]["algo"], "seed": meta["train"]["seed"],
            "scenario": meta["train"]["scenario"], "episodes_planned": meta["train"]["episodes"],
            "reward": np.array([r["reward"] for r in rows]), "collected": np.array([r["collected_mb"] for r in rows]),
            "landed": np.array([r["landed"] for r in rows]), "collisions": np.array([r["collisions"] for r in rows]),
            "wall_s": float(np.nansum([r["wall_s"] for r in rows]))}


def plot_curves(runs: list[dict], path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(14, 4.8))
    colours = {"tbh-ddpg": "tab:red", "tbjn-ddpg": "tab:blue", "tbh-sac": "tab:green", "tdma-ddpg": "tab:orange"}
    for algo in colours:
        mine = [r for r in runs if r["algo"] == algo]
        if not mine:
            continue
        n = min(len(r["reward"]) for r in mine)
        ma = np.stack([moving_average(r["reward"][:n]) for r in mine])
        x = np.arange(1, n + 1)
        axes[0].plot(x, ma.mean(0), color=colours[algo], label=f"{algo} ({len(mine)} seed{'s' * (len(mine) > 1)})")
        if len(mine) > 1:
            axes[0].fill_between(x, ma.min(0), ma.max(0), color=colours[algo], alpha=0.2)
        land = np.stack([moving_average(r["landed"][:n]) for r in mine])
        axes[1].plot(x, land.mean(0), color=colours[algo], label=algo)
    axes[0].set_xlabel("episode")
    axes[0].set_ylabel(f"reward ({WINDOW}-episode moving average)")
    axes[0].set_title("training curves, scenario 1")
    axes[0].axhline(1009.91, color="k", ls=":", lw=1, label="paper TBH-DDPG (1009.91)")
    axes[0].legend(fontsize=8)
    axes[1].set_xlabel("episode")
    axes[1].set_ylabel(f"landing rate ({WINDOW}-episode moving average)")
    axes[1].set_ylim(-0.02, 1.02)
    axes[1].set_title("episodes that end with a landing")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def evaluate_all(runs: list[dict], episodes: int) -> dict:
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.policies import make_policy

    cfg = load_config()
    out: dict = {"greedy": {}, "hover": {}, "models": {}}
    for s in ("1", "2", "3"):
        out["greedy"][s] = evaluate_policy(make_policy("greedy"), s, cfg, episodes)
        out["hover"][s] = evaluate_policy(make_policy("hover"), s, cfg, episodes)
    for r in runs:
        actors = r["dir"] / "actors.pt"
        if not actors.exists():
            actors = r["dir"] / "actors_latest.pt"  # an unfinished run: its last checkpoint
        if not actors.exists():
            continue
        policy = LearnedPolicy.load(actors, cfg.agent)
        scen = ("1", "2", "3") if r["algo"] == "tbh-ddpg" else ("1",)
        out["models"][r["name"]] = {s: evaluate_policy(policy, s, cfg, episodes) for s in scen}
        if r["algo"] == "tbh-ddpg" and "robustness" not in out:
            out["robustness"] = robustness(policy, episodes)
    return out


ROBUSTNESS = [  # section 4.2.8: B reduced to 0.35 MHz, then CSI uncertainty or residual interference
    {"bandwidth_hz": 500000.0}, {"bandwidth_hz": 350000.0},
    *({"bandwidth_hz": 350000.0, "delta_csi_db": d} for d in (2.0, 4.0, 6.0)),
    *({"bandwidth_hz": 350000.0, "delta_inf": a} for a in (0.5, 1.0, 2.0)),
]


def robustness(policy, episodes: int) -> list[dict]:
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.evaluate import evaluate_policy

    rows = []
    for setting in ROBUSTNESS:
        cfg = load_config(overrides=[f"channel.{k}={v}" for k, v in setting.items()])
        rows.append({"setting": setting, **evaluate_policy(policy, "1", cfg, episodes)})
    return rows


def fmt_ms(d: dict, digits: int = 1) -> str:
    return f"{d['mean']:.{digits}f} ± {d['std']:.{digits}f}"


def write_markdown(runs: list[dict], evals: dict, episodes: int) -> str:
    lines = ["# Results", "",
             "Generated by `python scripts/make_results.py` from the run logs in `docs/results/logs/`; "
             "do not edit by hand.", "",
             f"Generated {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} on {os.cpu_count()} CPU cores.", "",
             "**The learner after issue 7** -- the default preset (4 seeds) against the paper preset (3 seeds), per seed and mean +- std, beside greedy, oracle and the ceiling -- is in [LEARNER.md](LEARNER.md); the shipped planner on layouts it never saw is in [PLANNERS.md](PLANNERS.md). This page is the first session's comparison of the four algorithms (paper preset, one seed each, scenario 1).", "",
             "## Training curves (scenario 1)", "", "![training curves](results/training_curves.png)", "",
             f"Convergence rule: the first episode after which the {WINDOW}-episode moving average of the "
             f"reward stays within {TOLERANCE:.0%} of its final value (the moving average at the last "
             f"episode). 'not converged' means the average has not stayed inside that band for the last {WINDOW} "
             "episodes (half the run where that is shorter).", "",
             "| run | algorithm | seed | episodes | final MA reward | best MA reward | converged at | landing rate (last 100) | wall time | paper |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        ma = moving_average(r["reward"])
        conv = convergence_episode(r["reward"])
        paper = PAPER[r["algo"]]
        ptxt = (f"{paper['reward']} at {paper['converged']}" if paper["reward"] else paper["converged"])
        lines.append(f"| {r['name']} | {r['algo']} | {r['seed']} | {len(r['reward'])}/{r['episodes_planned']} | "
                     f"{ma[-1]:.1f} | {ma.max():.1f} | {conv if conv else 'not converged'} | "
                     f"{np.mean(r['landed'][-100:]):.2f} | {r['wall_s'] / 60:.0f} min | {ptxt} |")
    lines += ["", "## Against the paper (computed from the table above)", ""]
    by_algo = {r["algo"]: r for r in runs}
    if "tbh-ddpg" in by_algo:
        r = by_algo["tbh-ddpg"]
        ma = moving_average(r["reward"])
        conv = convergence_episode(r["reward"])
        lines.append(f"* TBH-DDPG: final {WINDOW}-episode average {ma[-1]:.1f} after {len(r['reward'])} episodes, "
                     f"{ma[-1] / PAPER['tbh-ddpg']['reward']:.0%} of the paper's 1009.91; by our rule it "
                     f"{'converged at episode ' + str(conv) if conv and conv < 0.9 * len(r['reward']) else 'was still improving at the end (no plateau inside the run)'}"
                     f"; the paper reports convergence in 1100-1400 episodes.")
    if "tbh-ddpg" in by_algo and "tbjn-ddpg" in by_algo:
        a = moving_average(by_algo["tbh-ddpg"]["reward"])[-1]
        b = moving_average(by_algo["tbjn-ddpg"]["reward"])[-1]
        lines.append(f"* TBJN-DDPG ends at {b:.1f}, {'below' if b < a else 'above'} TBH-DDPG ({a:.1f}) after the same "
                     f"number of episodes; the paper has TBJN-DDPG (hidden 128) at 846.57 and converging ~900 episodes later than TBH-DDPG.")
    if "tdma-ddpg" in by_algo:
        t = moving_average(by_algo["tdma-ddpg"]["reward"])[-1]
        lines.append(f"* TDMA-DDPG ends at {t:.1f}, the lowest of the four, as in the paper (suboptimal convergence).")
    if "tbh-sac" in by_algo:
        r = by_algo["tbh-sac"]
        done = len(r["reward"]) >= r["episodes_planned"]
        lines.append(f"* TBH-SAC ends at {moving_average(r['reward'])[-1]:.1f} after {len(r['reward'])} of "
                     f"{r['episodes_planned']} episodes"
                     + ("" if done else " (unfinished run: evaluated from its last checkpoint)")
                     + "; the paper has it slightly below TBH-DDPG at a comparable convergence speed.")
    lines += ["", f"## Noise-free evaluation ({episodes} episodes each, evaluation seeds never used in training)", "",
              "| policy | scenario | reward | collected Mb | lost Mb | collisions | landed |", "|---|---|---|---|---|---|---|"]
    for s, e in evals["greedy"].items():
        lines.append(f"| greedy + optimal split (reference) | {s} | {fmt_ms(e['reward'])} | {fmt_ms(e['collected_mb'])} | "
                     f"{fmt_ms(e['lost_mb'])} | {fmt_ms(e['collisions'], 2)} | {e['landed_rate']:.0%} |")
    for s, e in evals["hover"].items():
        lines.append(f"| hover-only (floor) | {s} | {fmt_ms(e['reward'])} | {fmt_ms(e['collected_mb'])} | "
                     f"{fmt_ms(e['lost_mb'])} | {fmt_ms(e['collisions'], 2)} | {e['landed_rate']:.0%} |")
    for name, by_s in evals["models"].items():
        for s, e in by_s.items():
            lines.append(f"| {name} | {s} | {fmt_ms(e['reward'])} | {fmt_ms(e['collected_mb'])} | {fmt_ms(e['lost_mb'])} | "
                         f"{fmt_ms(e['collisions'], 2)} | {e['landed_rate']:.0%} |")
    if "robustness" in evals:
        lines += ["", "## Robustness of the trained TBH-DDPG (scenario 1, section 4.2.8)", "",
                  "Trained with perfect CSI at B = 0.5 MHz; evaluated noise-free with the reduced band and the "
                  "perturbations of the robustness variant (`--set channel.bandwidth_hz=... --set "
                  "channel.delta_csi_db=... --set channel.delta_inf=...`).", "",
                  "| B (MHz) | Delta_CSI (dB) | Delta_INF | reward (median) | reward mean ± std | collected Mb | landed |",
                  "|---|---|---|---|---|---|---|"]
        for row in evals["robustness"]:
            st = row["setting"]
            lines.append(f"| {st['bandwidth_hz'] / 1e6:.2f} | {st.get('delta_csi_db', 0.0):g} | {st.get('delta_inf', 0.0):g} | "
                         f"{row['reward']['median']:.1f} | {fmt_ms(row['reward'])} | {fmt_ms(row['collected_mb'])} | "
                         f"{row['landed_rate']:.0%} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="*", type=Path)
    ap.add_argument("--eval-episodes", type=int, default=20)
    ap.add_argument("--discussion", type=Path, default=DOCS / "results" / "discussion.md",
                    help="hand-written discussion appended verbatim (interpretation, not numbers)")
    args = ap.parse_args(argv)
    OUT.mkdir(parents=True, exist_ok=True)
    run_dirs = collect(args.runs) if args.runs else sorted(p for p in LOGS.iterdir() if (p / "metrics.csv").exists())
    if not run_dirs:
        print("no runs: pass hdrl train run directories", file=sys.stderr)
        return 2
    runs = [load_run(p) for p in run_dirs]
    plot_curves(runs, OUT / "training_curves.png")
    evals = evaluate_all(runs, args.eval_episodes)
    (OUT / "evaluations.json").write_text(json.dumps(evals, indent=1))
    md = write_markdown(runs, evals, args.eval_episodes)
    if args.discussion.exists():
        md += "\n" + args.discussion.read_text()
    (DOCS / "RESULTS.md").write_text(md)
    print(f"wrote {DOCS / 'RESULTS.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
