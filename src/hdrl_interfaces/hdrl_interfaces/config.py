"""Typed, validated configuration: every parameter of Tables 2 and 4 and every MODEL.md choice.

A config is a tree of frozen dataclasses.  :func:`load_config` reads YAML (:mod:`.inputs`: size,
encoding, duplicate-key and alias limits), applies ``--set`` style overrides, and refuses unknown
keys, wrong types, non-finite numbers, numbers outside their physical range (:data:`RANGES`) and
configs whose episode could be longer than :data:`MAX_FLIGHT_PERIODS` / :data:`MAX_SLOTS` with a
:class:`ConfigError` that lists every problem as ``file: field: problem``.
"""

from __future__ import annotations

import dataclasses
import math
import re
import typing
from dataclasses import dataclass
from dataclasses import field as dc_field
from pathlib import Path
from typing import Any

from . import PACKAGE_DIR
from .inputs import ConfigError, check_known_keys, load_yaml_value, read_yaml_file, short

from .energy import move_cost
from .params import ChannelParams, FieldParams, RotorcraftParams, UavParams  # noqa: F401  (RotorcraftParams: re-exported)


def signed(default: float) -> Any:
    """A numeric field that may be negative (penalties)."""
    return dc_field(default=default, metadata={"signed": True})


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


UPPER_INPUTS = ("maps", "maps+planner", "planner", "planner+gated", "planner+scaled", "planner+scaled+land",
                "planner+reach+land", "planner+field+land")  # learning/features.py
# reference policies that may label the upper level; "field+greedy": per episode the better of the two
# (hdrl_planner.learning.experts)
UPPER_EXPERTS = ("oracle", "climb", "reach", "field", "field+greedy")
# the field rule's way home once the return is due (hdrl_planner.oracle.ClimbPolicy): the first shortest
# move in N/E/S/W order, or the shortest move with the largest field gain
FIELD_RETURNS = ("first", "best")
# how the lower label chooses the nodes it saves at the storage cap (iot_field.reward_split.reward_aware_split)
LOWER_EXPERT_SAVES = ("slot", "steady")
# how the field rule's stay test (hdrl_planner.oracle.drains_everything) shares the band among the nodes:
# each node in turn with the whole band, or each node its own fixed share of it
FIELD_STAY_CHECKS = ("full_band", "band_split")
LOWER_INPUTS = ("maps", "maps+nodes", "nodes", "nodes+risk")
LOWER_ACTORS = ("mlp", "per_node")  # learning/networks.py
IMAGE_NODES = 7  # the nodes of the built-in scenarios, whose images are half of the training layouts
MAX_IOT_NODES = 32  # the most IoT nodes a scenario may have (scenario.MAX_NODES; README "Valid ranges")


def layout_node_counts(random_layout_nodes) -> tuple[int, ...]:
    """The node counts of the training layouts, sorted: ``agent.random_layout_nodes`` and the images' 7."""
    return tuple(sorted(set(random_layout_nodes) | {IMAGE_NODES}))

UPPER_ACTORS = ("mlp", "per_option", "per_option_land", "per_option_land_pooled")  # learning/networks.py
UPPER_CRITIC_INPUTS = ("scores", "softmax")  # learning/networks.make_action_transform


def has_node_mask(random_layout_nodes) -> bool:
    """Whether inputs trained over these node counts end with a node mask: any count besides the
    images' 7 (:attr:`AgentConfig.node_mask`, also of a trained model's ``random_layout_nodes``)."""
    return layout_node_counts(random_layout_nodes) != (IMAGE_NODES,)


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
    expert_weight: float = 0.0  # weight of the auxiliary cross-entropy toward the expert's action (DDPG and SAC)
    expert_anneal_episodes: int = 0  # anneal expert_weight linearly to expert_weight_final over this many episodes
    expert_weight_final: float = 0.0
    update_every: int = 1  # update after every k-th flight period (1: Algorithm 1, an update per period)


def _lower_default() -> LevelConfig:
    """Table 4's lower level (with :class:`LevelConfig`'s upper-level defaults, the one home of Table 4
    in code: the learners' configs are built from these, ``learning.ddpg.ddpg_config``; default.yaml
    says the same, and tests/interfaces/test_config.py holds the two equal)."""
    return LevelConfig(gamma=0.995, tau=1e-5, exploration_noise=1.0)


@dataclass(frozen=True)
class AgentConfig:
    batch_size: int = 128
    hidden_size: int = 128
    sac_lower_action_scale: float = 5.0  # TBH-SAC lower level: scores = scale * tanh(u) before the softmax
    upper_inputs: str = "maps"  # maps (paper: CNN features + E), maps+planner, planner (learning/features.py)
    lower_inputs: str = "maps"  # maps (paper: CNN features + E + slot), maps+nodes, nodes, nodes+risk
    lower_actor: str = "mlp"  # mlp (paper: one MLP over all inputs) or per_node (networks.PerNodeActor; nodes inputs only)
    # mlp (paper) or per_option (networks.PerOptionActor: the moves scored with shared weights; planner
    # inputs only); the DDPG upper level of tbh-ddpg and tdma-ddpg (tbjn-ddpg's joint actor and
    # tbh-sac's keep the MLP, as lower_actor per_node applies to tbh-ddpg alone)
    # (per_option_land: the land option's own inputs also hold the land-now flag, networks.PerOptionActor;
    # per_option_land_pooled: and the per-node inputs are pooled over the nodes, so the model flies any node count)
    upper_actor: str = "mlp"
    # what the DDPG upper critic sees of an option (tbh-ddpg, tdma-ddpg): the actor's raw 6 scores
    # (MODEL.md 9, the paper) or softmax(scores), which bounds the critic's input (the raw scores of
    # the shipped models drifted to ~3e5, and a rare state's option, such as landing, lost to the drift)
    upper_critic_input: str = "scores"
    expert_episodes: int = 0  # the first N training episodes are flown by the experts (demonstrations)
    upper_expert: str = "oracle"  # who labels the upper level's states: oracle, climb, reach, field or field+greedy
    # the collection potential of the planner inputs and the local rules (hdrl_planner.oracle): the mean
    # over these horizons T (slots) of sum_i w_i min(log(1 + q_i T / max(D_i, 1 Mb)), log 2)
    potential_horizons_slots: tuple[float, ...] = (16.0,)
    # the collection potential divided by its largest value over the flyable cells (scale-free: the
    # field rule's cost per move is then a share of the best cell's potential; hdrl_planner.oracle)
    potential_normalised: bool = False
    field_step_weight: float = 0.0  # the field rule's gain per move adds this x the move's one-step change of the potential
    # the field rule's charge per move, in collection potential (hdrl_planner.oracle.field_potential):
    # a target t is worth P(t) - cost x d(c, t) from cell c; above the hover margin 0.001
    field_move_cost: float = 0.01
    # the step term (field_step_weight x the one-step change) clipped to +- this x field_move_cost, so
    # that it orders moves the field part ties but cannot turn a step toward the best target into a
    # hover (0: not clipped)
    field_step_cap: float = 0.0
    field_return: str = "first"  # the field rule's way home (FIELD_RETURNS)
    # the field rule hovers where the mean channel empties every node before the mission ends
    # (hdrl_planner.oracle.drains_everything), and the field terms' climb flag says so
    field_stay: bool = False
    field_stay_check: str = "full_band"  # how that test shares the band (FIELD_STAY_CHECKS)
    # the lower level's training label (the reward-aware split) saves a node at the storage cap to this
    # far below D_max instead of by a hair (iot_field.reward_split; 0: the exact r_lo-optimal split)
    lower_expert_margin_mb: float = 0.0
    # ... and chooses the nodes to save by this slot's reward ("slot"), or as if each at-risk node
    # held its level once saved, D_max - margin ("steady"; iot_field.reward_split.reward_aware_split)
    lower_expert_save: str = "slot"
    expert_flies_upper: bool = False  # diagnostics: the upper expert flies every episode (trains the lower level alone)
    # the node counts of the generator layouts of --scenario random (each episode draws one; the
    # built-in images keep their 7): with a count other than 7 the per-node inputs are padded to the
    # largest count and end with a node mask (node_mask), and the model must pool the nodes
    # (upper_actor per_option_land_pooled, lower_actor per_node: learning/features.NodePadding)
    random_layout_nodes: tuple[int, ...] = (7,)
    upper: LevelConfig = dc_field(default_factory=LevelConfig)
    lower: LevelConfig = dc_field(default_factory=_lower_default)

    @property
    def node_mask(self) -> bool:
        """Whether the per-node inputs end with a node mask (1 per node present): the training
        layouts have several node counts (``random_layout_nodes`` besides the images' 7), so their
        inputs are padded to the largest count and the networks pool over the present nodes only."""
        return has_node_mask(self.random_layout_nodes)

    @property
    def max_layout_nodes(self) -> int:
        """The largest node count of the training layouts (the images' and ``random_layout_nodes``)."""
        return layout_node_counts(self.random_layout_nodes)[-1]


UavConfig = UavParams  # the old names of the config's uav and field sections: the cores' classes
FieldConfig = FieldParams


def is_derived(f: dataclasses.Field) -> bool:
    """A field that follows from others (``FieldParams.slot_s``): not read from, nor written to, YAML."""
    return bool(f.metadata.get("derived"))


@dataclass(frozen=True)
class Config:
    uav: UavParams = dc_field(default_factory=UavParams)
    channel: ChannelParams = dc_field(default_factory=ChannelParams)
    field: FieldParams = dc_field(default_factory=FieldParams)  # noqa: A003
    episode: EpisodeConfig = dc_field(default_factory=EpisodeConfig)
    reward: RewardParams = dc_field(default_factory=RewardParams)
    agent: AgentConfig = dc_field(default_factory=AgentConfig)

    def __post_init__(self) -> None:
        # field.slot_s follows from the episode and the UAV (kept when those cannot give a length)
        if self.uav.speed_mps > 0 and self.episode.slots_per_period > 0 and self.field.slot_s != self.slot_s:
            object.__setattr__(self, "field", dataclasses.replace(self.field, slot_s=self.slot_s))

    # ---- views for the cores -----------------------------------------------------------------
    @property
    def slot_s(self) -> float:
        """delta_{n,m} in s: one flight period (d_cell / v) split into M slots (MODEL.md 1)."""
        return self.episode.d_cell_m / self.uav.speed_mps / self.episode.slots_per_period

    def uav_params(self) -> UavParams:
        """The UAV core's parameters: the ``uav`` section itself."""
        return self.uav

    def field_params(self) -> FieldParams:
        """The field core's parameters: the ``field`` section itself (its ``slot_s`` filled in)."""
        return self.field


# ---- physical ranges (issue 8) -------------------------------------------------------------------
@dataclass(frozen=True)
class Range:
    """The values a numeric field may take: [lo, hi], an end open where ``*_open``.  For a list
    field the range holds for each item.  ``why`` says what breaks outside it (README table)."""

    lo: float
    hi: float
    unit: str = ""
    why: str = ""
    lo_open: bool = False

    def __contains__(self, v: float) -> bool:
        return (self.lo < v if self.lo_open else self.lo <= v) and v <= self.hi

    def text(self) -> str:
        return f"{'(' if self.lo_open else '['}{self.lo:g}, {self.hi:g}]"


MAX_FLIGHT_PERIODS = 2000  # cap on ceil(E_max / min(1, P(v)/P(0))): the longest possible episode
MAX_SLOTS = 10_000  # cap on that times M (a greedy episode costs ~0.15 ms per slot)
MIN_HOVER_POWER_W = 1.0  # P0 + P1 = P(0): the unit of the normalised energy (MODEL.md 6)
MAX_LIST_ITEMS = 100  # jammer power / beamwidth choices

_LEVEL_RANGES = {
    "buffer_size": Range(1, 2_000_000, "transitions", "replay memory is allocated up front"),
    "gamma": Range(0, 1, "", "discount factor"),
    "tau": Range(0, 1, "", "soft update, eq. (17); 0 never updates the targets", lo_open=True),
    "actor_lr": Range(0, 1), "critic_lr": Range(0, 1),
    "exploration_noise": Range(0, 100, "", "std of the Gaussian on the scores"),
    "learning_starts": Range(0, 100_000_000, "transitions"),
    "noise_anneal_episodes": Range(0, 100_000_000, "episodes"),
    "exploration_noise_final": Range(0, 100),
    "expert_weight": Range(0, 1e6),
    "expert_anneal_episodes": Range(0, 100_000_000, "episodes"),
    "expert_weight_final": Range(0, 1e6),
    "update_every": Range(1, 10_000, "flight periods", "1 updates after every period (Algorithm 1)"),
}

#: every numeric config field and its range; tests/interfaces/test_input_limits.py checks that none is missing
#: and that the README's "Valid ranges" table lists each one.
RANGES: dict[str, Range] = {
    "uav.altitude_m": Range(1, 10_000, "m", "3-D distance >= H >= 1 m keeps the path loss (eq. 1) >= 0 dB"),
    "uav.speed_mps": Range(0.1, 200, "m/s", "slot length d_cell / v / M (v = 0 divides by zero); eq. (7) finite"),
    "uav.energy_max": Range(0, 2000, "hover periods", "with the episode-length cap", lo_open=True),
    "uav.rotorcraft.blade_profile_power_w": Range(0, 1e5, "W", "P0; P0 + P1 >= 1 W (hover power, the energy unit)"),
    "uav.rotorcraft.induced_power_w": Range(0, 1e5, "W", "P1; P0 + P1 >= 1 W"),
    "uav.rotorcraft.rotor_tip_speed_mps": Range(1, 1000, "m/s", "eq. (7) divides by u_tip^2"),
    "uav.rotorcraft.mean_induced_speed_mps": Range(0.1, 100, "m/s",
                                                   "eq. (7) divides by v0^4 and cancels for v >> v0"),
    "uav.rotorcraft.fuselage_drag_ratio": Range(0, 10, "", "d0"),
    "uav.rotorcraft.air_density_kgpm3": Range(0, 10, "kg/m^3", "rho (1.225 at sea level)"),
    "uav.rotorcraft.rotor_solidity": Range(0, 1, "", "s0: blade area / disk area"),
    "uav.rotorcraft.rotor_disk_area_m2": Range(0, 100, "m^2", "A_r"),
    "channel.node_tx_power_w": Range(0, 1000, "W", "P_i"),
    "channel.noise_psd_w_per_hz": Range(1e-25, 1e-6, "W/Hz",
                                        "S_N > 0: SINR (eq. 4) and the jammer layer divide by B S_N"),
    "channel.bandwidth_hz": Range(1, 1e11, "Hz", "B"),
    "channel.alpha_los": Range(0, 10, "", "path-loss exponent"),
    "channel.alpha_nlos": Range(0, 10, "", "path-loss exponent"),
    "channel.shadowing_var_los_db2": Range(0, 100, "dB^2", "sigma^2 <= 100: the gains 10^(-L/10) stay finite"),
    "channel.shadowing_var_nlos_db2": Range(0, 100, "dB^2", "as above"),
    "channel.path_loss_factor": Range(0, 100, "", "L = factor alpha log10(d)"),
    "channel.isotropic_gain": Range(0, 1000, "", "G_s"),
    "channel.jammer_power_dbm_choices": Range(-150, 100, "dBm", "each; 1 fW to 10 MW (1e6 dBm overflows)"),
    "channel.jammer_beamwidth_deg_choices": Range(1, 179, "deg",
                                                  "each; G_j = 4 G_s / tan^2(theta/2) (eq. 3) finite"),
    "channel.jammer_layer_inr_db_max": Range(1, 1000, "dB", "observation: INR dB / this (0 gives NaN)"),
    "channel.delta_csi_db": Range(0, 100, "dB", "robustness variant"),
    "channel.delta_inf": Range(0, 1000, "", "robustness variant"),
    "field.growth_mb": Range(0, 1e4, "Mb per slot", "d_inc; the totals stay finite"),
    "field.storage_mb": Range(1e-3, 1e6, "Mb", "D_max > 0: the observation divides by it"),
    "field.threshold_mb": Range(0, 1e6, "Mb", "xi"),
    "episode.d_cell_m": Range(1, 10_000, "m", "cell side"),
    "episode.slots_per_period": Range(1, 100, "slots", "M; with the episode-length cap"),
    "reward.collection_factor": Range(0, 1e4),
    "reward.loss_penalty": Range(-1e4, 1e4),
    "reward.collision_penalty": Range(-1e4, 1e4),
    "reward.return_factor": Range(0, 1e4),
    "reward.return_threshold": Range(0, 2000, "energy"),
    "reward.crash_factor_distance": Range(-1e4, 1e4),
    "reward.crash_factor_constant": Range(-1e6, 1e6),
    "agent.batch_size": Range(1, 65_536, "transitions"),
    "agent.hidden_size": Range(1, 4096, "units"),
    "agent.sac_lower_action_scale": Range(0, 100, "", "scores = scale tanh(u)", lo_open=True),
    "agent.expert_episodes": Range(0, 100_000_000, "episodes"),
    "agent.potential_horizons_slots": Range(0, 10_000, "slots", "each; T = 0 makes every cell worth 0", lo_open=True),
    "agent.field_step_weight": Range(0, 1000, "", "0: the field gains alone"),
    "agent.field_move_cost": Range(1e-3, 1000, "", "a step toward the best target must gain more than the "
                                   "hover margin 0.001", lo_open=True),
    "agent.field_step_cap": Range(0, 1000, "", "0: the step term is not clipped"),
    "agent.lower_expert_margin_mb": Range(0, 1e6, "Mb", "0: the exact reward-aware split"),
    "agent.random_layout_nodes": Range(1, MAX_IOT_NODES, "nodes", "each; the generator's counts (hdrl layouts --nodes)"),
    **{f"agent.{level}.{k}": r for level in ("upper", "lower") for k, r in _LEVEL_RANGES.items()},
}


def episode_bound(cfg: Config) -> tuple[int, int]:
    """(flight periods, slots) of the longest possible episode: every period costs at least
    c_min = min(1, P(v)/P(0)) energy (a hover costs 1, a move P(v)/P(0)), and the episode ends once
    E <= 0 after a period's slots, so at most ceil(E_max / c_min) periods of M slots (bounds.py)."""
    c_min = min(1.0, move_cost(cfg.uav.speed_mps, cfg.uav.rotorcraft))
    periods = math.ceil(cfg.uav.energy_max / c_min) if c_min > 0 else math.inf
    return periods, periods * cfg.episode.slots_per_period


def ranges_markdown() -> str:
    """The README's "Valid ranges" table (tests check that the README holds it)."""
    default_why = {"reward.": "rewards stay finite over the longest episode (eqs. 10-16)",
                   "agent.": "training hyper-parameter (Table 4)"}
    lines = ["| config key | range | unit | why |", "|---|---|---|---|"]
    for key, r in RANGES.items():
        why = r.why or next((w for prefix, w in default_why.items() if key.startswith(prefix)), "")
        lines.append(f"| `{key}` | {r.text()} | {r.unit} | {why} |")
    return "\n".join(lines)


# ---- strict loading ------------------------------------------------------------------------------
def _check_number(value: Any, want: type, where: str, allow_negative: bool, problems: list[str],
                  rng: Range | None = None) -> Any:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        problems.append(f"{where}: expected a number, got {short(value)}")
        return None
    if want is int and isinstance(value, float) and not value.is_integer():
        problems.append(f"{where}: expected an integer, got {short(value)}")
        return None
    if isinstance(value, int) and abs(value) > 1e300:  # float() of it would overflow
        problems.append(f"{where}: out of range{' ' + rng.text() if rng else ''}, got {short(value)}")
        return None
    if not math.isfinite(value):
        problems.append(f"{where}: must be finite, got {short(value)}")
        return None
    if rng is not None and value not in rng:
        span = f"(range {rng.text()}{' ' + rng.unit if rng.unit else ''})"
        if value < 0 <= rng.lo:
            problems.append(f"{where}: must not be negative, got {short(value)} {span}")
        elif value == 0 and rng.lo == 0 and rng.lo_open:
            problems.append(f"{where}: must be greater than 0, got {short(value)} {span}")
        else:
            problems.append(f"{where}: out of range {rng.text()}{' ' + rng.unit if rng.unit else ''}, "
                            f"got {short(value)}")
        return None
    if rng is None and value < 0 and not allow_negative:
        problems.append(f"{where}: must not be negative, got {short(value)}")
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
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init and not is_derived(f)}
    check_known_keys(data, sorted(fields), where, problems)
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
                problems.append(f"{path}: expected true or false, got {short(value)}")
        elif want is str:
            if isinstance(value, str) and len(value) <= 200:
                kwargs[name] = value
            else:
                problems.append(f"{path}: expected a string of at most 200 characters, got {short(value)}")
        elif want in (int, float):
            v = _check_number(value, want, path, f.metadata.get("signed", False), problems, RANGES.get(path))
            if v is not None:
                kwargs[name] = v
        elif typing.get_origin(want) is tuple:
            if not isinstance(value, list) or not value or len(value) > MAX_LIST_ITEMS:
                problems.append(f"{path}: expected a non-empty list of at most {MAX_LIST_ITEMS} numbers, "
                                f"got {short(value)}")
                continue
            rng, item = RANGES.get(path), typing.get_args(want)[0]  # float, or int (node counts)
            items = [_check_number(v, item, f"{path}[{i}]", False, problems, rng) for i, v in enumerate(value)]
            if all(i is not None for i in items):
                kwargs[name] = tuple(items)
        else:  # pragma: no cover - every field type is handled above
            raise TypeError(f"unsupported config field type {want}")
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:  # pragma: no cover - defensive
        problems.append(f"{where}: {exc}")
        return cls()


def _override_label(text: str) -> str:
    if not text.isprintable():
        return "--set " + short(text)
    return "--set " + (text if len(text) <= 80 else text[:77] + "...")


def parse_override(text: str) -> tuple[list[str], Any]:
    """``a.b.c=value`` -> (["a", "b", "c"], YAML-parsed value), with the limits of :mod:`.inputs`."""
    if "=" not in text:
        raise ConfigError([f"{_override_label(text)}: expected KEY=VALUE, e.g. channel.bandwidth_hz=350000"])
    key, raw = text.split("=", 1)
    keys = key.strip().split(".")
    if any(not k or len(k) > 60 for k in keys):
        raise ConfigError([f"{_override_label(text)}: expected KEY=VALUE with KEY like section.key "
                           f"(dot-separated names), got key {short(key.strip())}"])
    return keys, load_yaml_value(raw, _override_label(text))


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


def read_yaml(path: str | Path, allow_empty: bool = False) -> Any:
    """A user YAML file through the one safe reader (:func:`.inputs.read_yaml_file`)."""
    return read_yaml_file(path, allow_empty=allow_empty)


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
    """Checks across fields (each field's own range is checked while building, :data:`RANGES`)."""
    out = []
    rc = cfg.uav.rotorcraft
    if rc.blade_profile_power_w + rc.induced_power_w < MIN_HOVER_POWER_W:
        out.append(f"uav.rotorcraft: the hover power P(0) = blade_profile_power_w + induced_power_w = "
                   f"{rc.blade_profile_power_w + rc.induced_power_w:g} W must be at least {MIN_HOVER_POWER_W:g} W "
                   "(it is the unit of the normalised energy, eq. 7)")
    else:
        periods, slots = episode_bound(cfg)
        if periods > MAX_FLIGHT_PERIODS or slots > MAX_SLOTS:
            out.append(f"uav.energy_max: an episode could last {periods} flight periods ({slots} slots) with "
                       f"E_max = {cfg.uav.energy_max:g}, min(1, P(v)/P(0)) per period and M = "
                       f"{cfg.episode.slots_per_period}; the cap is {MAX_FLIGHT_PERIODS} periods and "
                       f"{MAX_SLOTS} slots (lower uav.energy_max or episode.slots_per_period)")
    for level in ("upper", "lower"):
        lc: LevelConfig = getattr(cfg.agent, level)
        if lc.buffer_size < cfg.agent.batch_size:
            out.append(f"agent.{level}.buffer_size: must hold at least one batch ({cfg.agent.batch_size})")
    if cfg.agent.upper_inputs not in UPPER_INPUTS:
        out.append(f"agent.upper_inputs: must be one of {', '.join(UPPER_INPUTS)}, got {short(cfg.agent.upper_inputs)}")
    if cfg.agent.upper_expert not in UPPER_EXPERTS:
        out.append(f"agent.upper_expert: must be one of {', '.join(UPPER_EXPERTS)}, got {short(cfg.agent.upper_expert)}")
    if cfg.agent.field_return not in FIELD_RETURNS:
        out.append(f"agent.field_return: must be one of {', '.join(FIELD_RETURNS)}, got {short(cfg.agent.field_return)}")
    if cfg.agent.field_stay_check not in FIELD_STAY_CHECKS:
        out.append(f"agent.field_stay_check: must be one of {', '.join(FIELD_STAY_CHECKS)}, "
                   f"got {short(cfg.agent.field_stay_check)}")
    if cfg.agent.lower_expert_save not in LOWER_EXPERT_SAVES:
        out.append(f"agent.lower_expert_save: must be one of {', '.join(LOWER_EXPERT_SAVES)}, "
                   f"got {short(cfg.agent.lower_expert_save)}")
    if cfg.agent.lower_inputs not in LOWER_INPUTS:
        out.append(f"agent.lower_inputs: must be one of {', '.join(LOWER_INPUTS)}, got {short(cfg.agent.lower_inputs)}")
    if cfg.agent.upper_critic_input not in UPPER_CRITIC_INPUTS:
        out.append(f"agent.upper_critic_input: must be one of {', '.join(UPPER_CRITIC_INPUTS)}, "
                   f"got {short(cfg.agent.upper_critic_input)}")
    if cfg.agent.upper_actor not in UPPER_ACTORS:
        out.append(f"agent.upper_actor: must be one of {', '.join(UPPER_ACTORS)}, got {short(cfg.agent.upper_actor)}")
    elif cfg.agent.upper_actor != "mlp" and (
            "maps" in str(cfg.agent.upper_inputs).split("+") or "planner" not in str(cfg.agent.upper_inputs).split("+")):
        out.append(f"agent.upper_actor: {cfg.agent.upper_actor} needs the planner inputs without maps (agent.upper_inputs "
                   f"planner...), got {short(cfg.agent.upper_inputs)}")
    elif cfg.agent.upper_actor.startswith("per_option_land") and "land" not in str(cfg.agent.upper_inputs).split("+"):
        out.append(f"agent.upper_actor: {cfg.agent.upper_actor} needs the land-now flag (agent.upper_inputs ...+land), "
                   f"got {short(cfg.agent.upper_inputs)}")
    if cfg.agent.lower_actor not in LOWER_ACTORS:
        out.append(f"agent.lower_actor: must be one of {', '.join(LOWER_ACTORS)}, got {short(cfg.agent.lower_actor)}")
    elif cfg.agent.lower_actor == "per_node" and "maps" in str(cfg.agent.lower_inputs).split("+"):
        out.append("agent.lower_actor: per_node needs per-node inputs only (agent.lower_inputs nodes or nodes+risk), "
                   f"got {short(cfg.agent.lower_inputs)}")
    if cfg.agent.node_mask and (cfg.agent.upper_actor != "per_option_land_pooled" or cfg.agent.lower_actor != "per_node"):
        counts = ", ".join(map(str, layout_node_counts(cfg.agent.random_layout_nodes)))
        out.append(f"agent.random_layout_nodes: layouts of several node counts ({counts}) "
                   "need networks none of whose weights depends on the count: agent.upper_actor per_option_land_pooled "
                   f"and agent.lower_actor per_node, got {short(cfg.agent.upper_actor)} and {short(cfg.agent.lower_actor)}")
    return out


def load_config(path: str | Path | None = None, overrides: list[str] | None = None) -> Config:
    """Load the default config (or ``path``), apply ``KEY=VALUE`` overrides, validate."""
    path = Path(path) if path is not None else default_config_path()
    data = read_yaml(path)
    cfg = config_from_dict(data, str(path))  # the file's own problems name the file
    if not overrides:
        return cfg
    merged = apply_overrides(data if isinstance(data, dict) else {}, overrides)
    try:
        return config_from_dict(merged, _SOURCE)
    except ConfigError as exc:
        raise ConfigError([_name_overrides(p, overrides) for p in exc.problems]) from None


_SOURCE = "\0overrides"  # placeholder source of a problem, replaced by the overrides it concerns


def _name_overrides(problem: str, overrides: list[str]) -> str:
    """``problem`` (``_SOURCE: path: message``) named after the ``--set`` options it concerns: those
    whose key is the problem's path, lies above or below it, or is named in the message (a check
    across fields), so a preset's dozen overrides are not all listed when one of them, or the
    user's, is wrong; after all of them where none matches."""
    text = problem.removeprefix(_SOURCE + ": ")
    path = text.split(":", 1)[0].split("[", 1)[0]
    keys = [o.split("=", 1)[0].strip() for o in overrides]
    hit = [o for o, k in zip(overrides, keys)
           if k == path or path.startswith(k + ".") or k.startswith(path + ".")
           or re.search(rf"(?<![\w.]){re.escape(k)}(?!\w)", text)]
    return " ".join(_override_label(o) for o in (hit or overrides)) + ": " + text


def config_to_dict(cfg: Any) -> dict:
    """The config as plain YAML/JSON data (lists for tuples), without the derived fields: what
    :func:`config_from_dict` reads back, and what the scenario fingerprint hashes."""

    def plain(x):
        if dataclasses.is_dataclass(x):
            return {f.name: plain(getattr(x, f.name)) for f in dataclasses.fields(x) if not is_derived(f)}
        if isinstance(x, (tuple, list)):
            return [plain(v) for v in x]
        if isinstance(x, dict):
            return {k: plain(v) for k, v in x.items()}
        return x

    return plain(cfg)
