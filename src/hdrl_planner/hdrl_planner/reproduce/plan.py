"""Trials: an experiment and a reproduction preset expanded into training runs with stable ids.

A trial is one training run, fixed by its :class:`TrainSpec` (training preset, algorithm,
scenario, node count, ``--set`` overrides, seed, episodes).  Its id is readable and stable::

    <training preset>-<algo>-s<scenario>[n<nodes>][-<override slugs>]-seed<k>-e<episodes>[-<hash>]

(``paper-tbh-ddpg-s1-seed0-e2500``; with overrides a 6-hex hash of the whole spec follows, so two
specs never share an id).  A scenario file of the user's is named by its stem and the first 6 hex
of its content's SHA-256 (``default-tbh-ddpg-smy_field.3fa2c1-seed0-e1500``): the same on every
machine, and new trials when the file changes; a folder of scenario files likewise, by its name and
the hash of its files' names and contents (its trials train on a layout of it per episode and are
evaluated on all of them, :func:`trial_layouts`).  Experiments whose trials have the same spec share them: the training
runs once, in ``runs/reproduce/<trial_id>/``, and each experiment evaluates it for itself.

An experiment's planned trials are ``training presets x algorithms x scenarios x variants x
seeds`` of its train section, restricted by the reproduction preset's ``only`` subsets.  A trial
is *done* for an experiment when ``docs/results/reproduce/<experiment>/<trial_id>/eval.json``
exists (the small committed results) and was trained by the current version of its training
preset, and such a trial is never rerun.  The default preset changes as the learner improves: a
result whose recorded ``preset_sha256`` is not the hash of today's preset file is *stale*, counts as
not done, and ``--run`` trains it again (the report draws it, marked, until then).
"""

from __future__ import annotations

import csv
import dataclasses
import functools
import hashlib
import json
import re
import statistics
from dataclasses import dataclass, field
from pathlib import Path

from hdrl_interfaces.config import parse_override
from hdrl_interfaces.inputs import yaml_files_in

from .. import PACKAGE_DIR
from .spec import SCENARIO_KEYS, Experiment

RESULTS_SUBDIR = Path("docs") / "results" / "reproduce"
RUNS_SUBDIR = Path("runs") / "reproduce"
SCENARIOS_DIR = PACKAGE_DIR / "reproduce" / "scenarios"
NODE_SET_SEED = 11  # the seed of the generated node sets (layouts.node_count_scenario_dict)


@dataclass(frozen=True)
class TrainSpec:
    training_preset: str
    algo: str
    scenario: str  # "1", "2", "3", or the absolute path of a scenario file (spec.scenario_path)
    nodes: int  # 0: the scenario's own nodes; else the generated node set of this size
    overrides: tuple[str, ...]
    seed: int
    episodes: int
    backend: str = "direct"

    def canonical(self) -> str:
        """The spec as JSON, with a scenario file as its :func:`scenario_tag` (not its path, which
        differs between machines)."""
        return json.dumps({**dataclasses.asdict(self), "scenario": scenario_tag(self.scenario)},
                          sort_keys=True, separators=(",", ":"))

    @property
    def trial_id(self) -> str:
        parts = [self.training_preset, self.algo,
                 f"s{scenario_tag(self.scenario)}" + (f"n{self.nodes}" if self.nodes else "")]
        parts += [_slug(o) for o in self.overrides]
        parts += [f"seed{self.seed}", f"e{self.episodes}"]
        if self.backend != "direct":
            parts.append(self.backend)
        tid = "-".join(parts)
        if self.overrides:
            tid += "-" + hashlib.sha1(self.canonical().encode()).hexdigest()[:6]
        return tid

    def scenario_ref(self) -> str:
        """What ``hdrl train --scenario`` gets: the built-in key or the generated node-set file."""
        return self.scenario if not self.nodes else str(node_set_path(self.scenario, self.nodes))

    def config_overrides(self) -> list[str]:
        from ..learning.presets import preset_overrides

        return preset_overrides(self.training_preset) + list(self.overrides)


@functools.lru_cache(maxsize=None)
def preset_config(training_preset: str, overrides: tuple[str, ...] = ()):
    """The validated config of a training preset with ``--set`` overrides, loaded once per process
    (the report and the estimate ask for it per trial and per section; configs are frozen)."""
    from hdrl_interfaces.config import load_config

    from ..learning.presets import preset_overrides

    return load_config(None, preset_overrides(training_preset) + list(overrides))


def hidden_of(spec: TrainSpec) -> int:
    """The trial's hidden size: its preset's, or its ``--set agent.hidden_size`` override."""
    return int(preset_config(spec.training_preset, tuple(spec.overrides)).agent.hidden_size)


def rate_key(spec: TrainSpec) -> tuple[str, str, int]:
    """The class of a training whose episodes take about equally long (``reproduce/rates.yaml``,
    :class:`PaceProfiles`): training preset, algorithm, hidden size."""
    return (spec.training_preset, spec.algo, hidden_of(spec))


@functools.lru_cache(maxsize=None)
def scenario_tag(scenario: str) -> str:
    """A built-in key as it is; a scenario file as ``<stem>.<6 hex of its content's SHA-256>``; a
    folder of them as ``<name>.<6 hex>`` of the SHA-256 of its files' names and contents."""
    if scenario in SCENARIO_KEYS:
        return scenario
    path = Path(scenario)
    stem = re.sub(r"[^A-Za-z0-9]+", "_", path.stem).strip("_")[:24] or "scenario"
    digest = hashlib.sha256()
    if path.is_dir():
        for file in yaml_files_in(path):
            digest.update(file.name.encode() + b"\0" + file.read_bytes() + b"\0")
    else:
        digest.update(path.read_bytes())
    return f"{stem}.{digest.hexdigest()[:6]}"


def scenario_name(scenario: str) -> str:
    """How tables and figures name a scenario: the built-in key, or a file's (a folder's) stem."""
    return scenario if scenario in SCENARIO_KEYS else Path(scenario).stem


def trial_layouts(scenario_ref: str, config=None) -> list:
    """The layouts a trial of ``scenario_ref`` is evaluated on: a built-in key or a scenario file
    alone, or every file of a folder as written (its training flies one per episode under the 8
    symmetries: ``hdrl train --scenario FOLDER``, layouts.FolderLayouts)."""
    from hdrl_interfaces.scenario import load_scenario

    from ..layouts import FolderLayouts, is_layout_folder

    if is_layout_folder(scenario_ref):
        return FolderLayouts(scenario_ref, config).scenarios
    return [load_scenario(scenario_ref, config)]


def _slug(text: str) -> str:
    keys, value = parse_override(text)
    if len(keys) > 1 and keys[0] in ("agent", "channel", "field", "reward", "uav", "episode"):
        keys = keys[1:]
    v = re.sub(r"[^A-Za-z0-9.]+", "_", json.dumps(value) if not isinstance(value, str) else value).strip("_")
    return (".".join(keys) + v)[:40]


def node_set_path(scenario: str, nodes: int) -> Path:
    return SCENARIOS_DIR / f"s{scenario}-nodes{nodes}.yaml"


def base_node_count(scenario: str) -> int:
    from hdrl_interfaces.scenario import resolve_scenario_path
    from hdrl_interfaces.config import read_yaml

    return len(read_yaml(resolve_scenario_path(scenario))["iot_nodes"])


@dataclass(frozen=True)
class Use:
    """An experiment's use of a trial: its variant and what it evaluates."""

    experiment: str
    variant: str


@dataclass
class Trial:
    spec: TrainSpec
    uses: list[Use] = field(default_factory=list)

    @property
    def trial_id(self) -> str:
        return self.spec.trial_id


@dataclass
class Plan:
    reproduction_preset: str
    experiments: list[Experiment]
    trials: dict[str, Trial]  # trial id -> trial, in first-planned order
    by_experiment: dict[str, list[str]]  # experiment -> its trial ids, in plan order

    def experiment(self, name: str) -> Experiment:
        return next(e for e in self.experiments if e.experiment == name)


def experiment_specs(exp: Experiment, reproduction_preset: str) -> list[tuple[TrainSpec, str]]:
    """(spec, variant tag) of every trial the experiment plans for ``reproduction_preset``."""
    rp = exp.preset(reproduction_preset)
    t = exp.train
    only = rp.only
    out = []
    for preset in t.training_presets:
        if only.training_presets and preset not in only.training_presets:
            continue
        for algo in t.algorithms:
            if only.algorithms and algo not in only.algorithms:
                continue
            for scenario in t.scenarios:
                if only.scenarios and scenario not in only.scenarios:
                    continue
                for v in t.variants:
                    if only.variants and v.tag not in only.variants:
                        continue
                    nodes = v.nodes if v.nodes and v.nodes != base_node_count(scenario) else 0
                    for seed in rp.seeds:
                        spec = TrainSpec(preset, algo, scenario, nodes, tuple(t.overrides) + tuple(v.overrides),
                                         int(seed), rp.episodes_for(preset), t.backend)
                        out.append((spec, v.tag))
    return out


def make_plan(experiments: list[Experiment], reproduction_preset: str = "full") -> Plan:
    trials: dict[str, Trial] = {}
    by_exp: dict[str, list[str]] = {}
    for exp in experiments:
        ids = []
        for spec, tag in experiment_specs(exp, reproduction_preset):
            tid = spec.trial_id
            trial = trials.setdefault(tid, Trial(spec))
            trial.uses.append(Use(exp.experiment, tag))
            if tid not in ids:
                ids.append(tid)
        by_exp[exp.experiment] = ids
    return Plan(reproduction_preset, experiments, trials, by_exp)


@dataclass(frozen=True)
class TrialFilter:
    """A subset of a plan's trials by their training spec (``hdrl reproduce --training-presets
    --algorithms --seeds``; empty: any): a machine with a small budget runs part of the plan first,
    and two processes can share a plan by seeds.  It selects trials, never changes them, so a trial
    it selects has the id and results it has without it."""

    training_presets: tuple[str, ...] = ()
    algorithms: tuple[str, ...] = ()
    seeds: tuple[int, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.training_presets or self.algorithms or self.seeds)

    def admits(self, spec: TrainSpec) -> bool:
        return ((not self.training_presets or spec.training_preset in self.training_presets)
                and (not self.algorithms or spec.algo in self.algorithms)
                and (not self.seeds or spec.seed in self.seeds))


def restrict(plan: Plan, keep: TrialFilter) -> Plan:
    """``plan`` with only the trials ``keep`` admits (the experiments stay, some perhaps empty)."""
    trials = {tid: t for tid, t in plan.trials.items() if keep.admits(t.spec)}
    by_exp = {name: [t for t in ids if t in trials] for name, ids in plan.by_experiment.items()}
    return Plan(plan.reproduction_preset, plan.experiments, trials, by_exp)


# ---- done or not ---------------------------------------------------------------------------------
def results_dir(root: Path, experiment: str, trial_id: str | None = None) -> Path:
    base = Path(root) / RESULTS_SUBDIR / experiment
    return base / trial_id if trial_id else base


def run_dir(runs_root: Path, trial_id: str) -> Path:
    return Path(runs_root) / trial_id


@functools.lru_cache(maxsize=None)
def preset_sha256(name: str) -> str:
    """SHA-256 of the training preset's YAML file: the trial id names the preset, this tells which
    version of it trained the trial (the default preset changes as the learner improves)."""
    from ..learning.presets import preset_path

    return hashlib.sha256(preset_path(name).read_bytes()).hexdigest()


def recorded_preset_sha256(root: Path, experiment: str, trial_id: str) -> str | None:
    """The ``preset_sha256`` an experiment's result of a trial records (None: no result, or none recorded)."""
    return preset_sha256_in(results_dir(root, experiment, trial_id) / "eval.json")


def read_eval_json(eval_json: Path) -> dict:
    """A trial's ``eval.json``, or a :class:`UsageError` naming the file when it is not a JSON object
    (a hand edit or a merge conflict in the committed results: fix it, or delete the trial's folder
    to train it again).  Every reader of committed results goes through here."""
    from hdrl_interfaces.inputs import UsageError

    try:
        doc = json.loads(Path(eval_json).read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise UsageError(f"{eval_json}: not valid JSON ({exc}); fix it, or delete its folder to train "
                         f"the trial again") from None
    if not isinstance(doc, dict):
        raise UsageError(f"{eval_json}: expected a JSON object, got {type(doc).__name__}; fix it, or delete "
                         f"its folder to train the trial again")
    return doc


def preset_sha256_in(eval_json: Path) -> str | None:
    """The ``preset_sha256`` an ``eval.json`` records (None: no such file, or none recorded)."""
    if not eval_json.is_file():
        return None
    return read_eval_json(eval_json).get("preset_sha256")


def is_stale(root: Path, experiment: str, trial_id: str, training_preset: str) -> bool:
    """The result exists but another version of ``training_preset`` trained it."""
    recorded = recorded_preset_sha256(root, experiment, trial_id)
    return recorded is not None and recorded != preset_sha256(training_preset)


def is_done(root: Path, experiment: str, trial_id: str, training_preset: str | None = None) -> bool:
    """The result exists (and, given ``training_preset``, is not :func:`is_stale`)."""
    if not (results_dir(root, experiment, trial_id) / "eval.json").is_file():
        return False
    return training_preset is None or not is_stale(root, experiment, trial_id, training_preset)


def plan_done(plan: Plan, root: Path, experiment: str, trial_id: str) -> bool:
    """:func:`is_done` with the trial's training preset from ``plan`` (stale results are not done)."""
    return is_done(root, experiment, trial_id, plan.trials[trial_id].spec.training_preset)


def trained_before(root: Path, trial_id: str, training_preset: str) -> bool:
    """Some experiment, of any plan, has a result of the trial that is not :func:`is_stale`: its
    training is done, and what another experiment still needs of it is only the evaluation."""
    base = Path(root) / RESULTS_SUBDIR
    return any(is_done(root, d.name, trial_id, training_preset)
               for d in (base.iterdir() if base.is_dir() else ()) if d.is_dir())


def done_ids(root: Path, plan: Plan, experiment: str) -> tuple[set[str], int]:
    """(the trials of ``experiment`` in ``plan`` that are done (:func:`plan_done`), how many more
    have a stale result)."""
    ids = plan.by_experiment[experiment]
    done = {t for t in ids if plan_done(plan, root, experiment, t)}
    return done, sum(is_done(root, experiment, t) for t in ids if t not in done)


def done_counts(root: Path, plan: Plan, experiment: str) -> tuple[int, int, int]:
    """(done, stale, planned) results of ``experiment`` in ``plan`` (:func:`plan_done`)."""
    done, stale = done_ids(root, plan, experiment)
    return len(done), stale, len(plan.by_experiment[experiment])


def status(plan: Plan, root: Path, runs_root: Path | None = None, profiles: PaceProfiles | None = None) -> dict:
    """``{"experiments": {exp: {"planned": P, "done": D, "stale": S, "running": R, "by_training_preset":
    {preset: {"planned": .., "done": ..}}}}, "running": [{"trial_id", "experiments", "episode",
    "episodes", "eta_min", "pid", "host", "sweep_pid", "sweep_host"}]}`` (the ``--status --json``
    object); a stale result does not count as done, and running counts the trials not done whose
    lock (:mod:`.lock`) some process holds in ``runs_root`` (default ``ROOT/runs/reproduce``), each
    listed once with its progress (:func:`training_progress`), the process holding it and the
    sweep's process it runs for (:func:`.lock.lock_holder`; None when it did not say).  ``profiles``:
    where the ETAs take their profiles (default: from ``plan``'s done trainings)."""
    from .lock import is_running, lock_holder

    runs_root = Path(root) / RUNS_SUBDIR if runs_root is None else Path(runs_root)
    out = {}
    running_now: dict[str, dict] = {}
    profiles = profiles or PaceProfiles(plan, root)
    for name, ids in plan.by_experiment.items():
        done, stale = done_ids(root, plan, name)  # each trial's results read once
        here = [t for t in ids if t not in done and (t in running_now or is_running(runs_root, t))]
        for t in here:
            if t not in running_now:
                holder = lock_holder(runs_root, t)
                spec = plan.trials[t].spec
                running_now[t] = {"trial_id": t, "experiments": [],
                                  **training_progress(runs_root / t, spec.episodes, profiles.of(spec)),
                                  **{k: getattr(holder, k, None) for k in ("pid", "host", "sweep_pid", "sweep_host")}}
            running_now[t]["experiments"].append(name)
        running = len(here)
        by_preset: dict[str, dict[str, int]] = {}
        for t in ids:
            c = by_preset.setdefault(plan.trials[t].spec.training_preset, {"planned": 0, "done": 0})
            c["planned"] += 1
            c["done"] += t in done
        out[name] = {"planned": len(ids), "done": len(done), "stale": stale, "running": running,
                     "by_training_preset": by_preset}
    return {"experiments": out, "running": list(running_now.values())}


def training_progress(run: Path, episodes: int, profile: list[float | None] | None = None) -> dict:
    """How far a running trial's training is, from its run's ``metrics.csv`` (one row per finished
    episode, ``wall_s`` its seconds): ``{"episode": done, "episodes": planned, "eta_min": minutes
    left (:func:`eta_min`, with the ``profile`` of its class)}``; a trial whose training is done is
    being evaluated (``episode == episodes``)."""
    walls = episode_walls_s(run)
    return {"episode": min(len(walls), episodes), "episodes": episodes, "eta_min": eta_min(walls, episodes, profile)}


#: Episodes whose median time is a training's current pace (:func:`eta_min`).
PACE_WINDOW = 50


def eta_min(walls: list[float], episodes: int, profile: list[float | None] | None = None) -> float | None:
    """Minutes left of a training of ``episodes`` whose finished episodes took ``walls`` seconds (in
    episode order, NaN where not known); None before any is known.

    Its pace is the median of its last :data:`PACE_WINDOW` episodes.  Without a ``profile``, the
    pace times the episodes left.  A ``profile`` (the seconds per episode of equal trainings done
    before, None where not known: :class:`PaceProfiles`) gives the shape of the rest: a paper-preset
    training's last episodes take 5 times as long as its first (its upper level learns after 334 or
    more), which the early pace cannot show.  Then the rest of the profile is scaled by this run's
    pace over the profile's over the same episodes."""
    done = min(len(walls), episodes)
    window = [i for i in range(max(0, done - PACE_WINDOW), done) if walls[i] == walls[i]]  # not NaN
    if not window:
        return None
    pace = statistics.median(walls[i] for i in window)
    if profile is None or len(profile) < episodes:
        return (episodes - done) * pace / 60.0
    theirs = [profile[i] for i in window if profile[i] is not None]
    their_pace = statistics.median(theirs) if theirs else 0.0
    if their_pace <= 0.0:
        return (episodes - done) * pace / 60.0
    rest = [their_pace if p is None else p for p in profile[done:episodes]]
    return pace / their_pace * sum(rest) / 60.0


class PaceProfiles:
    """The profile of each class of trainings (:func:`eta_min`): per episode, the median over
    the done trainings of the plan of the same class (training preset, algorithm, hidden size:
    :func:`rate_key`) and length of the seconds it took, from their committed
    ``metrics.csv`` (at most ``limit`` trainings, by trial id; None where none is done, and an
    episode none of them timed is None: JSON-able, for the work items)."""

    def __init__(self, plan: Plan, root: Path, limit: int = 10) -> None:
        self.plan, self.root, self.limit = plan, Path(root), limit
        self._by_class: dict[tuple, list[float | None] | None] = {}

    def of(self, spec: TrainSpec) -> list[float | None] | None:
        key = (rate_key(spec), spec.episodes)
        if key not in self._by_class:
            self._by_class[key] = self._median_curve(key)
        return self._by_class[key]

    def _median_curve(self, key: tuple) -> list[float | None] | None:
        curves = []
        for tid in sorted(self.plan.trials):
            trial = self.plan.trials[tid]
            if len(curves) >= self.limit or (rate_key(trial.spec), trial.spec.episodes) != key:
                continue
            if not any(plan_done(self.plan, self.root, u.experiment, tid) for u in trial.uses):
                continue
            curve = next((w for d in sorted((self.root / RESULTS_SUBDIR).glob(f"*/{tid}"))
                          if len(w := episode_walls_s(d)) >= trial.spec.episodes), None)
            if curve is not None:
                curves.append(curve[:trial.spec.episodes])
        if not curves:
            return None
        out = []
        for column in zip(*curves):
            known = [w for w in column if w == w]
            out.append(round(statistics.median(known), 4) if known else None)
        return out


def episode_walls_s(run: Path) -> list[float]:
    """The seconds of each finished episode of a training run (its ``metrics.csv`` ``wall_s``; NaN
    where a row has none or no number; no rows without the file).  Read without the learning
    package, so that ``--status`` does not import torch."""
    path = Path(run) / "metrics.csv"
    if not path.is_file():
        return []
    walls = []
    with path.open() as f:
        for row in csv.DictReader(f):
            try:
                walls.append(float(row.get("wall_s") or "nan"))
            except ValueError:
                walls.append(float("nan"))
    return walls


def shared_trials(plan: Plan) -> set[str]:
    """The trials that more than one experiment of ``plan`` evaluates (one training, several uses)."""
    return {tid for tid, trial in plan.trials.items() if len({u.experiment for u in trial.uses}) > 1}


def missing_work(plan: Plan, root: Path, shared: set[str] | None = None,
                 profiles: PaceProfiles | None = None) -> list[dict]:
    """One work item per trial that some experiment of the plan still needs (not done): the
    training spec and the experiments to evaluate it for.  Plain data (JSON-able), for Ray.

    ``shared`` (default: :func:`shared_trials` of ``plan``; the CLI passes those of every experiment
    of the set in use and of the packaged set, so that neither ``--only`` nor an ``--experiments-dir``
    with a few of them hides a sharing) marks the trials whose actors are kept
    with the results: another experiment evaluates the same training later, perhaps in a fresh
    clone where runs/ is empty (:func:`.trial.restore_committed`).  ``pace_profile_s``: the profile
    of the trial's class (:class:`PaceProfiles`, default: from ``plan``'s done trainings) for the
    ETA of its progress lines."""
    shared = shared_trials(plan) if shared is None else shared
    profiles = profiles or PaceProfiles(plan, root)
    out = []
    for tid, trial in plan.trials.items():
        todo = [u for u in trial.uses if not plan_done(plan, root, u.experiment, tid)]
        if not todo:
            continue
        evals = []
        for u in todo:
            exp = plan.experiment(u.experiment)
            ev = exp.evaluate
            evals.append({
                "experiment": exp.experiment, "variant": u.variant,
                "episodes": ev.episodes_for(plan.reproduction_preset), "seed": ev.seed,
                "settings": [dataclasses.asdict(s) for s in ev.settings],
                "references": list(ev.references), "trace": ev.trace, "keep_actors": ev.keep_actors,
                "metrics": ev.metrics, "reproduction_preset": plan.reproduction_preset,
            })
        out.append({"trial_id": tid, "train": dataclasses.asdict(trial.spec), "evals": evals,
                    "shared": tid in shared, "pace_profile_s": profiles.of(trial.spec)})
    return out


# ---- generated node sets (Fig. 11) -------------------------------------------------------------
def node_set_text(scenario: str, nodes: int) -> str:
    """The scenario YAML of the generated node set (what ``node_set_path`` holds)."""
    from ..layouts import builtin_scenario_dict, node_count_scenario_dict, scenario_yaml

    data = node_count_scenario_dict(builtin_scenario_dict(scenario), nodes, NODE_SET_SEED)
    header = (f"Scenario {scenario} with {nodes} IoT nodes, for Fig. 11 (hdrl reproduce): written by\n"
              f"hdrl_planner.reproduce.plan.write_node_sets from layouts.node_count_scenario_dict(scenario {scenario}, "
              f"{nodes}, seed {NODE_SET_SEED});\nthe rule is in the layouts module docstring. Do not edit: "
              "tests/test_reproduce.py compares this file with the generator.")
    return scenario_yaml(data, header)


def planned_node_sets(experiments: list[Experiment]) -> list[tuple[str, int]]:
    out = set()
    for exp in experiments:
        for v in exp.train.variants:
            for s in exp.train.scenarios:
                if v.nodes and v.nodes != base_node_count(s):
                    out.add((s, v.nodes))
    return sorted(out)


def write_node_sets(experiments: list[Experiment]) -> list[Path]:
    paths = []
    for scenario, nodes in planned_node_sets(experiments):
        path = node_set_path(scenario, nodes)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(node_set_text(scenario, nodes))
        paths.append(path)
    return paths
