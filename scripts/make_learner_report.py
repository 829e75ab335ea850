#!/usr/bin/env python3
"""docs/LEARNER.md: the default and paper presets, seed by seed, beside greedy, oracle and the ceiling.

    python scripts/make_learner_report.py --default RUN [RUN ...] --paper RUN [RUN ...]
        [--episodes 5] [--seed 424242] [--from-json]

Each RUN is a ``hdrl train`` run directory (metrics.csv, config.yaml and actors.pt, or
actors_best.pt when the run kept one: ``--select best`` / ``final``).  The script copies the small
logs to docs/results/logs/<run>/, draws the training curves (mean of the seeds' 100-episode moving
averages, shaded min-max), applies the convergence rule of scripts/make_results.py, evaluates every
model noise-free on scenarios 1-3 (``hdrl eval`` seeds) next to the greedy and oracle planners and
the ceiling, and writes docs/results/learner_report.json and docs/LEARNER.md.  ``--from-json``
only redraws the markdown from the JSON.  No number in LEARNER.md is typed by hand.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import shutil
import sys
from pathlib import Path

import numpy as np

from hdrl_planner.layouts import ORACLE_SHARE, generalisation_misses

os.environ.setdefault("MPLBACKEND", "Agg")
ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "results"
LOGS = OUT / "logs"
SCENARIOS = ("1", "2", "3")


def _results_module():
    spec = importlib.util.spec_from_file_location("make_results", ROOT / "scripts" / "make_results.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def copy_run(run: Path, select: str) -> Path:
    dest = LOGS / run.name
    dest.mkdir(parents=True, exist_ok=True)
    for name in ("metrics.csv", "config.yaml"):
        if (run / name).exists() and (run / name).resolve() != (dest / name).resolve():
            shutil.copy2(run / name, dest / name)
    for name in (("actors_best.pt", "actors.pt") if select == "best" else ("actors.pt", "actors_best.pt")):
        src = run / name
        if src.exists() and src.stat().st_size < 5 * 2**20:
            if src.resolve() != (dest / "actors.pt").resolve():
                shutil.copy2(src, dest / "actors.pt")
            break
    return dest


def unseen_layouts(cfg) -> list:
    """The generalisation set (``hdrl_planner.layouts.unseen_layouts``): generator layouts of an
    unseen seed, the hand-written layouts and the generator layouts in docs/results/layouts."""
    from hdrl_planner.layouts import unseen_layouts as layouts

    return [sc for _, sc in layouts(ROOT, cfg)]


_REFERENCES: dict[str, dict] = {}  # layout name -> greedy and oracle mean reward (one episodes/seed per report)


def evaluate_runs(runs: list[Path], episodes: int, seed: int, unseen: bool) -> list[dict]:
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.learning.train import read_metrics
    from hdrl_planner.policies import make_policy

    cfg = load_config()
    out = []
    for run in runs:
        row = {"run": run.name, **curve_stats(run), "eval": {}}
        policy = LearnedPolicy.load(run / "actors.pt")
        for key in SCENARIOS:
            r = evaluate_policy(policy, key, cfg, episodes, seed)
            row["eval"][key] = {"reward": r["reward"]["mean"], "landed": r["landed_rate"],
                                "collisions": r["collisions"]["mean"], "ceiling": r["ceiling"]}
        if unseen:  # layouts it never saw, each against greedy and the oracle on the same seeds
            rows = []
            for sc in unseen_layouts(cfg):
                got = evaluate_policy(policy, sc, cfg, episodes, seed)
                if sc.name not in _REFERENCES:  # the same seeds for every run: computed once per layout
                    _REFERENCES[sc.name] = {n: evaluate_policy(make_policy(n), sc, cfg, episodes, seed)["reward"]["mean"]
                                            for n in ("greedy", "oracle")}
                ref = _REFERENCES[sc.name]
                rows.append({"layout": sc.name, "reward": got["reward"]["mean"], "landed": got["landed_rate"],
                             "collisions": got["collisions"]["mean"], **ref})
            row["unseen"] = rows
        out.append(row)
        print(f"{run.name}: " + ", ".join(f"S{k} {v['reward']:.1f}" for k, v in row["eval"].items()),
              file=sys.stderr, flush=True)
    return out


def curve_stats(run: Path) -> dict:
    """Episodes, final 100-episode moving average and the convergence episode of a run's training
    curve.  Episodes flown by the experts (demonstrations, ``expert_driven`` = 1) are left out of the
    rule (they start the curve at the expert's level); the episode is counted from the run's start."""
    from hdrl_planner.learning.train import read_metrics

    mr = _results_module()
    rows = read_metrics(run)
    demos = sum(1 for r in rows if r.get("expert_driven") == 1.0)
    rewards = np.array([r["reward"] for r in rows if r.get("expert_driven") != 1.0])
    conv = mr.convergence_episode(rewards)
    return {"episodes": len(rows), "demonstrations": demos, "final_ma100": float(mr.moving_average(rewards)[-1]),
            "converged_episode": None if conv is None else conv + demos}


def references(episodes: int, seed: int) -> dict:
    from hdrl_planner.config import load_config
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.policies import make_policy

    cfg = load_config()
    return {name: {k: evaluate_policy(make_policy(name), k, cfg, episodes, seed)["reward"]["mean"] for k in SCENARIOS}
            for name in ("greedy", "oracle")}


def plot(groups: dict[str, list[Path]], path: Path) -> None:
    import matplotlib.pyplot as plt

    from hdrl_planner.learning.train import read_metrics

    mr = _results_module()
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, runs in groups.items():
        curves = [mr.moving_average(np.array([r["reward"] for r in read_metrics(run)])) for run in runs]
        n = min(len(c) for c in curves)
        stack = np.stack([c[:n] for c in curves])
        x = np.arange(1, n + 1)
        ax.plot(x, stack.mean(axis=0), label=f"{name} ({len(runs)} runs)")
        ax.fill_between(x, stack.min(axis=0), stack.max(axis=0), alpha=0.25)
    ax.set_xlabel("episode")
    ax.set_ylabel("training reward, 100-episode moving average")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def markdown(report: dict) -> str:
    refs = report["references"]
    lines = ["# The learner: default preset against the paper preset", "",
             "Generated by `python scripts/make_learner_report.py` from the run logs in "
             "`docs/results/logs/` (`docs/results/learner_report.json`).", "",
             f"Noise-free evaluation: {report['episodes']} episodes per scenario, `hdrl eval` seeds from "
             f"{report['seed']}; convergence: the first episode after which the 100-episode moving average "
             "stays within 5% of its final value (scripts/make_results.py), over the episodes the learner "
             "flew (the default preset's first 40 are flown by the experts), counted from the run's start.", "",
             *([f"Models: the groups run by the last call flew each run's "
                f"{'final actors (`actors.pt`)' if report['select'] == 'final' else 'best checkpoint (`actors_best.pt`)'}"
                f" (`--select {report['select']}`): {', '.join(f'`{g}`' for g in report.get('selected_groups', []))}; "
                "every other group the checkpoint its log folder holds (`docs/results/logs/<run>/actors.pt`).", ""]
               if report.get("select") else []),
             "![training curves](results/learner_curves.png)", ""]
    for preset, rows in report["presets"].items():
        lines += [f"## Preset `{preset}`", "",
                  "| run | episodes | final MA100 | converged at | S1 | S2 | S3 | landed | collisions |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            ev = r["eval"]
            landed = np.mean([v["landed"] for v in ev.values()])
            coll = np.mean([v["collisions"] for v in ev.values()])
            conv = r["converged_episode"] if r["converged_episode"] is not None else "not yet"
            lines.append(f"| {r['run']} | {r['episodes']} | {r['final_ma100']:.1f} | {conv} | "
                         + " | ".join(f"{ev[k]['reward']:.1f}" for k in SCENARIOS)
                         + f" | {100 * landed:.0f}% | {coll:.2f} |")
        if "one scenario" in preset:  # each model flies its own scenario; the others show it does not transfer
            lines.append("| **own scenario** | | | | " + " | ".join(
                f"**{r['eval'][k]['reward']:.1f}**" for k, r in zip(SCENARIOS, rows)) + " | | |")
        else:
            means = {k: [r["eval"][k]["reward"] for r in rows] for k in SCENARIOS}
            lines.append("| **mean +- std** | | | | " + " | ".join(
                f"**{np.mean(v):.1f} +- {np.std(v):.1f}**" for v in means.values()) + " | | |")
        lines.append("")
        if any("unseen" in r for r in rows):
            n = len(rows[0].get("unseen", []))
            lines += [f"Layouts the `{preset}` models never saw ({n} layouts of "
                      "`hdrl_planner.layouts.unseen_layouts`: 4 generator layouts of seed 555000 + k, the "
                      "hand-written layouts of tests/data/layouts, the generator layouts of docs/results/layouts"
                      + (f", then {n - 16} held-out generator layouts of seed 557000 + k" if n > 16 else
                         "; evaluated before the held-out layouts joined the set") + "):", "",
                      "| run | mean reward | landed | collisions | >= greedy | >= 95% of oracle | min reward / oracle |",
                      "|---|---|---|---|---|---|---|"]
            for r in rows:
                u = r.get("unseen", [])
                if not u:
                    continue
                misses = [generalisation_misses(x["reward"], x["greedy"], x["oracle"]) for x in u]
                ge = sum("below greedy" not in m for m in misses)
                ge95 = sum(not any(k.endswith("oracle") for k in m) for m in misses)
                lines.append(f"| {r['run']} | {np.mean([x['reward'] for x in u]):.1f} | "
                             f"{100 * np.mean([x['landed'] for x in u]):.0f}% | {np.mean([x['collisions'] for x in u]):.2f} | "
                             f"{ge}/{len(u)} | {ge95}/{len(u)} | {min(x['reward'] / x['oracle'] for x in u):.3f} |")
            lines.append("")
            misses = [f"{r['run']} on {x['layout']}: {x['reward']:.1f} (greedy {x['greedy']:.1f}, 95% of the oracle "
                      f"{ORACLE_SHARE * x['oracle']:.1f})" for r in rows for x in r.get("unseen", [])
                      if generalisation_misses(x["reward"], x["greedy"], x["oracle"])]
            lines += (["Below greedy or below 95% of the oracle:", ""] + [f"* {m}" for m in misses]
                      if misses else ["Every run reaches greedy and 95% of the oracle on every unseen layout."]) + [""]
    eff = OUT / "lower_split_efficiency.json"  # scripts/lower_split_efficiency.py
    if eff.exists():
        data = json.loads(eff.read_text())
        names = list(data["models"])
        lines += ["## The lower level alone", "",
                  "`python scripts/lower_split_efficiency.py` (`docs/results/lower_split_efficiency.json`): the climb "
                  "rule flies, and each slot's r_lo of a model's split is divided by that of the reward-aware split "
                  f"on the same channel (one episode per layout, seed {data['seed']}; summed over the episode).", "",
                  "| model | median | min | layouts |", "|---|---|---|---|"]
        for n in names:
            v = [row[n] for row in data["layouts"].values()]
            lines.append(f"| {n} (`{data['models'][n]}`) | {np.median(v):.3f} | {min(v):.3f} | {len(v)} |")
        lines.append("")
    ceiling = next(iter(report["presets"].values()))[0]["eval"]
    lines += ["## References (same seeds)", "", "| | S1 | S2 | S3 |", "|---|---|---|---|"]
    for name, vals in refs.items():
        lines.append(f"| {name} | " + " | ".join(f"{vals[k]:.1f}" for k in SCENARIOS) + " |")
    lines.append("| ceiling | " + " | ".join(f"{ceiling[k]['ceiling']:.1f}" for k in SCENARIOS) + " |")
    return "\n".join(lines) + "\n"


#: the run groups of the report, in report order: (option, group name in LEARNER.md, what its runs are)
GROUPS = (
    ("--default", "default", "runs of the default preset"),
    ("--paper", "paper", "runs of the paper preset"),
    ("--every-period", "default with updates after every period (update_every 1)",
     "default-preset runs with agent.upper.update_every=1, agent.lower.update_every=1 (updates after every "
     "flight period, as Algorithm 1)"),
    ("--field-mlp", "default with the MLP upper actor (upper_actor mlp)",
     "default-preset runs with the MLP upper actor (agent.upper_actor=mlp), the default preset before the "
     "per-option actor"),
    ("--climb", "default with the climb expert (planner+scaled+land)",
     "default-preset runs with the climb expert (agent.upper_inputs=planner+scaled+land, "
     "agent.upper_expert=climb), the default preset before the field expert"),
    ("--reach", "default with the reach expert (planner+reach+land)",
     "default-preset runs with the reach expert (agent.upper_inputs=planner+reach+land, agent.upper_expert=reach)"),
    ("--no-land", "default without the land flag (planner+scaled)",
     "default-preset runs with agent.upper_inputs=planner+scaled (no land-now flag)"),
    ("--previous", "default, previous inputs (planner / nodes / mlp)",
     "runs of the previous default preset (agent.upper_inputs=planner, lower_inputs=nodes, lower_actor=mlp)"),
    ("--gated", "default + planner+gated", "default-preset runs with agent.upper_inputs=planner+gated"),
    ("--anneal", "default with the upper imitation weight annealed 50 -> 2",
     "default-preset runs with the upper imitation weight annealed (agent.upper.expert_anneal_episodes=500, "
     "agent.upper.expert_weight_final=2)"),
    ("--best-of", "default with the best-of expert (upper_expert field+greedy)",
     "default-preset runs with agent.upper_expert=field+greedy (per episode the better of the field rule and "
     "greedy labels the upper level)"),
    ("--field-variants", "default with the field-rule variants (horizons 4 and 8, step weight 0.3, best way home)",
     "default-preset runs with agent.potential_horizons_slots=[4,8], agent.field_step_weight=0.3, "
     "agent.field_return=best"),
    ("--before-steady", "default before the steady save and the band-split stay test (slot save, full-band test)",
     "runs of the default preset of 2026-12-23 evening, before agent.lower_expert_save steady and "
     "agent.field_stay_check band_split (the shipped model until 2026-12-24)"),
    ("--before-normalised", "default before the normalised potential (raw potential, move cost 0.01, unclipped step term)",
     "runs of the default preset of 2026-12-23 before agent.potential_normalised, agent.field_move_cost 0.02 "
     "and agent.field_step_cap 0.25 (the shipped model until the evening of 2026-12-23)"),
    ("--before-landing-fixes", "default before the stay rule, the softmax critic and the land column",
     "runs of the default preset of 2026-12-22 (no agent.field_stay, the upper critic on the raw scores, the "
     "land-now flag among the shared inputs), the shipped model until 2026-12-23"),
    ("--field-only", "default before the field-rule variants and the save margin (field rule, exact split)",
     "runs of the default preset of 2026-12-21 (the field rule with horizon 16, no step weight, the exact "
     "reward-aware split as the lower label), the shipped model until 2026-12-22"),
    ("--save-margin", "default before the variants, with the save margin (lower_expert_margin_mb 0.1)",
     "runs of the 2026-12-21 default preset with agent.lower_expert_margin_mb=0.1 alone"),
    ("--per-scenario", "default with the previous inputs, one scenario each",
     "default-preset runs trained on one scenario each (the paper's Fig. 10 setting)"),
)


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for flag, _name, what in GROUPS:
        p.add_argument(flag, nargs="*", default=[], metavar="RUN", help=what)
    p.add_argument("--keep-previous", action="store_true",
                   help="keep, as they are in learner_report.json, the groups not given on this command line")
    p.add_argument("--select", default="final", choices=("final", "best"))
    p.add_argument("--episodes", type=int, default=5)
    p.add_argument("--seed", type=int, default=424242)
    p.add_argument("--from-json", action="store_true")
    args = p.parse_args()
    js = OUT / "learner_report.json"
    if args.from_json:
        report = json.loads(js.read_text())
        for rows in report["presets"].values():  # the curve statistics come from the logs when present
            for r in rows:
                if (LOGS / r["run"] / "metrics.csv").exists():
                    r.update(curve_stats(LOGS / r["run"]))
        js.write_text(json.dumps(report, indent=1))
        groups = {name: [LOGS / r["run"] for r in rows] for name, rows in report["presets"].items()}
        if all((run / "metrics.csv").exists() for runs in groups.values() for run in runs):
            plot(groups, OUT / "learner_curves.png")
    else:
        given = [(name, getattr(args, flag[2:].replace("-", "_"))) for flag, name, _what in GROUPS]
        groups = {name: [copy_run(Path(r), args.select if name.startswith("default") else "final") for r in runs]
                  for name, runs in given if runs}
        report = {"episodes": args.episodes, "seed": args.seed, "select": args.select,
                  "selected_groups": [name for name in groups if name.startswith("default")],
                  "presets": {name: evaluate_runs(runs, args.episodes, args.seed, unseen=name.startswith("default")
                                                  and "one scenario" not in name)
                              for name, runs in groups.items()},
                  "references": references(args.episodes, args.seed)}
        if args.keep_previous and js.exists():  # groups not re-run keep their rows (and their layout count)
            for name, rows in json.loads(js.read_text())["presets"].items():
                if name not in report["presets"] and name != "default":
                    report["presets"][name] = rows
                    groups[name] = [LOGS / r["run"] for r in rows]
        plot(groups, OUT / "learner_curves.png")
        js.write_text(json.dumps(report, indent=1))
    (ROOT / "docs" / "LEARNER.md").write_text(markdown(report))
    print(f"wrote {js} and docs/LEARNER.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
