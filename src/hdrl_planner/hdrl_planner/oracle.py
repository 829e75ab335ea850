"""The oracle planner: the upper reference of every results table.

It knows what the simulator knows except the future: the map, the channel and energy models and the
episode's jammer draw (powers and beamwidths), but not the shadowing samples of future slots.

Plan (once per episode, at :meth:`OraclePolicy.reset`).  A plan is a hover waypoint w, a landing
cell L* and the number h of periods spent hovering at w:

    start --(shortest path)--> w, hover h periods, --(shortest path)--> L*, hover on L* until one
    more hover would empty the battery, land.

Every collecting period is a move or a hover, so a plan's reward is decided by where the UAV spends
its periods.  Plans are scored with an *expected fluid model* of the data (period by period, M slots
at once): node i can deliver q_i(c) Mb per slot with the whole band at cell c under the mean path
loss (eqs. 1-5 without shadowing, the episode's jammer draw), a band share f_i delivers f_i q_i(c)
(a lower bound: the rate is concave in the band), and the best shares serve the highest q first
(fractional knapsack); then data grows by M d_inc and what exceeds D_max is lost (eqs. 8, 12).  The
score is collection_factor * collected + loss_penalty * (nodes at D_max) per slot.  Candidates: every
reachable w, every L cell, and five values of h; the best (w, L*) is then refined over every h.  h is
capped so that every step home keeps E > E_tsd until the UAV is on L (no return penalty, eq. 15).

Acting (any state, so it can label states a learner visits): with E_arr the plan's energy on
arrival at L*, the UAV heads home as soon as E - moves(cell, L*) * c_move <= E_arr, else it flies to
w (hovering there); on L* it hovers until E <= 1 (one hover would crash, MODEL.md 6), then lands.
Moves follow shortest flyable paths (never a collision).  Bandwidth: the reward-aware split of the
current slot (perfect CSI, as eq. 4 assumes; under the CSI-error variant it sees what the simulator
gives the allocator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from iot_field.bandwidth import slot_data_mb
from iot_field.channel import ChannelModel, gain_from_loss_db
from uav_sim.flight import MOVES, Option
from uav_sim.world import Cell, GridMap

_NUM_H = 5  # h values per (w, L*) in the coarse search


@dataclass(frozen=True)
class OraclePlan:
    waypoint: Cell  # w
    landing: Cell  # L*
    hover_periods: int  # h
    arrival_energy: float  # E_arr: energy on reaching L*
    expected_reward: float  # the fluid model's score of this plan
    expected_collected_mb: float


class DistanceCache:
    """BFS move counts from every flyable cell of one map (``[cell index] -> [y, x]``), built lazily."""

    def __init__(self, world: GridMap) -> None:
        self.world = world
        self._maps: dict[Cell, np.ndarray] = {}

    def from_cell(self, cell: Cell) -> np.ndarray:
        d = self._maps.get(cell)
        if d is None:
            d = self.world.bfs_distances(cell)
            self._maps[cell] = d
        return d


def step_towards(world: GridMap, cell: Cell, dist_map: np.ndarray) -> int:
    """The first move (N, E, S, W order) that lowers the BFS distance ``dist_map``; hover if none."""
    x, y = cell
    here = dist_map[y, x]
    for opt, (dx, dy) in MOVES.items():
        nx, ny = x + dx, y + dy
        if world.inside((nx, ny)) and not world.no_fly[ny, nx] and 0 <= dist_map[ny, nx] < here:
            return int(opt)
    return int(Option.HOVER)


def shortest_path(world: GridMap, start: Cell, dist_to_target: np.ndarray) -> list[Cell]:
    """Cells entered along the :func:`step_towards` path from ``start`` (``start`` excluded)."""
    path, cell = [], start
    while dist_to_target[cell[1], cell[0]] > 0:
        dx, dy = MOVES[Option(step_towards(world, cell, dist_to_target))]
        cell = (cell[0] + dx, cell[1] + dy)
        path.append(cell)
    return path


def expected_slot_capacity_mb(channel: ChannelModel, bandwidth_hz: float, noise_psd: float, slot_s: float,
                              tx_power_w: float) -> np.ndarray:
    """q_i(c): Mb node i delivers in one slot with the whole band at UAV cell c, mean channel, [cells, I]."""
    n = channel.num_nodes
    signal = tx_power_w * gain_from_loss_db(channel.mean_loss_db[:, :n])
    interference = channel.mean_interference_w()[:, None]
    return slot_data_mb(np.full_like(signal, bandwidth_hz), signal, interference, noise_psd, 1.0, slot_s)


def fluid_rollout(positions: np.ndarray, capacity_mb: np.ndarray, initial_mb: np.ndarray, slots: int,
                  growth_mb: float, storage_mb: float, collection_factor: float,
                  loss_penalty: float) -> tuple[np.ndarray, np.ndarray]:
    """Score K plans at once with the expected fluid model (see the module docstring).

    ``positions`` [K, N] cell indices per collecting period (-1 after a plan ends), ``capacity_mb``
    [cells, I] per slot with the whole band.  Returns (score [K], collected Mb [K]).
    """
    k, n_max = positions.shape
    d = np.broadcast_to(initial_mb, (k, initial_mb.size)).astype(float)
    collected = np.zeros(k)
    penalty_slots = np.zeros(k)
    for t in range(n_max):
        pos = positions[:, t]
        active = pos >= 0
        if not active.any():
            break
        q = capacity_mb[np.where(active, pos, 0)] * slots  # a period's slots with the whole band
        order = np.argsort(-q, axis=1)
        qs = np.take_along_axis(q, order, axis=1)
        ds = np.take_along_axis(d, order, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            need = np.where(qs > 0, ds / qs, 1e9)  # share of the period that empties the node (finite)
        before = np.cumsum(need, axis=1) - need
        share = np.clip(1.0 - before, 0.0, None)
        got_sorted = np.minimum(ds, share * qs)
        got = np.empty_like(got_sorted)
        np.put_along_axis(got, order, got_sorted, axis=1)
        got[~active] = 0.0
        collected += got.sum(axis=1)
        grown = d - got + slots * growth_mb
        d = np.where(active[:, None], np.minimum(grown, storage_mb), d)
        penalty_slots += np.where(active, (grown >= storage_mb).sum(axis=1) * slots, 0)
    return collection_factor * collected + loss_penalty * penalty_slots, collected


class OraclePolicy:
    """Waypoint-and-return planner with full knowledge of map, models and jammer draw."""

    def __init__(self, num_h: int = _NUM_H) -> None:
        self.num_h = num_h
        self._world_key: tuple | None = None

    # ---- planning -----------------------------------------------------------------------------
    def _prepare_world(self, sim) -> None:
        key = (sim.world.rows, tuple(sim.scenario.node_cells), tuple(sim.scenario.jammer_cells))
        if key == self._world_key:
            return
        self._world_key = key
        self.dist = DistanceCache(sim.world)
        self.channel = ChannelModel(sim.world, list(sim.scenario.node_cells), list(sim.scenario.jammer_cells),
                                    sim.config.uav.altitude_m, sim.config.channel)

    def reset(self, sim, seed: int) -> None:
        self._prepare_world(sim)
        self.plan = self.make_plan(sim)
        self._to_landing = self.dist.from_cell(self.plan.landing)
        self._to_waypoint = self.dist.from_cell(self.plan.waypoint)

    def make_plan(self, sim) -> OraclePlan:
        cfg, world = sim.config, sim.world
        jam = sim.jammers
        self.channel.set_jammers(np.asarray(jam.power_w, dtype=float), np.asarray(jam.beamwidth_rad, dtype=float))
        ch = cfg.channel
        self.capacity_mb = expected_slot_capacity_mb(self.channel, ch.bandwidth_hz, ch.noise_psd_w_per_hz,
                                                     cfg.slot_s, ch.node_tx_power_w)
        c_move = sim.uav.move_cost
        e_max, e_tsd = cfg.uav.energy_max, cfg.reward.return_threshold
        start = sim.cell
        from_start = self.dist.from_cell(start)
        size = world.size
        landings = [c for c in world.landing_cells if from_start[c[1], c[0]] >= 0]
        waypoints = [(int(x), int(y)) for y, x in zip(*np.nonzero(from_start >= 0))]
        plans: list[tuple[Cell, Cell, int, float]] = []
        rows: list[list[int]] = []
        paths_from_start = {w: shortest_path(world, start, self.dist.from_cell(w)) for w in waypoints}

        def add(w: Cell, lstar: Cell, h: int, to_l: list[Cell]) -> None:
            first = paths_from_start[w]
            e_dep = e_max - len(first) * c_move - h
            e_arr = e_dep - len(to_l) * c_move
            hover_l = max(math.ceil(e_arr) - 1, 0)  # hovers on L* that leave E > 0
            cells = first + [w] * h + to_l + [lstar] * hover_l
            plans.append((w, lstar, h, e_arr))
            rows.append([c[1] * size + c[0] for c in cells])

        def h_max(w: Cell, to_l: list[Cell]) -> int:
            e_w = e_max - len(paths_from_start[w]) * c_move
            k = len(to_l)
            # every step home but the last keeps E > E_tsd: e_w - h - (k - 1) c_move > E_tsd
            limit = e_w - max(k - 1, 0) * c_move - e_tsd if k > 0 else e_w - 1.0
            return max(math.ceil(limit) - 1, 0)

        home_paths = {}
        for lstar in landings:
            to_lstar = self.dist.from_cell(lstar)
            for w in waypoints:
                to_l = shortest_path(world, w, to_lstar)
                home_paths[(w, lstar)] = to_l
                hm = h_max(w, to_l)
                for h in sorted({int(round(hm * j / (self.num_h - 1))) for j in range(self.num_h)}):
                    add(w, lstar, h, to_l)
        score, _ = self._score(sim, rows)
        best = int(np.argmax(score))
        w, lstar = plans[best][0], plans[best][1]
        to_l = home_paths[(w, lstar)]
        plans, rows = [], []
        for h in range(h_max(w, to_l) + 1):  # refine: every h for the best (w, L*)
            add(w, lstar, h, to_l)
        score, collected = self._score(sim, rows)
        best = int(np.argmax(score))
        w, lstar, h, e_arr = plans[best]
        return OraclePlan(w, lstar, h, e_arr, float(score[best]), float(collected[best]))

    def _score(self, sim, rows: list[list[int]]) -> tuple[np.ndarray, np.ndarray]:
        n_max = max(len(r) for r in rows)
        positions = np.full((len(rows), n_max), -1, dtype=np.int64)
        for k, r in enumerate(rows):
            positions[k, : len(r)] = r
        cfg = sim.config
        return fluid_rollout(positions, self.capacity_mb, np.asarray(sim.field.remaining_mb, dtype=float),
                             cfg.episode.slots_per_period, cfg.field.growth_mb, cfg.field.storage_mb,
                             cfg.reward.collection_factor, cfg.reward.loss_penalty)

    # ---- acting -------------------------------------------------------------------------------
    def option(self, sim) -> int:
        cell, energy = sim.cell, sim.energy
        world = sim.world
        x, y = cell
        on_landing = world.landing_distance_cells[y, x] == 0.0
        if on_landing and energy <= 1.0:  # one more hover would empty the battery: land now
            return int(Option.LAND)
        k = int(self._to_landing[y, x])
        if energy - k * sim.uav.move_cost <= self.plan.arrival_energy + 1e-9:  # time to head home
            if k == 0:
                return int(Option.HOVER)
            return step_towards(world, cell, self._to_landing)
        if self._to_waypoint[y, x] == 0:
            return int(Option.HOVER)
        return step_towards(world, cell, self._to_waypoint)

    def split(self, sim) -> np.ndarray:
        from .policies import reward_split

        return reward_split(sim)
