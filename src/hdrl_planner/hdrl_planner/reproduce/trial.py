"""One trial: train (or resume, or skip when finished), then evaluate for each experiment that needs it.

:func:`run_trial` takes a work item of :func:`.plan.missing_work` (plain data) and needs no Ray, so
it runs the same in a Ray Tune worker, in the serial fallback and in the tests:

1. Training: ``runs/reproduce/<trial_id>/`` is an ordinary ``hdrl train`` run directory
   (:class:`~hdrl_planner.learning.train.Trainer`, direct backend, one torch thread, no
   TensorBoard, checkpoint every 50 episodes).  A directory with ``actors.pt`` and all episodes in
   ``metrics.csv`` is finished and not touched; one with ``config.yaml`` but no final actors was
   interrupted and resumes exactly from its last checkpoint (``hdrl train --resume``).
2. Evaluation, per experiment: every setting of its ``evaluate`` section (``--set`` overrides on
   top of the training config), ``episodes`` noise-free episodes of the learned planner and of
   each reference policy (greedy, oracle) on the same seeds, with the reward ceiling; optionally
   one traced episode (trajectory, cumulative data per node, bandwidth shares per 12 slots).  The
   trials of one serial run share the reference results of equal settings (:class:`ReferenceResults`).
3. Results, per experiment, through ``sink.write(relative path, bytes)`` (a Ray actor on the
   driver's machine when the trial runs on a cluster): ``metrics.csv`` (the training curve,
   trimmed to the columns the report reads), ``eval.json`` (written last: it marks the trial done)
   and, where the experiment keeps them or another experiment shares the training, and they are
   at most 1 MB, ``actors.pt``.
4. A shared training that runs/ does not hold (a fresh clone, another machine) but whose actors and
   curve an earlier sweep committed is not trained again: :func:`restore_committed` makes its run
   directory from them, and the trial only evaluates.

A trial holds its lock (:mod:`.lock`) while it runs: a second ``hdrl reproduce --run`` on the same
runs directory skips it with :class:`~.lock.TrialBusy` instead of training it twice, and one that
takes the lock after the other finished the trial finds its results and does nothing
(:func:`not_done_yet`).
"""

from __future__ import annotations

import copy
import csv
import io
import json
import math
import os
import re
import sys
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .lock import trial_lock
from .plan import (RESULTS_SUBDIR, TrainSpec, episode_walls_s, eta_min, is_done, preset_sha256, preset_sha256_in,
                   read_eval_json, recorded_preset_sha256)

ACTORS_LIMIT = 2**20  # actors.pt committed only up to 1 MB
METRIC_COLUMNS = ("episode", "reward", "collected_mb", "lost_mb", "collisions", "landed", "crashed",
                  "flight_periods", "expert_driven", "wall_s")
TRACE_BLOCK = 12  # bandwidth shares averaged over every 12 slots (Fig. 7)
REPORT_EVERY_S = 5.0
CHECKPOINT_EVERY = 50  # episodes between checkpoints (an interrupted trial loses at most these)


#: Modules no trial runs (the ROS side: they need rclpy), left out of :func:`load_trial_code`.
NOT_TRIAL_CODE = re.compile(r"\.(ros|bag|launch|node|runtime|fastwait|rosenv)(\.|$)|\.__main__$")
TRIAL_PACKAGES = ("hdrl_interfaces", "uav_sim", "iot_field", "hdrl_planner")


def load_trial_code() -> list[str]:
    """Import every module a trial may run (all of :data:`TRIAL_PACKAGES` but :data:`NOT_TRIAL_CODE`),
    so that a sweep runs the code it started with to the end.  A module imported lazily hours
    later is read from the working tree as it is then: edited or checked out meanwhile, it can fail
    against the modules already loaded (seen: two trials that trained 2500 episodes failed their
    evaluation with an ImportError after an edit of learning/).  Returns the modules imported now."""
    import importlib
    import pkgutil

    loaded = []

    def walk(name: str) -> None:
        try:
            module = importlib.import_module(name)
        except ImportError:  # an optional dependency this machine lacks: a trial that needs it fails as before
            return
        if not hasattr(module, "__path__"):
            return
        for info in pkgutil.iter_modules(module.__path__, name + "."):
            if NOT_TRIAL_CODE.search(info.name):
                continue
            if info.name not in sys.modules:
                loaded.append(info.name)
            walk(info.name)

    for package in TRIAL_PACKAGES:
        walk(package)
    return loaded


class FileSink:
    """Writes results under a root directory (the serial path, and the Ray sink actor's body)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    def write(self, relpath: str, data: bytes) -> str:
        path = self.root / relpath
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(data)
        os.replace(tmp, path)
        return str(path)


def print_progress(metrics: dict) -> None:
    """The serial path's progress line (Ray Tune shows the same metrics in its table).  A value that
    does not apply (NaN: the evaluation has no 100-episode average) is left out."""
    def value(name: str) -> str:
        v = float(metrics[name])
        return "" if math.isnan(v) else f"  {name} {v:9.2f}"

    print(f"[{metrics['trial_id']}] {metrics['phase']:<5} episode {metrics['episode']}/{metrics['episodes']}"
          f"{value('reward')}{value('avg100')}  {metrics['ep_per_min']:6.1f} ep/min  "
          f"ETA {metrics['eta_min']:.1f} min", file=sys.stderr, flush=True)


# ---- training --------------------------------------------------------------------------------------
def training_complete(run: Path, episodes: int) -> bool:
    if not (run / "actors.pt").is_file() or not (run / "metrics.csv").is_file():
        return False
    return len(episode_walls_s(run)) >= episodes  # one row per finished episode


def restore_committed(root: str | Path, trial_id: str, run: Path, episodes: int,
                      preset_sha: str | None = None) -> bool:
    """Make ``run`` a finished training from the committed results of ``trial_id`` (any experiment's
    ``actors.pt``, a ``metrics.csv`` with every episode and the ``dims`` of an ``eval.json``); False,
    and nothing written, when they are not all there or ``run`` already exists.  Given
    ``preset_sha``, only results trained by that version of the preset are used (a stale training
    is trained again, not restored)."""
    if run.exists():
        return False
    dirs = sorted((Path(root) / RESULTS_SUBDIR).glob(f"*/{trial_id}"))
    if preset_sha is not None:
        dirs = [d for d in dirs if (d / "eval.json").is_file()
                and recorded_preset_sha256(root, d.parent.name, trial_id) in (None, preset_sha)]
    actors = next((d / "actors.pt" for d in dirs if (d / "actors.pt").is_file()), None)
    metrics = next((d / "metrics.csv" for d in dirs if (d / "metrics.csv").is_file()), None)
    evals = [d / "eval.json" for d in dirs if (d / "eval.json").is_file()]
    if actors is None or metrics is None or not evals:
        return False
    if len(episode_walls_s(metrics.parent)) < episodes:  # one row per finished episode
        return False
    import yaml

    dims = read_eval_json(evals[0]).get("dims") or {}
    run.mkdir(parents=True)
    (run / "actors.pt").write_bytes(actors.read_bytes())
    (run / "metrics.csv").write_bytes(metrics.read_bytes())
    (run / "config.yaml").write_text(yaml.safe_dump({"dims": dims, "restored_from": [str(actors), str(metrics)]}))
    trained_by = preset_sha256_in(actors.parent / "eval.json")
    if trained_by is not None:  # the restored training is that version's (set_aside_stale reads it)
        (run / PRESET_FILE).write_text(trained_by + "\n")
    return True


def _restored_preset_sha(run: Path) -> str | None:
    """For a run restored from the committed results before restores recorded :data:`PRESET_FILE`:
    the preset hash recorded beside the actors it was restored from (None: not restored, or unknown)."""
    config = run / "config.yaml"
    if not config.is_file():
        return None
    import yaml

    try:
        sources = (yaml.safe_load(config.read_text()) or {}).get("restored_from") or []
    except yaml.YAMLError:
        return None
    actors = next((Path(p) for p in sources if str(p).endswith("actors.pt")), None)
    if actors is None:
        return None
    return preset_sha256_in(actors.parent / "eval.json")  # a corrupt one stops with its name (read_eval_json)


#: In a trial's run directory: the SHA-256 of the training preset file that trains it.
PRESET_FILE = "preset.sha256"


def run_preset_sha(run: Path) -> str | None:
    """The SHA-256 of the training preset file that trained the run directory ``run``: its
    :data:`PRESET_FILE`, else (a run restored from the committed results before restores recorded
    the file) the hash recorded beside the actors it was restored from; None when neither says."""
    recorded = run / PRESET_FILE
    return recorded.read_text().strip() if recorded.is_file() else _restored_preset_sha(run)


def set_aside_stale(run: Path, preset_sha: str) -> Path | None:
    """Rename ``run`` to ``<run>.stale-<8 hex>`` when another version of its training preset trained
    it (its :data:`PRESET_FILE` records another hash), so that the trial trains afresh instead of
    resuming or reusing it; returns the new path (None when nothing was moved).  A run restored from
    the committed results without the file is judged by the hash recorded beside the actors it was
    restored from (a restore of a stale training would otherwise pass for a finished one and be
    evaluated under today's hash); a run without either is kept."""
    old = run_preset_sha(run) or preset_sha
    if old == preset_sha:
        return None
    dest = run.with_name(f"{run.name}.stale-{old[:8]}")
    k = 1
    while dest.exists():
        dest, k = run.with_name(f"{run.name}.stale-{old[:8]}-{k}"), k + 1
    run.rename(dest)
    print(f"{run}: trained by another version of its training preset; moved to {dest.name}, training afresh",
          file=sys.stderr, flush=True)
    return dest


def _trainer_class():
    from ..learning.train import Trainer

    class ReportingTrainer(Trainer):
        """Trainer that hands every training episode's row to ``on_episode`` (progress)."""

        on_episode: Callable[[int, dict], None] | None = None

        def run_episode(self, episode, explore=True, learn=True):
            row = super().run_episode(episode, explore, learn)
            if learn and self.on_episode is not None:
                self.on_episode(episode, row)
            return row

    return ReportingTrainer


def train(spec: TrainSpec, run: Path, report: Callable[[dict], None] | None, trial_id: str,
          stop_asked: Callable[[], bool] | None = None, pace_profile_s: list | None = None) -> dict:
    """Train ``spec`` in ``run`` (fresh, resumed, or already finished); returns what happened.
    ``stop_asked``: polled once per episode, True stops the training as a SIGTERM does
    (:attr:`~hdrl_planner.learning.train.Trainer.stop_asked`).  ``pace_profile_s``: the profile of
    the trial's class, for the ETA of its progress (:func:`.plan.eta_min`)."""
    from hdrl_interfaces.config import load_config

    from ..learning.train import TrainArgs
    from ..learning.utils import set_single_thread

    set_single_thread()
    set_aside_stale(run, preset_sha256(spec.training_preset))
    if training_complete(run, spec.episodes):
        return {"training": "finished before"}
    run.mkdir(parents=True, exist_ok=True)
    (run / PRESET_FILE).write_text(preset_sha256(spec.training_preset) + "\n")
    cls = _trainer_class()
    resumed = (run / "config.yaml").is_file()
    if resumed:
        targs, cfg = cls.read_run_config(run)
        want = (spec.algo, str(spec.seed), spec.episodes)
        have = (targs.algo, str(targs.seed), targs.episodes)
        if want != have:
            raise RuntimeError(f"{run}: holds a run of {have}, the trial {trial_id} needs {want}; remove it")
    else:
        cfg = load_config(None, spec.config_overrides())
        targs = TrainArgs(algo=spec.algo, scenario=spec.scenario_ref(), episodes=spec.episodes, seed=spec.seed,
                          backend=spec.backend, checkpoint_every=CHECKPOINT_EVERY, tensorboard=False,
                          preset=spec.training_preset)
    trainer = cls(targs, cfg, run)
    t0 = time.monotonic()
    start = {"episode": None}
    rewards: list[float] = []
    walls: list[float] = []  # seconds of each episode, by episode (NaN before this process began)
    last = {"t": 0.0, "episode_end": t0}

    def on_episode(episode: int, row: dict) -> None:
        if start["episode"] is None:
            start["episode"] = episode
            walls.extend([float("nan")] * episode)
        rewards.append(float(row["reward"]))
        now = time.monotonic()
        walls.append(now - last["episode_end"])
        last["episode_end"] = now
        done_here = episode + 1 - start["episode"]
        rate = done_here / max(now - t0, 1e-9) * 60.0
        final = episode + 1 >= spec.episodes
        if report is not None and (final or now - last["t"] >= REPORT_EVERY_S):
            last["t"] = now
            eta = eta_min(walls, spec.episodes, pace_profile_s)  # not None: this episode is timed
            report({"trial_id": trial_id, "phase": "train", "episode": episode + 1, "episodes": spec.episodes,
                    "reward": float(row["reward"]), "avg100": float(np.mean(rewards[-100:])),
                    "ep_per_min": rate, "eta_min": eta})

    trainer.on_episode = on_episode
    trainer.stop_asked = stop_asked
    try:
        trainer.train(resume=resumed, progress=False)
    finally:
        trainer.close()
    return {"training": "resumed" if resumed else "trained", "train_wall_s": time.monotonic() - t0}


# ---- evaluation ------------------------------------------------------------------------------------
def _round(x: Any, digits: int = 3) -> Any:
    if isinstance(x, float):
        return round(x, digits) if math.isfinite(x) else None
    if isinstance(x, dict):
        return {k: _round(v, digits) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_round(v, digits) for v in x]
    return x


def trace_episode(policy, scenario, cfg, seed: int) -> dict:
    from ..envs import make_sim
    from ..plotting import block_mean
    from ..runner import EpisodeTrace, run_episode

    sim = make_sim(scenario, cfg, "direct")
    tr = EpisodeTrace()
    summary = run_episode(sim, policy, seed, tr)
    a = tr.arrays()
    return _round({
        "seed": seed, "reward": summary["reward"], "collected_mb": summary["collected_mb"],
        "landed": bool(summary["landed"]), "crashed": bool(summary["crashed"]), "collisions": summary["collisions"],
        "cells": a["cells"].tolist(), "cumulative_collected_mb": a["cumulative_collected_mb"].tolist(),
        "bandwidth_ratio_block": block_mean(a["bandwidth_ratio"], TRACE_BLOCK).tolist(), "block": TRACE_BLOCK,
    })


class _EvalProgress:
    """Progress over every evaluation episode of one experiment's evaluation (``total``), reported
    at most every REPORT_EVERY_S seconds and at the end."""

    def __init__(self, total: int, report: Callable[[dict], None] | None, trial_id: str, experiment: str):
        self.total, self.report, self.trial_id, self.experiment = total, report, trial_id, experiment
        self.count, self.t0 = 0, time.monotonic()
        self.last = self.t0

    def of(self, policy: str) -> Callable[[int, dict], None]:
        """The ``on_episode`` callback of :func:`evaluate_policy` for ``policy``."""
        return lambda _k, summary: self.advance(policy, 1, float(summary["reward"]))

    def advance(self, policy: str, episodes: int, reward: float) -> None:
        self.count += episodes
        now = time.monotonic()
        if self.report is not None and (self.count == self.total or now - self.last >= REPORT_EVERY_S):
            self.last = now
            rate = self.count / max(now - self.t0, 1e-9) * 60.0
            self.report({"trial_id": self.trial_id, "phase": f"eval {self.experiment} {policy}",
                         "episode": self.count, "episodes": self.total, "reward": reward, "avg100": float("nan"),
                         "ep_per_min": rate, "eta_min": (self.total - self.count) / max(rate, 1e-9)})


class ReferenceStore:
    """Reference results by their :class:`ReferenceResults` key, shared by the trials of one Ray
    sweep: :func:`.sweep.run_ray` runs one as a Ray actor on the driver's machine, and each trial's
    :class:`ReferenceResults` asks it before evaluating and hands it what it evaluated.  Two trials
    that need one result at the same moment both evaluate it (the first one's is kept)."""

    def __init__(self) -> None:
        self._results: dict[tuple, dict] = {}

    def get(self, key: tuple) -> dict | None:
        return self._results.get(key)

    def put(self, key: tuple, result: dict) -> None:
        self._results.setdefault(key, result)


class ReferenceResults:
    """The reference results (greedy, oracle) already evaluated, by everything that decides them:
    the policy, the scenario and the whole configuration (``canonical_json``), the episodes and the
    evaluation seed.

    One object serves the trials that one ``--serial`` run evaluates one after another: the four
    algorithms of a Fig. 9 scenario or a Fig. 11 node count train on the same configuration, so
    their references are the same episodes (Fig. 9's 500 oracle episodes cost about 5 CPU min
    each time).  On Ray each trial has its own, over the sweep's :class:`ReferenceStore`
    (``store``: the store or a Ray actor handle of one).  In memory only (a result never outlives
    the code that computed it)."""

    def __init__(self, store=None) -> None:
        self._results: dict[tuple, dict] = {}
        self._store = store

    def __len__(self) -> int:
        return len(self._results)

    def evaluate(self, name: str, scenario, cfg, episodes: int, seed: int, progress: _EvalProgress) -> dict:
        """:func:`evaluate_policy` of the reference policy ``name``, or a copy of its earlier result."""
        from hdrl_interfaces.scenario import canonical_json

        from ..learning.evaluate import evaluate_policy
        from ..policies import make_policy

        layouts = scenario if isinstance(scenario, list) else [scenario]  # a folder's (plan.trial_layouts)
        key = (name, tuple(canonical_json(sc, cfg) for sc in layouts), int(episodes), int(seed))
        if key not in self._results and self._store is not None:
            found = _call(self._store.get, key)
            if found is not None:
                self._results[key] = found
        if key in self._results:
            progress.advance(f"{name} (shared with an earlier trial)", episodes * len(layouts),
                             float(self._results[key]["reward"]["mean"]))
        else:
            self._results[key] = evaluate_policy(make_policy(name), scenario, cfg, episodes, seed,
                                                 on_episode=progress.of(name))
            if self._store is not None:
                _call(self._store.put, key, self._results[key])
        return copy.deepcopy(self._results[key])


def _call(method, *args):
    """``method(*args)``, or through Ray where ``method`` is a Ray actor's (a sink, a store)."""
    if hasattr(method, "remote"):
        import ray

        return ray.get(method.remote(*args))
    return method(*args)


def evaluate(spec: TrainSpec, actors: Path, ev: dict, report: Callable[[dict], None] | None,
             trial_id: str, references: ReferenceResults) -> dict:
    """One experiment's evaluation of the trial (the module docstring, 2); the reference results
    come through ``references`` (shared with whatever else it serves)."""
    from hdrl_interfaces.config import load_config

    from ..learning.agents import LearnedPolicy
    from ..learning.evaluate import EVAL_SEED_BASE, evaluate_policy
    from .plan import trial_layouts

    out: dict[str, Any] = {"settings": []}
    n = int(ev["episodes"])
    # each setting's configuration and layouts, read under that configuration
    configs = [load_config(None, spec.config_overrides() + list(setting["overrides"])) for setting in ev["settings"]]
    layouts_of = [trial_layouts(spec.scenario_ref(), cfg) for cfg in configs]
    # progress over every evaluation episode of this experiment: settings x layouts x (learned + references)
    progress = _EvalProgress(sum(len(layouts) for layouts in layouts_of) * n * (1 + len(ev["references"])),
                             report, trial_id, ev["experiment"])

    for k, (setting, cfg, layouts) in enumerate(zip(ev["settings"], configs, layouts_of)):
        # a scenario alone, or a folder's layouts (each episode seed on each layout, pooled)
        scenario = layouts[0] if len(layouts) == 1 else layouts
        policy = LearnedPolicy.load(actors, cfg.agent)
        for layout in layouts:
            policy.check_scenario(layout, cfg)
        row: dict[str, Any] = {"label": setting["label"], "overrides": list(setting["overrides"]),
                               "x": setting.get("x"), "group": setting.get("group", "")}
        if n > 0:
            row["learned"] = evaluate_policy(policy, scenario, cfg, n, ev["seed"], on_episode=progress.of("learned"))
            for name in ev["references"]:
                row[name] = references.evaluate(name, scenario, cfg, n, ev["seed"], progress)
            row["ceiling"] = row["learned"].get("ceiling")
        if ev.get("trace") and k == 0:
            out["trace"] = trace_episode(policy, layouts[0], cfg, EVAL_SEED_BASE + ev["seed"] * 10_007)
        out["settings"].append(row)
    return out


def trimmed_metrics(run: Path) -> bytes:
    """metrics.csv with the report's columns only, numbers rounded (a 2500-episode run: ~120 kB)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(METRIC_COLUMNS)
    with (run / "metrics.csv").open() as f:
        for r in csv.DictReader(f):
            vals = []
            for c in METRIC_COLUMNS:
                v = r.get(c, "")
                try:
                    x = float(v)
                    vals.append(str(int(x)) if x.is_integer() and c != "reward" else f"{x:.3f}".rstrip("0").rstrip("."))
                except ValueError:
                    vals.append(v)
            w.writerow(vals)
    return buf.getvalue().encode()


def run_trial(work: dict, root: str | Path, runs_root: str | Path, sink=None,
              report: Callable[[dict], None] | None = print_progress,
              references: ReferenceResults | None = None,
              stop_asked: Callable[[], bool] | None = None, sweep: tuple[int, str] | None = None) -> dict:
    """Train and evaluate one work item (see the module docstring) under its :func:`trial_lock`;
    returns a summary dict.  Raises :class:`TrialBusy` when another process holds the lock.
    ``references``: reference results shared with the caller's other trials (:class:`ReferenceResults`;
    without, the trial's own experiments still share theirs, e.g. Table 5's and Table 6's of one model).
    ``stop_asked``: see :func:`train` (the training raises
    :class:`~hdrl_planner.learning.stopping.StopRequested`, with a checkpoint).
    ``sweep``: the (process id, host) of the sweep's process, written into the lock where it is
    not this process (a Ray trial's driver: the one to signal, :mod:`.lock`)."""
    load_trial_code()  # the first trial of a process loads it all; the others find it loaded
    with trial_lock(runs_root, work["trial_id"], sweep):
        work = not_done_yet(work, root)
        if not work["evals"]:
            return {"trial_id": work["trial_id"], "training": "done by another process", "written": []}
        return _run_trial(work, root, runs_root, sink, report, references, stop_asked)


def not_done_yet(work: dict, root: str | Path) -> dict:
    """The work item without the evaluations whose result another process wrote after the item was
    planned: two sweeps on one checkout (an overlapping ``--only``) plan the same trials, and the
    one that takes a trial's lock after the other released it finds the results there.  A result
    is looked for where ``root`` is (on a Ray cluster's other machines it is not there, and the
    trial runs as planned)."""
    tid, preset = work["trial_id"], work["train"]["training_preset"]
    evals = [ev for ev in work["evals"] if not is_done(Path(root), ev["experiment"], tid, preset)]
    return work if len(evals) == len(work["evals"]) else {**work, "evals": evals}


def _run_trial(work: dict, root: str | Path, runs_root: str | Path, sink, report,
               references: ReferenceResults | None, stop_asked: Callable[[], bool] | None) -> dict:
    import torch

    torch.set_num_threads(1)
    spec = TrainSpec(**{**work["train"], "overrides": tuple(work["train"]["overrides"])})
    tid = work["trial_id"]
    assert spec.trial_id == tid, (spec.trial_id, tid)
    sink = sink or FileSink(root)
    run = Path(runs_root) / tid
    if work.get("shared") and restore_committed(root, tid, run, spec.episodes, preset_sha256(spec.training_preset)):
        info = {"training": "restored from the committed results"}
    else:
        info = train(spec, run, report, tid, stop_asked, work.get("pace_profile_s"))
    actors = run / "actors.pt"
    written = []
    references = references if references is not None else ReferenceResults()  # shared by its experiments
    for ev in work["evals"]:
        t0 = time.monotonic()
        result = evaluate(spec, actors, ev, report, tid, references)
        rel = RESULTS_SUBDIR / ev["experiment"] / tid
        if ev.get("metrics", True):
            written.append(_write(sink, rel / "metrics.csv", trimmed_metrics(run)))
        actors_bytes = actors.stat().st_size
        if (ev.get("keep_actors") or work.get("shared")) and actors_bytes <= ACTORS_LIMIT:
            written.append(_write(sink, rel / "actors.pt", actors.read_bytes()))
        wall = _training_wall_s(run)
        dims = _run_dims(run)
        doc = {"trial_id": tid, "experiment": ev["experiment"], "variant": ev["variant"],
               "reproduction_preset": ev["reproduction_preset"], "train": {**work["train"]},
               "training_wall_s": wall, "eval_wall_s": time.monotonic() - t0, "actors_bytes": actors_bytes,
               "dims": dims, "eval_episodes": ev["episodes"], "eval_seed": ev["seed"], "cpu_count": os.cpu_count(),
               "finished": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
               "preset_sha256": preset_sha256(spec.training_preset), **result}
        written.append(_write(sink, rel / "eval.json", dumps(doc).encode()))
    return {"trial_id": tid, **info, "written": written}


def _write(sink, rel: Path, data: bytes):
    return _call(sink.write, str(rel), data)  # a FileSink, or a Ray actor handle of one


def dumps(doc: dict) -> str:
    """JSON with one key per line but lists of numbers on one line (per-episode rewards, traces)."""
    text = json.dumps(_round(doc, 4), indent=1)
    return re.sub(r"\[[-0-9.eE,\s]*\]", lambda m: re.sub(r"\s+", "", m.group(0)).replace(",", ", "), text) + "\n"


def _run_dims(run: Path) -> dict:
    import yaml

    meta = yaml.safe_load((run / "config.yaml").read_text())
    return dict(meta.get("dims") or {})


def _training_wall_s(run: Path) -> float:
    """The run's training seconds: the sum of its episodes' wall times (those it recorded)."""
    return sum((w for w in episode_walls_s(run) if not math.isnan(w)), 0.0)
