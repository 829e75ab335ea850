"""What the experiments cost: measured training rates and the estimate of every experiment.

``hdrl reproduce --calibrate`` trains every class of trial the plans contain (training preset x
algorithm x hidden size) for a few episodes, one at a time on one thread, with both levels'
``learning_starts`` lowered to 200 so that the networks update from the first episodes on (the
expensive part of a long run), and measures the seconds per training episode after the first
two and the seconds per evaluation episode of the learned planner and of the references.  It
writes ``reproduce/rates.yaml`` (package data).

:func:`estimate` multiplies each planned trial's episodes by its class's rate.  Trials shared by
several experiments are charged to the first one in report order (the others list them as
shared), and the reference policies' evaluation once per equal setting, as a sweep evaluates
it (:func:`reference_seconds`).  The estimate is an upper bound for the paper preset,
whose first ~330 episodes do not update the upper level (``learning_starts`` 30000 transitions)
and cost about half.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import yaml

from .. import PACKAGE_DIR
from .plan import Plan, TrainSpec, rate_key

RATES_PATH = PACKAGE_DIR / "reproduce" / "rates.yaml"
CALIBRATION_EPISODES = 8
REFERENCE_POLICIES_COST = ("greedy", "oracle")


def load_rates(path: Path = RATES_PATH) -> dict | None:
    if not Path(path).is_file():
        return None
    doc = yaml.safe_load(Path(path).read_text()) or {}
    doc["by_key"] = {(r["training_preset"], r["algo"], int(r["hidden"])): r for r in doc.get("rates", [])}
    return doc


def calibrate(plans: list[Plan], episodes: int = CALIBRATION_EPISODES, path: Path = RATES_PATH,
              log=sys.stderr) -> Path:
    """Measure every rate class of ``plans`` (see the module docstring) and write ``path``."""
    from hdrl_interfaces.config import load_config

    from ..learning.evaluate import evaluate_policy
    from ..learning.agents import LearnedPolicy
    from ..learning.train import TrainArgs, Trainer, read_metrics
    from ..policies import make_policy

    import torch

    torch.set_num_threads(1)  # as every trial runs (trial.run_trial): the rates are per core
    load_before = os.getloadavg()[0]
    classes: dict[tuple, TrainSpec] = {}
    for plan in plans:
        for trial in plan.trials.values():
            classes.setdefault(rate_key(trial.spec), trial.spec)
    rows = []
    ref_cost = []
    with tempfile.TemporaryDirectory(prefix="hdrl-calibrate-") as tmp:
        for k, (key, spec) in enumerate(sorted(classes.items())):
            overrides = spec.config_overrides() + ["agent.upper.learning_starts=200", "agent.lower.learning_starts=200"]
            cfg = load_config(None, overrides)
            run = Path(tmp) / f"{k}"
            t0 = time.monotonic()
            trainer = Trainer(TrainArgs(algo=spec.algo, scenario="1", episodes=episodes, seed=0, backend="direct",
                                        checkpoint_every=10**6, tensorboard=False, preset=spec.training_preset),
                              cfg, run)
            try:
                trainer.train(progress=False)
            finally:
                trainer.close()
            walls = [r["wall_s"] for r in read_metrics(run)][2:]
            policy = LearnedPolicy.load(run / "actors.pt", cfg.agent)
            te = time.monotonic()
            evaluate_policy(policy, "1", cfg, 2)
            eval_s = (time.monotonic() - te) / 2
            row = {"training_preset": key[0], "algo": key[1], "hidden": key[2],
                   "train_s_per_episode": round(statistics.mean(walls), 3),
                   "eval_s_per_episode": round(eval_s, 3)}
            rows.append(row)
            print(f"calibrate {k + 1}/{len(classes)}: {key}: {row['train_s_per_episode']} s/episode training, "
                  f"{row['eval_s_per_episode']} s/episode evaluation ({time.monotonic() - t0:.0f} s)", file=log,
                  flush=True)
        cfg = load_config()
        for name in REFERENCE_POLICIES_COST:
            te = time.monotonic()
            evaluate_policy(make_policy(name), "1", cfg, 3)
            ref_cost.append((time.monotonic() - te) / 3)
    doc = {"measured": time.strftime("%Y-%m-%d", time.gmtime()), "cpu_count": os.cpu_count(),
           "load_average": [round(load_before, 2), round(os.getloadavg()[0], 2)],  # 1-min, before / after
           "episodes": episodes, "learning_starts": 200,
           "reference_s_per_episode": {n: round(c, 4) for n, c in zip(REFERENCE_POLICIES_COST, ref_cost)},
           "rates": rows}
    header = ("# Written by `hdrl reproduce --calibrate` (hdrl_planner.reproduce.compute): seconds per training\n"
              "# episode with both levels updating (learning_starts 200), one trial at a time on one torch thread,\n"
              "# and seconds per noise-free evaluation episode.  Do not edit by hand; rerun the calibration.\n")
    Path(path).write_text(header + yaml.safe_dump(doc, sort_keys=False))
    return Path(path)


def trial_seconds(spec: TrainSpec, evals: list[tuple[int, int]], rates: dict) -> float | None:
    """Training + evaluation seconds of a trial's learned planner; ``evals``: (episodes, settings) per
    use.  The references' evaluation is :func:`reference_seconds`."""
    r = rates["by_key"].get(rate_key(spec))
    if r is None:
        return None
    s = spec.episodes * float(r["train_s_per_episode"])
    for episodes, settings in evals:
        s += episodes * settings * float(r["eval_s_per_episode"])
    return s


def reference_seconds(spec: TrainSpec, evaluate, episodes: int, rates: dict, charged: set) -> float:
    """Seconds of the reference policies' evaluation of one use of a trial (``evaluate``: its
    experiment's section, ``episodes`` per setting), for the settings whose references are not in
    ``charged`` yet (which it updates): a sweep evaluates the references of equal settings once
    (:class:`.trial.ReferenceResults`, over a :class:`.trial.ReferenceStore` on Ray: the four
    algorithms of one scenario, one node count or one preset share them).  Equal settings here: the
    same scenario, training config overrides, setting overrides, episodes and evaluation seed, as
    written in the experiment files.  The sweep's key is the resolved scenario and config, which two
    spellings of one setting share; so this never shares more than the sweep does (an upper bound),
    without loading a config per setting."""
    per_episode = rates.get("reference_s_per_episode", {})
    ref = sum(per_episode.values()) / max(len(per_episode), 1)
    s = 0.0
    for setting in evaluate.settings:
        key = (spec.scenario_ref(), tuple(spec.config_overrides()), tuple(setting.overrides), episodes,
               evaluate.seed, tuple(evaluate.references))
        if episodes > 0 and key not in charged:
            charged.add(key)
            s += episodes * len(evaluate.references) * ref
    return s


def observed_rates(plan: Plan, root: Path) -> dict[tuple[str, str, int], list[float]]:
    """Per rate class (:func:`rate_key`), the seconds per training episode the plan's done trials took
    themselves: their ``eval.json`` ``training_wall_s`` (the sum of the per-episode wall times of
    ``metrics.csv``, so a resumed trial counts every episode once) over their episodes, one value per
    trial (a trial shared by several experiments counted once).  These ran as the sweeps run, two
    trials at a time on the two cores, other work and pauses included: a check on the calibration,
    not a replacement for it."""
    from .plan import plan_done, read_eval_json, results_dir

    out: dict[tuple[str, str, int], list[float]] = {}
    seen: set[str] = set()
    for exp in plan.experiments:
        for tid in plan.by_experiment[exp.experiment]:
            spec = plan.trials[tid].spec
            if tid in seen or spec.episodes <= 0 or not plan_done(plan, root, exp.experiment, tid):
                continue
            wall = read_eval_json(results_dir(root, exp.experiment, tid) / "eval.json").get("training_wall_s")
            if wall:
                seen.add(tid)
                out.setdefault(rate_key(spec), []).append(float(wall) / spec.episodes)
    return out


def episodes_trained(runs_root: Path, spec: TrainSpec) -> int:
    """How many of the trial's training episodes its run in ``runs_root`` has (an interrupted
    training resumes from there, give or take the episodes since its last checkpoint); 0 where the
    run is missing or another version of its training preset began it (it trains afresh: the rule
    of :func:`.trial.set_aside_stale`)."""
    from .plan import episode_walls_s, preset_sha256
    from .trial import run_preset_sha

    run = Path(runs_root) / spec.trial_id
    if not run.is_dir() or run_preset_sha(run) not in (None, preset_sha256(spec.training_preset)):
        return 0
    return min(len(episode_walls_s(run)), spec.episodes)


def estimate(plan: Plan, rates: dict | None, root: Path | None = None, runs_root: Path | None = None) -> dict:
    """Per experiment: trials planned, trials it trains first ("new"), training episodes of those,
    CPU hours (None without rates), in report order; and the totals.

    Given ``root`` (a repository with committed results), each row also says what is left:
    ``left`` trials not done for this experiment and ``left_cpu_hours``, their evaluation plus the
    training of those no experiment has a result of yet, in ``plan`` or not
    (:func:`.plan.trained_before`; charged, like "new", to the first experiment in report order
    that still needs them).  A trial interrupted mid-way counts whole (an upper bound), unless
    ``runs_root`` (the local run directories) is given: then only its episodes not trained yet
    (:func:`episodes_trained`) are charged.  The report leaves it out, so that REPRODUCTION.md
    depends on the committed results only."""
    from .plan import plan_done, trained_before

    seen: set[str] = set()
    charged_left: set[str] = set()
    left_any: set[str] = set()
    out: dict = {"experiments": {}, "total": {"trials": len(plan.trials), "episodes": 0, "cpu_hours": 0.0}}
    trained: set[str] = set()
    if root is not None:
        out["total"].update(left=0, left_cpu_hours=0.0 if rates else None)
        trained = {tid for tid, trial in plan.trials.items() if trained_before(root, tid, trial.spec.training_preset)}
    missing_rates = False
    refs_charged: set = set()  # the reference evaluations charged, of the whole plan / of what is left
    refs_charged_left: set = set()
    for exp in plan.experiments:
        ids = plan.by_experiment[exp.experiment]
        ev = exp.evaluate
        n = ev.episodes_for(plan.reproduction_preset)
        new = [t for t in ids if t not in seen]
        seen.update(ids)
        episodes = sum(plan.trials[t].spec.episodes for t in new)
        secs = left_secs = 0.0
        left = {t for t in ids if not plan_done(plan, root, exp.experiment, t)} if root is not None else set()
        for tid in ids:
            trial = plan.trials[tid]
            train_s = eval_s = 0.0
            charge_left = tid in left and tid not in trained and tid not in charged_left
            if rates:
                if tid in new or charge_left:
                    train_s = trial_seconds(trial.spec, [], rates)
                    missing_rates |= train_s is None
                    train_s = train_s or 0.0
                eval_s = trial_seconds(TrainSpec(**{**trial.spec.__dict__, "episodes": 0}), [(n, len(ev.settings))],
                                       rates) or 0.0
                secs += reference_seconds(trial.spec, ev, n, rates, refs_charged)
                if tid in left:
                    left_secs += reference_seconds(trial.spec, ev, n, rates, refs_charged_left)
            secs += eval_s + (train_s if tid in new else 0.0)
            if tid in left:
                left_secs += eval_s
                if charge_left:
                    charged_left.add(tid)
                    done = episodes_trained(runs_root, trial.spec) if runs_root is not None else 0
                    left_secs += train_s * (1.0 - done / trial.spec.episodes) if trial.spec.episodes else train_s
        row = {"planned": len(ids), "new": len(new), "shared": len(ids) - len(new), "episodes": episodes,
               "cpu_hours": None if not rates else secs / 3600.0}
        if root is not None:
            row.update(left=len(left), left_cpu_hours=None if not rates else left_secs / 3600.0)
            left_any.update(left)
            out["total"]["left"] = len(left_any)
            if rates:
                out["total"]["left_cpu_hours"] += left_secs / 3600.0
        out["experiments"][exp.experiment] = row
        out["total"]["episodes"] += episodes
        out["total"]["cpu_hours"] += row["cpu_hours"] or 0.0
    if not rates:
        out["total"]["cpu_hours"] = None
    out["incomplete_rates"] = missing_rates
    return out
