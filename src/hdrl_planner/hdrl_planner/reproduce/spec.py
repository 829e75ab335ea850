"""Experiment files: one YAML per experiment of section 4, loaded into typed dataclasses.

A file names what is trained (algorithms x scenarios x training presets x variants, with seeds and
episodes per reproduction preset), what is evaluated (episodes, settings as ``--set`` overrides,
traces), and the paper's values to print beside ours.  Loading is strict, in the style of the
config loader (:mod:`hdrl_interfaces.config`): every YAML goes through the one safe reader
(:func:`hdrl_interfaces.inputs.read_yaml_file`), unknown keys and wrongly typed values are
errors, and each problem is one ``file: field: problem`` line of a :class:`ConfigError`.

Layout of a file (``experiments/fig6.yaml`` is a complete example)::

    experiment: fig6              # the id; must equal the file name
    title: Reward training curves
    paper_item: Fig. 6
    kind: curves                  # the report renderer (KINDS)
    order: 1                      # position in REPRODUCTION.md
    description: ...
    train:
      algorithms: [tbh-ddpg, ...]
      scenarios: ["1"]            # 1, 2, 3, a scenario file or a folder of them (relative to this file); a variant's
                                  # ``nodes`` replaces a built-in one by a generated node set
      training_presets: [paper, default]
      backend: direct
      overrides: []               # --set KEY=VALUE for every trial
      variants:                   # one trial per variant (default: one variant, tag "base")
        - {tag: h256, label: "hidden 256", x: 256, overrides: [agent.hidden_size=256]}
    reproduction:
      quick: {seeds: [0], episodes: {paper: 100, default: 60}, only: {variants: [h128]}}
      full:  {seeds: [0, 1, 2, 3, 4], episodes: 2500}
    evaluate:
      episodes: {quick: 5, full: 20}
      settings: [{label: "B = 0.5 MHz", overrides: []}]
      references: [greedy, oracle]
      trace: false                # keep one episode's trajectory, data and split (Figs. 7, 10)
      keep_actors: false          # commit actors.pt (<= 1 MB) with the results
    paper:
      values: [{algorithm: tbh-ddpg, reward: 1009.91, converged: [1100, 1400]}]
      claims: [{text: "...", check: lowest, metric: final_reward, algorithm: tdma-ddpg}]
      notes: "..."
"""

from __future__ import annotations

import dataclasses
import re
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

from hdrl_interfaces.config import parse_override
from hdrl_interfaces.inputs import ConfigError, check_known_keys, key_text, read_yaml_file, short, yaml_files_in

from .. import PACKAGE_DIR

EXPERIMENTS_DIR = PACKAGE_DIR / "reproduce" / "experiments"
SCENARIO_SUFFIXES = (".yaml", ".yml")
REPRODUCTION_PRESETS = ("quick", "full")
TRAINING_PRESETS = ("paper", "default")
KINDS = ("curves", "trajectories", "loss_vs_growth", "collisions", "nodes", "hidden", "ablation", "robustness")
CHECKS = ("order", "lowest", "highest", "monotone", "at_most", "below", "landed", "cost_ratio")
#: The cost_ratio check's metrics (columns of hdrl_planner.learning.cost at the paper's input sizes),
#: each with the paper.values field that holds the paper's value of it.
COST_PAPER_COLUMN = {"actor_flops": "actor_flops", "checkpoint_bytes": "saved_size"}
COST_METRICS = tuple(COST_PAPER_COLUMN)
#: cost_ratio holds when our ratio is within this share of the one of the paper's own values.
COST_RATIO_TOLERANCE = 0.05
METRICS = ("final_reward", "converged_episode", "eval_reward", "collected_mb", "lost_mb", "collisions",
           "landed_rate", "median_reward", "train_median_reward")
SCENARIO_KEYS = ("1", "2", "3")
MAX_TEXT = 2000

PerPreset = Union[int, dict]  # an int for every training preset, or {paper: N, default: M}


@dataclass(frozen=True)
class Variant:
    """One point of an experiment's axis: its own ``--set`` overrides (and node count)."""

    tag: str = "base"
    label: str = ""
    overrides: tuple[str, ...] = ()
    nodes: int = 0  # > 0: the generated node set of that size on each scenario (layouts.node_count_scenario_dict)
    x: float | None = None  # the value on the figure's axis (hidden size, node count, Delta)
    group: str = ""  # the panel of a figure with several (Fig. 12: csi, inf)


@dataclass(frozen=True)
class Only:
    """A reproduction preset's subset of the axes (empty: all)."""

    algorithms: tuple[str, ...] = ()
    scenarios: tuple[str, ...] = ()
    training_presets: tuple[str, ...] = ()
    variants: tuple[str, ...] = ()


@dataclass(frozen=True)
class Reproduction:
    seeds: tuple[int, ...] = (0,)
    episodes: PerPreset = 100
    only: Only = field(default_factory=Only)

    def episodes_for(self, training_preset: str) -> int:
        if isinstance(self.episodes, dict):
            return int(self.episodes[training_preset])
        return int(self.episodes)


@dataclass(frozen=True)
class Train:
    algorithms: tuple[str, ...] = ("tbh-ddpg",)
    scenarios: tuple[str, ...] = ("1",)
    training_presets: tuple[str, ...] = TRAINING_PRESETS
    backend: str = "direct"
    overrides: tuple[str, ...] = ()
    variants: tuple[Variant, ...] = (Variant(),)


@dataclass(frozen=True)
class Setting:
    """One evaluation condition: ``--set`` overrides on top of the trial's training config."""

    label: str = "as trained"
    overrides: tuple[str, ...] = ()
    x: float | None = None
    group: str = ""


@dataclass(frozen=True)
class Evaluate:
    episodes: dict = field(default_factory=lambda: {"quick": 5, "full": 20})
    seed: int = 0
    settings: tuple[Setting, ...] = (Setting(),)
    references: tuple[str, ...] = ("greedy", "oracle")
    trace: bool = False
    keep_actors: bool = False
    metrics: bool = True  # commit the training metrics (metrics.csv) with the results

    def episodes_for(self, reproduction_preset: str) -> int:
        return int(self.episodes[reproduction_preset])


@dataclass(frozen=True)
class PaperValue:
    """A number (or range) the paper reports, keyed by what it is about."""

    algorithm: str = ""
    variant: str = ""
    scenario: str = ""
    reward: float | None = None
    converged: tuple[int, ...] = ()  # [lo, hi] episodes
    saved_size: int | None = None  # Table 5 "saved network size (bit)"
    actor_flops: int | None = None
    collisions_at_most: float | None = None
    collisions_below: float | None = None
    text: str = ""


@dataclass(frozen=True)
class Claim:
    """A statement of the paper checked against our numbers (per training preset).

    ``order``: metric of ``algorithm`` is ``direction`` (greater/less) than that of ``other`` (at
    every x), or, with ``variant`` / ``other_variant``, that of one variant than the other's;
    ``lowest`` / ``highest``: ``algorithm`` has the lowest / highest metric of the algorithms;
    ``monotone``: the metric of ``algorithm`` (every algorithm when empty) moves in ``direction``
    (increasing/decreasing) along the axis x, within ``group`` when given;
    ``at_most`` / ``below``: the metric of ``algorithm`` (every one when empty) is <= / < ``value``;
    ``landed``: every traced episode of ``algorithm`` landed without collisions;
    ``cost_ratio``: the cost ``metric`` (:data:`COST_METRICS`) of ``other`` at ``other_variant`` over
    that of ``algorithm`` at ``variant`` is the ratio of the paper's own values of that column
    (within :data:`COST_RATIO_TOLERANCE`); no training needed, the same for both training presets."""

    text: str = ""
    check: str = ""
    metric: str = ""
    algorithm: str = ""
    other: str = ""
    variant: str = ""
    other_variant: str = ""
    direction: str = ""
    value: float | None = None
    group: str = ""


@dataclass(frozen=True)
class Paper:
    values: tuple[PaperValue, ...] = ()
    claims: tuple[Claim, ...] = ()
    notes: str = ""


@dataclass(frozen=True)
class Experiment:
    experiment: str
    title: str = ""
    paper_item: str = ""
    kind: str = "curves"
    order: int = 0
    description: str = ""
    train: Train = field(default_factory=Train)
    reproduction: dict = field(default_factory=dict)  # quick / full -> Reproduction
    evaluate: Evaluate = field(default_factory=Evaluate)
    paper: Paper = field(default_factory=Paper)
    source: str = ""

    def preset(self, name: str) -> Reproduction:
        return self.reproduction[name]

    def variant(self, tag: str) -> Variant:
        for v in self.train.variants:
            if v.tag == tag:
                return v
        raise KeyError(tag)


# ---- the strict builder ----------------------------------------------------------------------
def _is_optional(tp) -> tuple[bool, Any]:
    if typing.get_origin(tp) in (Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return True, args[0]
    return False, tp


def _scalar(value: Any, want: type, where: str, problems: list[str]) -> Any:
    if want is bool:
        if isinstance(value, bool):
            return value
        problems.append(f"{where}: expected true or false, got {short(value)}")
        return None
    if want is str:
        if isinstance(value, int) and not isinstance(value, bool) and re.search(r"scenarios?(\[\d+\])?$", where):
            value = str(value)  # scenarios: [1] means "1"
        if isinstance(value, str) and len(value) <= MAX_TEXT:
            return value
        problems.append(f"{where}: expected a string of at most {MAX_TEXT} characters, got {short(value)}")
        return None
    if want in (int, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            problems.append(f"{where}: expected a number, got {short(value)}")
            return None
        if want is int and isinstance(value, float) and not value.is_integer():
            problems.append(f"{where}: expected an integer, got {short(value)}")
            return None
        if value != value or value in (float("inf"), float("-inf")):
            problems.append(f"{where}: must be finite, got {short(value)}")
            return None
        return int(value) if want is int else float(value)
    raise TypeError(want)  # pragma: no cover


def _build(tp: Any, value: Any, where: str, problems: list[str]) -> Any:
    optional, tp = _is_optional(tp)
    if value is None:
        if optional:
            return None
        problems.append(f"{where}: must not be empty (null)")
        return None
    if dataclasses.is_dataclass(tp):
        return _build_dataclass(tp, value, where, problems)
    origin = typing.get_origin(tp)
    if origin is tuple:
        (item,) = typing.get_args(tp)[:1]
        if not isinstance(value, list):
            problems.append(f"{where}: expected a list, got {short(value)}")
            return None
        out = [_build(item, v, f"{where}[{i}]", problems) for i, v in enumerate(value)]
        return tuple(out)
    if tp is PerPreset:
        if isinstance(value, dict):
            out = {}
            for k, v in value.items():
                if k not in TRAINING_PRESETS:
                    problems.append(f"{where}.{key_text(k)}: unknown training preset (allowed: "
                                    f"{', '.join(TRAINING_PRESETS)})")
                    continue
                out[k] = _scalar(v, int, f"{where}.{k}", problems)
            return out
        return _scalar(value, int, where, problems)
    return _scalar(value, tp, where, problems)


def _build_dataclass(cls: type, data: Any, where: str, problems: list[str]) -> Any:
    if not isinstance(data, dict):
        problems.append(f"{where or '<top>'}: expected a mapping, got {short(data)}")
        return None
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.name != "source"]
    check_known_keys(data, names, where, problems)
    kwargs = {}
    for name in names:
        if name not in data:
            continue
        path = f"{where}.{name}" if where else name
        if cls is Experiment and name == "reproduction":
            kwargs[name] = _build_reproduction(data[name], path, problems)
        elif cls is Evaluate and name == "episodes":
            kwargs[name] = _build_eval_episodes(data[name], path, problems)
        else:
            kwargs[name] = _build(hints[name], data[name], path, problems)
    if cls is Experiment and "experiment" not in data:
        problems.append("experiment: missing (the experiment id, e.g. fig6)")
        kwargs["experiment"] = ""
    kwargs = {k: v for k, v in kwargs.items() if v is not None}
    try:
        return cls(**kwargs)
    except TypeError as exc:  # pragma: no cover - defensive
        problems.append(f"{where or '<top>'}: {exc}")
        return None


def _build_per_reproduction_preset(data: Any, where: str, problems: list[str], build, expected: str,
                                   missing: str = "") -> dict:
    """``{quick: ..., full: ...}``: each value built by ``build(value, where, problems)``; an unknown
    preset, a missing one or a non-mapping is a problem."""
    if not isinstance(data, dict):
        problems.append(f"{where}: expected {expected}, got {short(data)}")
        return {}
    out = {}
    for key, value in data.items():
        if key not in REPRODUCTION_PRESETS:
            problems.append(f"{where}.{key_text(key)}: unknown reproduction preset (allowed: "
                            f"{', '.join(REPRODUCTION_PRESETS)})")
            continue
        built = build(value, f"{where}.{key}", problems)
        if built is not None:
            out[key] = built
    for key in REPRODUCTION_PRESETS:
        if key not in data:
            problems.append(f"{where}.{key}: missing{missing}")
    return out


def _build_reproduction(data: Any, where: str, problems: list[str]) -> dict:
    return _build_per_reproduction_preset(
        data, where, problems, lambda v, w, p: _build_dataclass(Reproduction, v, w, p),
        f"a mapping of {', '.join(REPRODUCTION_PRESETS)}", " (every experiment declares quick and full)")


def _build_eval_episodes(data: Any, where: str, problems: list[str]) -> dict:
    return _build_per_reproduction_preset(data, where, problems, lambda v, w, p: _scalar(v, int, w, p),
                                          "a mapping {quick: N, full: M}")


# ---- semantic checks -------------------------------------------------------------------------
def _check_overrides(items: tuple[str, ...], where: str, problems: list[str]) -> None:
    for i, text in enumerate(items):
        try:
            parse_override(text)
        except ConfigError as exc:
            problems.append(f"{where}[{i}]: {exc.problems[0]}")


def semantic_problems(exp: Experiment, stem: str, source: str | Path = "") -> list[str]:
    from ..learning.algos import ALGOS

    out: list[str] = []
    if exp.experiment != stem:
        out.append(f"experiment: {short(exp.experiment)} must equal the file name ({stem})")
    if exp.kind not in KINDS:
        out.append(f"kind: must be one of {', '.join(KINDS)}, got {short(exp.kind)}")
    t = exp.train
    for i, a in enumerate(t.algorithms):
        if a not in ALGOS:
            out.append(f"train.algorithms[{i}]: unknown algorithm {short(a)} (choose from {', '.join(ALGOS)})")
    for i, s in enumerate(t.scenarios):
        if s in SCENARIO_KEYS:
            continue
        folder = scenario_path(s, source).is_dir()
        if not (folder or s.endswith(SCENARIO_SUFFIXES)):
            out.append(f"train.scenarios[{i}]: must be one of {', '.join(SCENARIO_KEYS)}, a scenario file "
                       f"(.yaml) or a folder of them, got {short(s)}")
            continue
        problem = scenario_file_problem(scenario_path(s, source), t.training_presets, t.overrides)
        if problem:
            out.append(f"train.scenarios[{i}]: {problem}")
        if folder and not problem:
            out += [f"train.scenarios[{i}]: {p}" for p in folder_actor_problems(scenario_path(s, source), t)]
        if folder and t.backend != "direct":
            out.append(f"train.scenarios[{i}]: the folder {short(s)} trains on one of its layouts every episode; "
                       f"the ROS nodes hold one scenario, so it needs train.backend: direct")
        for k, v in enumerate(t.variants):
            if v.nodes:
                out.append(f"train.variants[{k}].nodes: node sets are generated for the built-in scenarios only, "
                           f"not for the {'folder' if folder else 'file'} {short(s)}")
    for i, p in enumerate(t.training_presets):
        if p not in TRAINING_PRESETS:
            out.append(f"train.training_presets[{i}]: must be one of {', '.join(TRAINING_PRESETS)}, got {short(p)}")
    if t.backend not in ("direct", "ros"):
        out.append(f"train.backend: must be direct or ros, got {short(t.backend)}")
    if not t.algorithms or not t.scenarios or not t.training_presets or not t.variants:
        out.append("train: algorithms, scenarios, training_presets and variants must not be empty")
    _check_overrides(t.overrides, "train.overrides", out)
    tags = [v.tag for v in t.variants]
    for i, v in enumerate(t.variants):
        if not v.tag or not v.tag.replace("-", "").replace(".", "").isalnum():
            out.append(f"train.variants[{i}].tag: letters, digits, '-' and '.' only, got {short(v.tag)}")
        if tags.count(v.tag) > 1:
            out.append(f"train.variants[{i}].tag: {short(v.tag)} is used twice")
        if v.nodes < 0 or v.nodes > 32:
            out.append(f"train.variants[{i}].nodes: must be 0 (the scenario's own nodes) .. 32, got {v.nodes}")
        _check_overrides(v.overrides, f"train.variants[{i}].overrides", out)
    for name, rp in exp.reproduction.items():
        where = f"reproduction.{name}"
        if not rp.seeds or any(s < 0 for s in rp.seeds) or len(set(rp.seeds)) != len(rp.seeds):
            out.append(f"{where}.seeds: distinct non-negative integers, at least one")
        eps = rp.episodes if isinstance(rp.episodes, dict) else {p: rp.episodes for p in t.training_presets}
        for p in t.training_presets:
            if p not in eps:
                out.append(f"{where}.episodes: missing the training preset {p}")
            elif eps[p] is None or eps[p] < 1:
                out.append(f"{where}.episodes: must be at least 1 for {p}, got {short(eps[p])}")
        for axis, allowed in (("algorithms", t.algorithms), ("scenarios", t.scenarios),
                              ("training_presets", t.training_presets), ("variants", tags)):
            for i, item in enumerate(getattr(rp.only, axis)):
                if item not in allowed:
                    out.append(f"{where}.only.{axis}[{i}]: {short(item)} is not one of train.{axis} "
                               f"({', '.join(map(str, allowed))})")
    ev = exp.evaluate
    for k, n in ev.episodes.items():
        if n is not None and n < 0:
            out.append(f"evaluate.episodes.{k}: must not be negative, got {n}")
    for i, s in enumerate(ev.settings):
        _check_overrides(s.overrides, f"evaluate.settings[{i}].overrides", out)
    if not ev.settings:
        out.append("evaluate.settings: at least one setting")
    from ..policies import POLICIES  # the reference policies of the one policy registry

    for i, r in enumerate(ev.references):
        if r not in POLICIES:
            out.append(f"evaluate.references[{i}]: must be one of {', '.join(POLICIES)}, got {short(r)}")
    for i, c in enumerate(exp.paper.claims):
        where = f"paper.claims[{i}]"
        if c.check not in CHECKS:
            out.append(f"{where}.check: must be one of {', '.join(CHECKS)}, got {short(c.check)}")
        if c.check == "cost_ratio":
            if c.metric not in COST_METRICS:
                out.append(f"{where}.metric: cost_ratio needs one of {', '.join(COST_METRICS)}, got {short(c.metric)}")
            if c.other not in t.algorithms or c.variant not in tags or c.other_variant not in tags:
                out.append(f"{where}: cost_ratio needs algorithm and other (algorithms of train.algorithms) and "
                           "variant and other_variant (tags of train.variants)")
            for algo, tag in ((c.algorithm, c.variant), (c.other, c.other_variant)):
                column = COST_PAPER_COLUMN.get(c.metric)
                pv = next((v for v in exp.paper.values if v.algorithm == algo and v.variant == tag), None)
                if column and c.other in t.algorithms and (pv is None or getattr(pv, column) is None):
                    out.append(f"{where}: cost_ratio needs the paper's {column} of {short(algo)} at {short(tag)} "
                               "in paper.values")
        elif c.check != "landed" and c.metric not in METRICS:
            out.append(f"{where}.metric: must be one of {', '.join(METRICS)}, got {short(c.metric)}")
        if c.algorithm and c.algorithm not in t.algorithms:
            out.append(f"{where}.algorithm: {short(c.algorithm)} is not one of train.algorithms")
        if c.check == "order":
            pair_ok = (c.other in t.algorithms) if not c.other_variant else (
                c.variant in tags and c.other_variant in tags)
            if not pair_ok or c.direction not in ("greater", "less"):
                out.append(f"{where}: order needs other (an algorithm of train.algorithms) or variant and "
                           "other_variant (tags of train.variants), and direction greater or less")
        if c.check == "monotone" and c.direction not in ("increasing", "decreasing"):
            out.append(f"{where}.direction: monotone needs increasing or decreasing, got {short(c.direction)}")
        if c.check in ("at_most", "below") and c.value is None:
            out.append(f"{where}.value: {c.check} needs a value")
        if not c.text:
            out.append(f"{where}.text: the paper's statement, in words")
    for i, v in enumerate(exp.paper.values):
        if v.converged and (len(v.converged) != 2 or v.converged[0] > v.converged[1]):
            out.append(f"paper.values[{i}].converged: expected [lo, hi] episodes, got {list(v.converged)}")
        if v.variant and v.variant not in tags:
            out.append(f"paper.values[{i}].variant: {short(v.variant)} is not a tag of train.variants")
    return out


def scenario_path(ref: str, source: str | Path) -> Path:
    """A scenario file named in an experiment file, resolved against that file's folder."""
    path = Path(ref).expanduser()
    return path if path.is_absolute() else (Path(source).parent / path)


def scenario_file_problem(path: Path, training_presets: tuple[str, ...] = (), overrides: tuple[str, ...] = ()) -> str:
    """Why the scenario file (or folder of them) cannot be trained on ('' when it can): missing, or
    invalid under the configuration of a training preset with the experiment's ``train.overrides``
    (its own problems, each naming the file and the field; a bad override is reported as such, not
    here)."""
    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario, load_scenario_folder

    from ..learning.presets import preset_overrides

    if not (path.is_file() or path.is_dir()):
        return f"{path}: no such scenario file"
    load = load_scenario_folder if path.is_dir() else (lambda p, c: load_scenario(str(p), c))
    for preset in [p for p in training_presets if p in TRAINING_PRESETS] or [None]:
        try:
            cfg = load_config(None, (preset_overrides(preset) if preset else []) + list(overrides))
        except ConfigError:
            continue  # the overrides' own problem (train.overrides)
        try:
            load(path, cfg)
        except ConfigError as exc:
            return "; ".join(exc.problems)
    return ""


def folder_actor_problems(path: Path, t: Train) -> list[str]:
    """Where a folder's layouts have several node counts, the trainings whose actors cannot fly them
    all (``hdrl train --scenario FOLDER`` refuses those: the actors must pool the nodes), one line
    per algorithm, training preset and variant; else []."""
    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario_folder

    from ..learning.actors_file import agent_flies_any_node_count
    from ..learning.presets import preset_overrides

    trainings = []  # (preset, variant, config) of every training whose overrides load
    for preset in [p for p in t.training_presets if p in TRAINING_PRESETS]:
        for v in t.variants:
            try:
                trainings.append((preset, v, load_config(None, preset_overrides(preset) + list(t.overrides)
                                                         + list(v.overrides))))
            except ConfigError:
                continue  # the overrides' own problem (reported as such)
    if not trainings:
        return []
    # the node counts are the files' own: read once (valid under these configs: scenario_file_problem)
    counts = sorted({sc.num_nodes for _, sc in load_scenario_folder(path, trainings[0][2])})
    if len(counts) < 2:
        return []
    return [f"{path.name} has layouts of {', '.join(map(str, counts))} nodes, and {algo} with the {preset} preset"
            f"{'' if v.tag == 'base' else f' and variant {v.tag}'} has actors that depend on the node count "
            "(several counts need tbh-ddpg or tdma-ddpg with agent.upper_actor=per_option_land_pooled and "
            "agent.lower_actor=per_node in train.overrides)"
            for preset, v, cfg in trainings for algo in t.algorithms
            if not agent_flies_any_node_count(algo, cfg.agent)]


def _resolve_scenarios(exp: Experiment, source: str) -> Experiment:
    """The experiment with its scenario files (train.scenarios, every only.scenarios) as absolute
    paths, so that trials train on them from any working folder (built-in keys stay as they are)."""
    def resolve(items: tuple[str, ...]) -> tuple[str, ...]:
        return tuple(s if s in SCENARIO_KEYS else str(scenario_path(s, source).resolve()) for s in items)

    reproduction = {name: dataclasses.replace(rp, only=dataclasses.replace(rp.only, scenarios=resolve(rp.only.scenarios)))
                    for name, rp in exp.reproduction.items()}
    return dataclasses.replace(exp, train=dataclasses.replace(exp.train, scenarios=resolve(exp.train.scenarios)),
                               reproduction=reproduction)


def experiment_from_dict(data: Any, source: str) -> Experiment:
    problems: list[str] = []
    exp = _build_dataclass(Experiment, data, "", problems)
    if not problems and exp is not None:
        problems += semantic_problems(exp, Path(source).stem, source)
    if problems:
        raise ConfigError([f"{source}: {p}" for p in problems])
    return dataclasses.replace(_resolve_scenarios(exp, source), source=str(source))


def load_experiment(path: str | Path) -> Experiment:
    return experiment_from_dict(read_yaml_file(path), str(path))


def load_experiments(directory: str | Path | None = None, only: list[str] | None = None) -> list[Experiment]:
    """Every experiment file of ``directory`` (default: the packaged ones; ``*.yaml`` or ``*.yml``), in
    report order.  A directory that is missing or holds no experiment file is an error, not an empty
    study."""
    directory = Path(directory) if directory is not None else EXPERIMENTS_DIR
    if not directory.is_dir():
        raise ConfigError([f"{directory}: no such directory (the experiment files, one <experiment>.yaml each)"])
    files = yaml_files_in(directory)
    if not files:
        raise ConfigError([f"{directory}: no experiment files (*.yaml) in it"])
    stems = [f.stem for f in files]
    twice = sorted({f.name for f in files if stems.count(f.stem) > 1})
    if twice:
        raise ConfigError([f"{directory}: {' and '.join(twice)} name the same experiment; keep one"])
    exps = [load_experiment(p) for p in files]
    exps.sort(key=lambda e: (e.order, e.experiment))
    if only:
        known = {e.experiment for e in exps}
        unknown = [o for o in only if o not in known]
        if unknown:
            raise ConfigError([f"--only: unknown experiment{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} "
                               f"(known: {', '.join(e.experiment for e in exps)})"])
        exps = [e for e in exps if e.experiment in only]
    return exps
