"""Reference policies (hover-only, random, the greedy heuristic) and the one policy registry.

A policy picks an option once per flight period (:meth:`Policy.option`) and a bandwidth split in Hz
once per slot (:meth:`Policy.split`).  Both see the :class:`MissionSim` (or a ROS-side view with
the same attributes: ``world``, ``cell``, ``energy``, ``field.remaining_mb``, ``slot_channel``,
``uav.move_cost`` ...), i.e. perfect CSI as the paper's eq. (4) assumes.  It works unchanged over
the direct and the ROS backends.

The registry (:func:`load_policy`, used by ``hdrl episode``/``eval``/``plot-episode``, the planner
node and ``hdrl bringup``) knows these names:

* the reference policies of :data:`REFERENCE_POLICIES` (``model_path`` must be empty): ``hover``,
  ``random``, ``greedy``, and the oracle planner with its climb, reach and field rules
  (:mod:`hdrl_planner.oracle`; they label the upper level's states in training, ``agent.upper_expert``);
* ``learned`` (aliases ``model``, ``trained``): trained actors from ``model_path`` (default: the
  shipped planner for the scenario's node count), :func:`hdrl_planner.learning.learned.load`;
* any name added with :func:`register_policy_loader`;
* ``package.module:factory``: ``factory(model_path, config)`` returns the policy (plug-in hook).

Entries are ``"module:attribute"`` strings, imported when the policy is asked for (as Gymnasium's
``entry_point``): naming a policy imports nothing, and this module imports neither torch nor rclpy.
"""

from __future__ import annotations

import importlib
import inspect
from typing import Callable, Protocol

import numpy as np

from iot_field.bandwidth import optimal_split
from iot_field.channel import rate_bps
from uav_sim.flight import MOVES, Option
from hdrl_interfaces.config import Config, ConfigError
from hdrl_interfaces.inputs import short
from hdrl_interfaces.world import Cell, GridMap

#: The reference policies (no model): name -> "module:Class" (or a factory), called with no arguments.
REFERENCE_POLICIES: dict[str, str] = {
    "hover": "hdrl_planner.policies:HoverPolicy",
    "random": "hdrl_planner.policies:RandomPolicy",
    "greedy": "hdrl_planner.policies:GreedyPolicy",
    "climb": "hdrl_planner.oracle:ClimbPolicy",
    "reach": "hdrl_planner.oracle:reach_policy",
    "field": "hdrl_planner.oracle:field_policy",
    "oracle": "hdrl_planner.oracle:OraclePolicy",
}
POLICIES = tuple(REFERENCE_POLICIES)


class Policy(Protocol):
    def reset(self, sim, seed: int) -> None: ...
    def option(self, sim) -> int: ...
    def split(self, sim) -> np.ndarray: ...


def open_moves(world: GridMap, cell: Cell) -> list[tuple[int, Cell]]:
    """The moves N/E/S/W that stay on the map and off no-fly cells: (index in :data:`MOVES` order,
    the cell the move enters)."""
    x, y = cell
    out = []
    for j, (dx, dy) in enumerate(MOVES.values()):
        nx, ny = x + dx, y + dy
        if world.inside((nx, ny)) and not world.no_fly[ny, nx]:
            out.append((j, (nx, ny)))
    return out


def step_towards(world: GridMap, cell: Cell, dist_map: np.ndarray) -> int:
    """The first move (N, E, S, W order) that lowers the BFS distance ``dist_map``; hover if none."""
    here = dist_map[cell[1], cell[0]]
    options = list(MOVES)
    for j, (nx, ny) in open_moves(world, cell):
        if 0 <= dist_map[ny, nx] < here:
            return int(options[j])
    return int(Option.HOVER)


def land_now(sim) -> bool:
    """On an L cell with E <= 1: one more hover (cost 1) would empty the battery (MODEL.md 6)."""
    x, y = sim.cell
    return sim.world.landing_distance_cells[y, x] == 0.0 and sim.energy <= 1.0


def equal_split(sim) -> np.ndarray:
    return np.full(sim.num_nodes, sim.bandwidth_hz / sim.num_nodes)


def best_split(sim) -> np.ndarray:
    """The per-slot optimal split for the current slot's channel (upper bound of any lower policy)."""
    ch = sim.slot_channel
    cfg = sim.config
    return optimal_split(ch.signal_w, ch.interference_w, sim.field.remaining_mb, sim.bandwidth_hz,
                         cfg.channel.noise_psd_w_per_hz, ch.noise_factor, cfg.slot_s)


def reward_split(sim, save_margin_mb: float = 0.0, save_decision: str = "slot") -> np.ndarray:
    """The per-slot reward-aware split: the optimal split, except that it pays for keeping a node
    below D_max when the -1 per node at the storage cap (eq. 12) outweighs the data given up.
    ``save_margin_mb``: a saved node ends that much below the cap, and ``save_decision`` how the
    saved nodes are chosen (a training label's margin and choice, ``agent.lower_expert_margin_mb``,
    ``agent.lower_expert_save``; ``iot_field.reward_split.reward_aware_split``)."""
    from iot_field.reward_split import reward_aware_split

    ch = sim.slot_channel
    cfg = sim.config
    return reward_aware_split(ch.signal_w, ch.interference_w, sim.field.remaining_mb, sim.bandwidth_hz,
                              cfg.channel.noise_psd_w_per_hz, ch.noise_factor, cfg.slot_s,
                              growth_mb=cfg.field.growth_mb, storage_mb=cfg.field.storage_mb,
                              threshold_mb=cfg.field.threshold_mb,
                              collection_factor=cfg.reward.collection_factor,
                              loss_penalty=cfg.reward.loss_penalty, save_margin_mb=save_margin_mb,
                              save_decision=save_decision)


def tdma_split(sim) -> np.ndarray:
    """TDMA baseline: the whole band to the node with the best achievable rate that still holds data."""
    ch = sim.slot_channel
    cfg = sim.config
    full = np.full(sim.num_nodes, sim.bandwidth_hz)
    rate = rate_bps(ch.signal_w, full, ch.interference_w, cfg.channel.noise_psd_w_per_hz, ch.noise_factor)
    rate = np.where(sim.field.remaining_mb > 0.0, rate, -1.0)
    b = np.zeros(sim.num_nodes)
    b[int(np.argmax(rate))] = sim.bandwidth_hz
    return b


class HoverPolicy:
    """Hover in place until the battery is empty (a floor for every comparison)."""

    def reset(self, sim, seed: int) -> None:
        pass

    def option(self, sim) -> int:
        return int(Option.HOVER)

    def split(self, sim) -> np.ndarray:
        return equal_split(sim)


class RandomPolicy:
    """Uniform random option, Dirichlet(1) random split."""

    def reset(self, sim, seed: int) -> None:
        self.rng = np.random.default_rng([seed, 2])

    def option(self, sim) -> int:
        return int(self.rng.integers(len(Option)))

    def split(self, sim) -> np.ndarray:
        return sim.bandwidth_hz * self.rng.dirichlet(np.ones(sim.num_nodes))


class GreedyPolicy:
    """Fly toward the node with the most remaining data per BFS distance, come home in time, and use
    the reward-aware split in every slot.

    Each period: head home (one step along a shortest flyable path to the nearest L cell) once one
    more period away would bring the energy to E_tsd before the UAV reaches L, so the return penalty
    of eq. (15) never applies; on L, hover until one more hover would empty the battery (E <= 1),
    then land.  Otherwise move one step toward the best target, or hover when already over it.  The
    target score is D_rem / (1 + moves), so near, full nodes win.
    """

    def __init__(self, margin: float = 0.5) -> None:
        self.margin = margin

    def reset(self, sim, seed: int) -> None:
        world = sim.world
        self._dist_from_node = [world.bfs_distances(c) for c in sim.scenario.node_cells]
        self._to_landing = world.moves_to_landing

    def option(self, sim) -> int:
        x, y = sim.cell
        move = sim.uav.move_cost
        home = int(self._to_landing[y, x])
        if land_now(sim):
            return int(Option.LAND)
        # one more period here (a move away, then one more move back) must leave every step home but
        # the last above E_tsd: E - move - home * move > E_tsd, with a margin of `margin` moves
        threshold = sim.config.reward.return_threshold
        if sim.energy - (home + 1 + self.margin) * move <= threshold:
            return int(Option.HOVER) if home == 0 else step_towards(sim.world, sim.cell, self._to_landing)
        remaining = np.asarray(sim.field.remaining_mb)
        moves = np.array([d[y, x] for d in self._dist_from_node], dtype=float)
        score = np.where(moves >= 0, remaining / (1.0 + moves), -np.inf)
        target = int(np.argmax(score))
        if moves[target] == 0:
            return int(Option.HOVER)
        return step_towards(sim.world, sim.cell, self._dist_from_node[target])

    def split(self, sim) -> np.ndarray:
        return reward_split(sim)


# ---- the policy registry ----------------------------------------------------------------------------
PolicyLoader = Callable[..., Policy]  # loader(model_path, config) or loader(model_path, config, scenario=...)
LEARNED = "hdrl_planner.learning.learned:load"
#: Policies a loader builds from a model file: name -> "module:function" or a loader;
#: :func:`register_policy_loader` adds to it.
_LOADERS: dict[str, str | PolicyLoader] = {"learned": LEARNED, "model": LEARNED, "trained": LEARNED}


def _resolve(entry):
    """The object a ``"module:attribute"`` entry names (imported now); anything else as it is."""
    if not isinstance(entry, str):
        return entry
    module, _, attr = entry.partition(":")
    return getattr(importlib.import_module(module), attr)


def _call_loader(loader: PolicyLoader, model_path: str, config: Config, scenario) -> Policy:
    """``loader(model_path, config)``; a loader with a ``scenario`` parameter also gets the scenario,
    so that it can refuse a model that does not fit it before loading it (``learned`` does)."""
    try:
        takes_scenario = "scenario" in inspect.signature(loader).parameters
    except (TypeError, ValueError):  # pragma: no cover - a builtin without a signature
        takes_scenario = False
    return loader(model_path, config, scenario=scenario) if takes_scenario else loader(model_path, config)


def make_policy(name: str) -> Policy:
    """A new reference policy (:data:`REFERENCE_POLICIES`)."""
    if name not in REFERENCE_POLICIES:
        raise ValueError(f"unknown policy {name!r}; choose one of {', '.join(POLICIES)}")
    return _resolve(REFERENCE_POLICIES[name])()


def register_policy_loader(name: str, loader: str | PolicyLoader) -> None:
    """Make ``load_policy(name, model_path)`` call ``loader(model_path, config)`` (a loader or its
    ``"module:function"``)."""
    _LOADERS[name] = loader


def policy_names() -> list[str]:
    return [*POLICIES, *sorted(_LOADERS)]


def loads_model(name: str) -> bool:
    """Whether ``name`` is built by a loader from a model file (``learned`` and the registered ones)."""
    return name in _LOADERS


def load_policy(name: str, model_path: str = "", config: Config | None = None, scenario=None) -> Policy:
    """The policy called ``name`` (see the module docstring); ConfigError for a bad name or path.
    With ``scenario``, a policy that has ``check_scenario(scenario, config)`` (trained actors) is
    checked against it at once: a model that cannot fly it (another node count, unless it pools
    the nodes; another number of slots per period) fails here, before any mission."""
    config = config or Config()
    policy = _load_policy(name, model_path, config, scenario)
    check = getattr(policy, "check_scenario", None)
    if scenario is not None and check is not None:
        check(scenario, config)
    return policy


def scenario_note(policy: Policy, scenario) -> str | None:
    """A caution about flying ``policy`` on ``scenario`` from a policy that has
    ``node_count_note(num_nodes)`` (trained actors: a node count outside the ones it learned from),
    else None; ``hdrl episode`` prints it, the planner node logs it."""
    note = getattr(policy, "node_count_note", None)
    return note(scenario.num_nodes) if note is not None else None


def _load_policy(name: str, model_path: str, config: Config, scenario) -> Policy:
    if name in REFERENCE_POLICIES:
        if model_path:
            raise ConfigError([f"policy {name}: a reference policy takes no model_path (got {short(model_path)})"])
        return make_policy(name)
    if name in _LOADERS:
        try:
            return _call_loader(_resolve(_LOADERS[name]), model_path, config, scenario)
        except FileNotFoundError as exc:
            raise ConfigError([f"policy {name}: {exc}"]) from None
    if ":" in name:
        module, _, attr = name.partition(":")
        try:
            factory = _resolve(name)
        except (ImportError, AttributeError) as exc:
            raise ConfigError([f"policy {short(name)}: cannot load {module}:{attr}: {str(exc)[:200]}"]) from None
        return _call_loader(factory, model_path, config, scenario)
    raise ConfigError([f"policy {short(name)}: unknown; choose one of {', '.join(policy_names())} "
                       "or give package.module:factory"])
