"""The attainable reward ceiling of a scenario and config: an upper bound of any policy's reward.

Derivation (MODEL.md 3, 6, 7; eqs. 10-16).  Every reward term except collection is <= 0 under the
default constants (collision, return and loss penalties; the crash penalty), so a policy's reward is
at most ``collection_factor`` times what it collects, plus the crash penalty if it crashes.  What it
collects is bounded by what exists before its last slot:

    collected <= sum_i D_i(0) + I * d_inc * (N * M - 1),

N = the number of flight periods that run slots (collecting periods), M slots each; data grown after
the last slot can never be collected (growth follows collection within a slot, MODEL.md 3).

* Landing.  The UAV must fly at least m* moves (BFS from the start to the nearest L cell) and each
  collecting period costs at least c_min = min(1, move cost) energy (a hover costs 1, a move
  P(v)/P(0) = 1.0583 with Table 2).  After the N-th collecting period the energy must still be
  > 0 (else the episode ends as a crash), and the landing period itself runs no slots and may drain
  the battery to 0.  So E_max - m* c_move - (N - m*) c_min > 0, i.e.

      N_land = m* + ceil((E_max - m* c_move) / c_min) - 1.

* Crash.  Without landing, every period collects until the battery is empty: the first N - 1 periods
  leave E > 0, so N_crash = ceil(E_max / c_min), and the crash costs at least
  max over reachable cells (eps_ld1 d_re + eps_ld2) = eps_ld2 (at an L cell) with eps_ld1 <= 0.

The ceiling is the larger of the two.  Default config, scenario 1: m* = 26, c_move = 1.05834,
E_max - 26 c_move = 62.483, N_land = 26 + 63 - 1 = 88, collected <= 230 + 7 * 0.2 * (4 * 88 - 1)
= 721.4 Mb, ceiling 1.5 * 721.4 = 1082.1 (crash: N = 90, 1.5 * 732.6 - 100 = 998.9).

Configs that make a penalty positive (collision_penalty or loss_penalty > 0) add its largest
possible total (one per period, resp. per node and slot), so the bound stays an upper bound.
It is attainable where link capacity keeps up with data growth (shortest path, hover on L, land).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hdrl_interfaces.energy import move_cost
from hdrl_interfaces.world import Cell

from hdrl_interfaces.config import Config
from hdrl_interfaces.scenario import Scenario


@dataclass(frozen=True)
class Ceiling:
    """The bound and the numbers it is made of."""

    reward: float
    landing_reward: float  # best case of a landed mission
    crash_reward: float  # best case of a crashed mission
    moves_to_landing: int  # m*
    collecting_periods_land: int  # N_land
    collecting_periods_crash: int  # N_crash
    data_bound_land_mb: float

    def as_dict(self) -> dict:
        return asdict(self)


def _data_bound_mb(initial_mb: float, num_nodes: int, growth_mb: float, periods: int, slots: int) -> float:
    return initial_mb + num_nodes * growth_mb * max(periods * slots - 1, 0)


def reward_ceiling(scenario: Scenario, config: Config, start: Cell | None = None) -> Ceiling:
    """The attainable-reward ceiling for ``scenario`` under ``config`` from ``start`` (see the module
    docstring for the derivation); ``start`` defaults to the scenario's start cell."""
    world = scenario.world
    start = start or scenario.start_cell
    c_move = move_cost(config.uav.speed_mps, config.uav.rotorcraft)
    c_min = min(1.0, c_move)
    e_max = config.uav.energy_max
    m = config.episode.slots_per_period
    r = config.reward
    i = scenario.num_nodes
    initial = float(np.sum(scenario.initial_data_mb))
    growth = config.field.growth_mb
    moves = int(world.moves_to_landing[start[1], start[0]])

    def extras(periods: int) -> float:  # positive parts of penalties a strange config may have
        return periods * max(r.collision_penalty, 0.0) + periods * m * i * max(r.loss_penalty, 0.0)

    n_land = moves + math.ceil((e_max - moves * c_move) / c_min) - 1 if moves >= 0 else -1
    if n_land >= moves >= 0:
        data_land = _data_bound_mb(initial, i, growth, n_land, m)
        land = r.collection_factor * data_land + extras(n_land)
    else:  # no landing cell within reach: landing is impossible
        n_land, data_land, land = 0, 0.0, -math.inf
    n_crash = math.ceil(e_max / c_min)
    reachable = world.bfs_distances(start) >= 0
    d_re = world.landing_distance_cells[reachable]
    crash_penalty = float(np.max(r.crash_factor_distance * d_re)) + r.crash_factor_constant
    crash = (r.collection_factor * _data_bound_mb(initial, i, growth, n_crash, m) + crash_penalty
             + extras(n_crash))
    return Ceiling(reward=float(max(land, crash)), landing_reward=float(land), crash_reward=float(crash),
                   moves_to_landing=moves, collecting_periods_land=int(n_land),
                   collecting_periods_crash=int(n_crash), data_bound_land_mb=float(data_land))


def with_ceiling(summary: dict, ceiling: float) -> dict:
    """``summary`` plus ``ceiling`` and ``reward_fraction_of_ceiling`` (the JSON contract)."""
    out = dict(summary)
    out["ceiling"] = float(ceiling)
    out["reward_fraction_of_ceiling"] = float(summary["reward"]) / ceiling if ceiling > 0 else None
    return out
