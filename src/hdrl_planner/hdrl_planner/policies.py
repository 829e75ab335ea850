"""Reference policies: hover-only, random, the greedy heuristic and the oracle planner.

A policy picks an option once per flight period (:meth:`Policy.option`) and a bandwidth split in Hz
once per slot (:meth:`Policy.split`).  Both see the :class:`MissionSim` (or a ROS-side view with
the same attributes: ``world``, ``cell``, ``energy``, ``field.remaining_mb``, ``slot_channel``,
``uav.move_cost`` ...), i.e. perfect CSI as the paper's eq. (4) assumes.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from iot_field.bandwidth import optimal_split
from iot_field.channel import rate_bps
from uav_sim.flight import MOVES, Option
from hdrl_interfaces.world import Cell, GridMap

POLICIES = ("hover", "random", "greedy", "climb", "reach", "oracle")


class Policy(Protocol):
    def reset(self, sim, seed: int) -> None: ...
    def option(self, sim) -> int: ...
    def split(self, sim) -> np.ndarray: ...


def step_towards(world: GridMap, cell: Cell, dist_map: np.ndarray) -> int:
    """The first move (N, E, S, W order) that lowers the BFS distance ``dist_map``; hover if none."""
    x, y = cell
    here = dist_map[y, x]
    for opt, (dx, dy) in MOVES.items():
        nx, ny = x + dx, y + dy
        if world.inside((nx, ny)) and not world.no_fly[ny, nx] and 0 <= dist_map[ny, nx] < here:
            return int(opt)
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


def reward_split(sim) -> np.ndarray:
    """The per-slot reward-aware split: the optimal split, except that it pays for keeping a node
    below D_max when the -1 per node at the storage cap (eq. 12) outweighs the data given up."""
    from iot_field.reward_split import reward_aware_split

    ch = sim.slot_channel
    cfg = sim.config
    return reward_aware_split(ch.signal_w, ch.interference_w, sim.field.remaining_mb, sim.bandwidth_hz,
                              cfg.channel.noise_psd_w_per_hz, ch.noise_factor, cfg.slot_s,
                              growth_mb=cfg.field.growth_mb, storage_mb=cfg.field.storage_mb,
                              threshold_mb=cfg.field.threshold_mb,
                              collection_factor=cfg.reward.collection_factor,
                              loss_penalty=cfg.reward.loss_penalty)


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


def make_policy(name: str) -> Policy:
    if name == "hover":
        return HoverPolicy()
    if name == "random":
        return RandomPolicy()
    if name == "greedy":
        return GreedyPolicy()
    if name == "oracle":
        from .oracle import OraclePolicy

        return OraclePolicy()
    if name == "climb":
        from .oracle import ClimbPolicy

        return ClimbPolicy()
    if name == "reach":
        from .oracle import reach_policy

        return reach_policy()
    raise ValueError(f"unknown policy {name!r}; choose one of {', '.join(POLICIES)}")
