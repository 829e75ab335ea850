"""Typed, validated configuration: every parameter of Tables 2 and 4 and every MODEL.md choice.

A config is a tree of frozen dataclasses.  :func:`load_config` reads YAML, applies ``--set`` style
overrides, and refuses unknown keys, wrong types, negative or non-finite numbers with a
:class:`ConfigError` that lists every problem as ``file: field: problem``.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass
from dataclasses import field as dc_field
from pathlib import Path
from typing import Any

import yaml

from . import PACKAGE_DIR

from iot_field.channel import ChannelParams
from iot_field.field import FieldParams
from uav_sim.energy import RotorcraftParams
from uav_sim.flight import UavParams


class ConfigError(ValueError):
    """A bad config or scenario file.  ``problems`` holds one ``file: field: problem`` line each."""

    def __init__(self, problems: list[str]) -> None:
        super().__init__("\n".join(problems))
        self.problems = problems


def signed(default: float) -> Any:
    """A numeric field that may be negative (penalties)."""
    return dc_field(default=default, metadata={"signed": True})


@dataclass(frozen=True)
class FieldConfig:
    """IoT data parameters (Table 2).  The slot length follows from d_cell, v and M."""

    growth_mb: float = 0.2  # d_inc
    storage_mb: float = 65.0  # D_max
    threshold_mb: float = 0.001  # xi


@dataclass(frozen=True)
class EpisodeConfig:
    d_cell_m: float = 20.0
    slots_per_period: int = 4  # M
    randomize_start: bool = False  # MODEL.md 2: random take-off cell instead of the one nearest the centre


@dataclass(frozen=True)
class RewardParams:
    """Table 4 reward constants (eqs. 10-16)."""

    collection_factor: float = 1.5  # epsilon_cen
    loss_penalty: float = signed(-1.0)  # r_ls, per node at D_max
    collision_penalty: float = signed(-7.0)  # r_csn
    return_factor: float = 10.0  # epsilon_re
    return_threshold: float = 10.0  # E_tsd
    crash_factor_distance: float = signed(-10.0)  # epsilon_ld1
    crash_factor_constant: float = signed(-100.0)  # epsilon_ld2


UPPER_INPUTS = ("maps", "maps+planner", "planner", "planner+gated", "planner+scaled")  # learning/features.py
LOWER_INPUTS = ("maps", "maps+nodes", "nodes", "nodes+risk")
LOWER_ACTORS = ("mlp", "per_node")  # learning/networks.py


@dataclass(frozen=True)
class LevelConfig:
    """One DDPG/SAC level (Table 4)."""

    buffer_size: int = 30000
    gamma: float = 0.99
    tau: float = 0.005  # soft update epsilon, eq. (17)
    actor_lr: float = 1e-4
    critic_lr: float = 1e-4
    exploration_noise: float = 3.0  # std of the Gaussian added to the actor's scores
    learning_starts: int = 30000  # Algorithm 1: update once the buffer holds U (resp. L) transitions
    # ---- beyond Table 4 (the default preset turns these on; 0 = the paper's algorithm) ----
    noise_anneal_episodes: int = 0  # anneal the noise linearly to exploration_noise_final over this many episodes
    exploration_noise_final: float = 0.0
    expert_weight: float = 0.0  # weight of the auxiliary cross-entropy toward the expert's action (DDPG only)


def _lower_default() -> LevelConfig:
    return LevelConfig(gamma=0.995, tau=1e-5, exploration_noise=1.0)


@dataclass(frozen=True)
class AgentConfig:
    batch_size: int = 128
    hidden_size: int = 128
    sac_lower_action_scale: float = 5.0  # TBH-SAC lower level: scores = scale * tanh(u) before the softmax
    upper_inputs: str = "maps"  # maps (paper: CNN features + E), maps+planner, planner (learning/features.py)
    lower_inputs: str = "maps"  # maps (paper: CNN features + E + slot), maps+nodes, nodes, nodes+risk
    lower_actor: str = "mlp"  # mlp (paper: one MLP over all inputs) or per_node (networks.PerNodeActor; nodes inputs only)
    expert_episodes: int = 0  # the first N training episodes are flown by the experts (demonstrations)
    upper_expert: str = "oracle"  # who labels the upper level's states: oracle or climb (policies)
    expert_flies_upper: bool = False  # diagnostics: the upper expert flies every episode (trains the lower level alone)
    upper: LevelConfig = dc_field(default_factory=LevelConfig)
    lower: LevelConfig = dc_field(default_factory=_lower_default)


@dataclass(frozen=True)
class UavConfig:
    altitude_m: float = 30.0
    speed_mps: float = 20.0
    energy_max: float = 90.0
    rotorcraft: RotorcraftParams = dc_field(default_factory=RotorcraftParams)


@dataclass(frozen=True)
class Config:
    uav: UavConfig = dc_field(default_factory=UavConfig)
    channel: ChannelParams = dc_field(default_factory=ChannelParams)
    field: FieldConfig = dc_field(default_factory=FieldConfig)  # noqa: A003
    episode: EpisodeConfig = dc_field(default_factory=EpisodeConfig)
    reward: RewardParams = dc_field(default_factory=RewardParams)
    agent: AgentConfig = dc_field(default_factory=AgentConfig)

    # ---- views for the cores -----------------------------------------------------------------
    @property
    def slot_s(self) -> float:
        """delta_{n,m}: one flight period (d_cell / v) split into M slots (MODEL.md 1)."""
        return self.episode.d_cell_m / self.uav.speed_mps / self.episode.slots_per_period

    def uav_params(self) -> UavParams:
        u = self.uav
        return UavParams(altitude_m=u.altitude_m, speed_mps=u.speed_mps, energy_max=u.energy_max,
                         rotorcraft=u.rotorcraft)

    def field_params(self) -> FieldParams:
        f = self.field
        return FieldParams(slot_s=self.slot_s, growth_mb=f.growth_mb, storage_mb=f.storage_mb,
                           threshold_mb=f.threshold_mb)


# ---- strict loading ------------------------------------------------------------------------------
def _check_number(value: Any, want: type, where: str, allow_negative: bool, problems: list[str]) -> Any:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        problems.append(f"{where}: expected a number, got {value!r}")
        return None
    if want is int and not float(value).is_integer():
        problems.append(f"{where}: expected an integer, got {value!r}")
        return None
    if not math.isfinite(value):
        problems.append(f"{where}: must be finite, got {value!r}")
        return None
    if value < 0 and not allow_negative:
        problems.append(f"{where}: must not be negative, got {value!r}")
        return None
    return int(value) if want is int else float(value)


def build_dataclass(cls: type, data: Any, where: str, problems: list[str]) -> Any:
    """Build ``cls`` from a mapping, checking every key and value; problems are appended."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        problems.append(f"{where or '<top>'}: expected a mapping, got {type(data).__name__}")
        return cls()
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for key in data:
        if key not in fields:
            near = ", ".join(sorted(fields))
            problems.append(f"{where + '.' if where else ''}{key}: unknown key (allowed here: {near})")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        if name not in data:
            continue
        path = f"{where}.{name}" if where else name
        want = hints[name]
        value = data[name]
        if dataclasses.is_dataclass(want):
            kwargs[name] = build_dataclass(want, value, path, problems)
        elif want is bool:
            if isinstance(value, bool):
                kwargs[name] = value
            else:
                problems.append(f"{path}: expected true or false, got {value!r}")
        elif want is str:
            if isinstance(value, str) and len(value) <= 200:
                kwargs[name] = value
            else:
                problems.append(f"{path}: expected a string, got {type(value).__name__}")
        elif want in (int, float):
            v = _check_number(value, want, path, f.metadata.get("signed", False), problems)
            if v is not None:
                kwargs[name] = v
        elif typing.get_origin(want) is tuple:
            if not isinstance(value, list) or not value:
                problems.append(f"{path}: expected a non-empty list of numbers, got {value!r}")
                continue
            items = [_check_number(v, float, f"{path}[{i}]", False, problems) for i, v in enumerate(value)]
            if all(i is not None for i in items):
                kwargs[name] = tuple(items)
        else:  # pragma: no cover - every field type is handled above
            raise TypeError(f"unsupported config field type {want}")
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:  # pragma: no cover - defensive
        problems.append(f"{where}: {exc}")
        return cls()


def parse_override(text: str) -> tuple[list[str], Any]:
    """``a.b.c=value`` -> (["a", "b", "c"], YAML-parsed value)."""
    if "=" not in text:
        raise ConfigError([f"--set {text}: expected KEY=VALUE, e.g. channel.bandwidth_hz=350000"])
    key, raw = text.split("=", 1)
    return key.strip().split("."), yaml.safe_load(raw)


def apply_overrides(data: dict, overrides: list[str]) -> dict:
    data = dict(data)
    for text in overrides:
        keys, value = parse_override(text)
        node = data
        for k in keys[:-1]:
            child = node.get(k)
            child = dict(child) if isinstance(child, dict) else {}
            node[k] = child
            node = child
        node[keys[-1]] = value
    return data


def default_config_path() -> Path:
    return PACKAGE_DIR / "config" / "default.yaml"


def read_yaml(path: Path) -> Any:
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise ConfigError([f"{path}: cannot read: {exc.strerror}"]) from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError([f"{path}: not valid YAML: {exc}"]) from None


def config_from_dict(data: Any, source: str = "<config>") -> Config:
    problems: list[str] = []
    cfg = build_dataclass(Config, data, "", problems)
    if not problems:
        problems += [f"{source}: {p}" for p in semantic_problems(cfg)]
    else:
        problems = [f"{source}: {p}" for p in problems]
    if problems:
        raise ConfigError(problems)
    return cfg


def semantic_problems(cfg: Config) -> list[str]:
    out = []
    positive = {
        "uav.altitude_m": cfg.uav.altitude_m, "uav.speed_mps": cfg.uav.speed_mps,
        "uav.energy_max": cfg.uav.energy_max, "episode.d_cell_m": cfg.episode.d_cell_m,
        "episode.slots_per_period": cfg.episode.slots_per_period, "channel.bandwidth_hz": cfg.channel.bandwidth_hz,
        "channel.noise_psd_w_per_hz": cfg.channel.noise_psd_w_per_hz, "field.storage_mb": cfg.field.storage_mb,
        "agent.batch_size": cfg.agent.batch_size, "agent.hidden_size": cfg.agent.hidden_size,
    }
    out += [f"{k}: must be greater than 0, got {v!r}" for k, v in positive.items() if v <= 0]
    if any(not 0 < b < 180 for b in cfg.channel.jammer_beamwidth_deg_choices):
        out.append("channel.jammer_beamwidth_deg_choices: each beamwidth must be in (0, 180) degrees")
    for level in ("upper", "lower"):
        lc: LevelConfig = getattr(cfg.agent, level)
        if not 0 <= lc.gamma <= 1:
            out.append(f"agent.{level}.gamma: must be in [0, 1], got {lc.gamma}")
        if not 0 < lc.tau <= 1:
            out.append(f"agent.{level}.tau: must be in (0, 1], got {lc.tau}")
        if lc.noise_anneal_episodes < 0 or lc.exploration_noise_final < 0:
            out.append(f"agent.{level}: noise_anneal_episodes and exploration_noise_final must be >= 0")
        if lc.buffer_size < cfg.agent.batch_size:
            out.append(f"agent.{level}.buffer_size: must hold at least one batch ({cfg.agent.batch_size})")
    if cfg.agent.upper_inputs not in UPPER_INPUTS:
        out.append(f"agent.upper_inputs: must be one of {', '.join(UPPER_INPUTS)}, got {cfg.agent.upper_inputs!r}")
    if cfg.agent.upper_expert not in ("oracle", "climb"):
        out.append(f"agent.upper_expert: must be oracle or climb, got {cfg.agent.upper_expert!r}")
    if cfg.agent.lower_inputs not in LOWER_INPUTS:
        out.append(f"agent.lower_inputs: must be one of {', '.join(LOWER_INPUTS)}, got {cfg.agent.lower_inputs!r}")
    if cfg.agent.lower_actor not in LOWER_ACTORS:
        out.append(f"agent.lower_actor: must be one of {', '.join(LOWER_ACTORS)}, got {cfg.agent.lower_actor!r}")
    elif cfg.agent.lower_actor == "per_node" and "maps" in str(cfg.agent.lower_inputs).split("+"):
        out.append("agent.lower_actor: per_node needs per-node inputs only (agent.lower_inputs nodes or nodes+risk), "
                   f"got {cfg.agent.lower_inputs!r}")
    return out


def load_config(path: str | Path | None = None, overrides: list[str] | None = None) -> Config:
    """Load the default config (or ``path``), apply ``KEY=VALUE`` overrides, validate."""
    path = Path(path) if path is not None else default_config_path()
    data = read_yaml(path)
    cfg = config_from_dict(data, str(path))  # the file's own problems name the file
    if not overrides:
        return cfg
    merged = apply_overrides(data if isinstance(data, dict) else {}, overrides)
    return config_from_dict(merged, "--set " + " --set ".join(overrides))


def config_to_dict(cfg: Any) -> dict:
    out = dataclasses.asdict(cfg)

    def fix(x):
        if isinstance(x, dict):
            return {k: fix(v) for k, v in x.items()}
        if isinstance(x, tuple):
            return [fix(v) for v in x]
        return x

    return fix(out)
