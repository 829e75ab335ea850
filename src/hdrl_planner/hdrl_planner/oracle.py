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
reachable w and every L cell, with h = h_max, the most hovers that keep every step home above E_tsd
until the UAV is on L (no return penalty, eq. 15); ``latest_departure=False`` also searches h (five
values per (w, L*), then every h for the best pair).

Acting (any state, so it can label states a learner visits): with E_arr the plan's energy on
arrival at L*, the UAV heads home as soon as E - moves(cell, L*) * c_move <= E_arr, else it flies to
w (hovering there); on L* it hovers until E <= 1 (one hover would crash, MODEL.md 6), then lands.
Moves follow shortest flyable paths (never a collision).  Before it flies, the plan is checked
against greedy and the reach rule in a twin of the episode with the mean channel
(:meth:`OraclePolicy.choose_by_rollout`): one waypoint cannot express a tour, so where a reference
does better the oracle flies that one instead.  Bandwidth: the reward-aware split of the
current slot (perfect CSI, as eq. 4 assumes; under the CSI-error variant it sees what the simulator
gives the allocator).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from iot_field.bandwidth import band_to_send_hz, full_band_capacity_mb, mean_link_w
from iot_field.channel import ChannelModel
from uav_sim.flight import MOVES, Option
from hdrl_interfaces.config import AgentConfig
from hdrl_interfaces.world import Cell, GridMap

from .policies import land_now, open_moves, reward_split, step_towards

_NUM_H = 5  # h values per (w, L*) in the coarse search
#: Reference policies the oracle's plan is checked against in the expected world (OraclePolicy.choose_by_rollout).
ALTERNATIVES = ("greedy", "reach")
#: An alternative replaces the plan only when it beats it by more than this reward in the expected world.
ROLLOUT_MARGIN = 1.0
POTENTIAL_HORIZON_SLOTS = 16.0  # T of the collection potential (the default of agent.potential_horizons_slots)


@dataclass(frozen=True)
class OraclePlan:
    waypoint: Cell  # w
    landing: Cell  # L*
    hover_periods: int  # h
    arrival_energy: float  # E_arr: energy on reaching L*
    expected_reward: float  # the fluid model's score of this plan
    expected_collected_mb: float


def paths(world: GridMap, sources: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Cells entered along the :func:`step_towards` paths from ``sources`` to ``targets`` (flat
    indices y * Y + x, [K] each), all at once: ``[K, longest path]``, padded with the target."""
    size = world.size
    dist = world.all_moves.reshape(size * size, size * size)  # [target, cell]
    flyable = ~world.no_fly.reshape(-1)
    cur = np.asarray(sources, dtype=np.int64).copy()
    tgt = np.asarray(targets, dtype=np.int64)
    steps = int(dist[tgt, cur].max(initial=0))
    out = np.empty((cur.size, steps), dtype=np.int64)
    moves = list(MOVES.values())
    for t in range(steps):
        cy, cx = np.divmod(cur, size)
        here = dist[tgt, cur]
        nxt = cur.copy()
        chosen = np.zeros(cur.size, dtype=bool)
        for dx, dy in moves:  # N, E, S, W: the first that lowers the distance wins (as step_towards)
            nx, ny = cx + dx, cy + dy
            inside = (nx >= 0) & (nx < size) & (ny >= 0) & (ny < size)
            nb = np.where(inside, ny * size + nx, 0)
            nd = np.where(inside, dist[tgt, nb], -1)
            take = ~chosen & inside & flyable[nb] & (nd >= 0) & (nd < here)
            nxt = np.where(take, nb, nxt)
            chosen |= take
        cur = nxt
        out[:, t] = cur
    return out


def fluid_rollout(positions: np.ndarray, capacity_mb: np.ndarray, initial_mb: np.ndarray, slots: int,
                  growth_mb: float, storage_mb: float, collection_factor: float,
                  loss_penalty: float) -> tuple[np.ndarray, np.ndarray]:
    """Score K plans at once with the expected fluid model (see the module docstring).

    ``positions`` [K, N] cell indices per collecting period (-1 after a plan ends), ``capacity_mb``
    [cells, I] per slot with the whole band.  Returns (score [K], collected Mb [K]).
    """
    k, n_max = positions.shape
    n = initial_mb.size
    # per cell, the nodes fastest first and their per-period capacity in that order (cells never change)
    order_by_cell = np.argsort(-capacity_mb, axis=1, kind="stable")
    q_sorted_by_cell = np.take_along_axis(capacity_mb, order_by_cell, axis=1) * slots
    rows = np.arange(k)[:, None]
    d = np.broadcast_to(initial_mb, (k, n)).astype(float)
    collected = np.zeros(k)
    penalty_slots = np.zeros(k)
    for t in range(n_max):
        pos = positions[:, t]
        active = pos >= 0
        if not active.any():
            break
        cell = np.where(active, pos, 0)
        order = order_by_cell[cell]
        qs = q_sorted_by_cell[cell]
        ds = d[rows, order]
        with np.errstate(divide="ignore", invalid="ignore"):
            need = np.where(qs > 0, ds / qs, 1e9)  # share of the period that empties the node (finite)
        before = np.cumsum(need, axis=1) - need
        share = np.clip(1.0 - before, 0.0, None)
        got = np.zeros((k, n))
        got[rows, order] = np.minimum(ds, share * qs)
        got[~active] = 0.0
        collected += got.sum(axis=1)
        grown = d - got + slots * growth_mb
        d = np.where(active[:, None], np.minimum(grown, storage_mb), d)
        penalty_slots += np.where(active, (grown >= storage_mb).sum(axis=1) * slots, 0)
    return collection_factor * collected + loss_penalty * penalty_slots, collected


class ExpectedChannel:
    """What the planner knows of the channel in one episode: the expected full-band capacity
    q_i(c) of every node from every cell (mean path loss, the episode's jammer draw), ``[cells, I]``.
    Rebuilt when the map, the nodes or the jammer draw change."""

    def __init__(self, horizons_slots: tuple[float, ...] | None = None, normalised: bool | None = None) -> None:
        """``horizons_slots`` and ``normalised``: the horizons T of :meth:`potential` and whether it is
        divided by its largest value; None (the rules) reads ``agent.potential_horizons_slots`` /
        ``agent.potential_normalised`` of the sim's config at each call, a learned planner's inputs
        pass the ones it was trained with."""
        self._world_key = None
        self._draw_key = None
        self._memo: dict[str, tuple] = {}
        self.capacity_mb: np.ndarray | None = None
        self.horizons_slots = None if horizons_slots is None else tuple(float(t) for t in horizons_slots)
        self.normalised = None if normalised is None else bool(normalised)

    def update(self, sim) -> np.ndarray:
        key = (sim.world.rows, tuple(sim.scenario.node_cells), tuple(sim.scenario.jammer_cells))
        if key != self._world_key:
            self._world_key, self._draw_key = key, None
            self.channel = ChannelModel(sim.world, list(sim.scenario.node_cells), list(sim.scenario.jammer_cells),
                                        sim.config.uav.altitude_m, sim.config.channel)
        jam = sim.jammers
        power, beam = np.asarray(jam.power_w, dtype=float), np.asarray(jam.beamwidth_rad, dtype=float)
        draw = (power.tobytes(), beam.tobytes())
        if draw != self._draw_key:
            self._draw_key = draw
            self._memo.clear()
            self.channel.set_jammers(power, beam)
            self.signal_w, self.interference_w = mean_link_w(self.channel)
            self.capacity_mb = full_band_capacity_mb(self.signal_w, self.interference_w, self.channel.params,
                                                     sim.config.slot_s)
        return self.capacity_mb

    def remembered(self, sim, what: str, key: tuple, compute: Callable[[], np.ndarray]) -> np.ndarray:
        """A copy of ``compute()``, or of its result from the last call with the same ``what`` and
        ``key`` under the same knowledge (map, nodes, jammer draw, horizons): one entry per ``what``.
        ``key`` must hold everything else the result depends on.  The learned planner's inputs and the
        training expert share one instance, so the period's field terms are computed once for both
        (:func:`field_gains`)."""
        self.update(sim)
        full = (self._world_key, self._draw_key, self.horizons(sim), self.is_normalised(sim), key)
        entry = self._memo.get(what)
        if entry is None or entry[0] != full:
            entry = (full, np.asarray(compute()))
            self._memo[what] = entry
        return entry[1].copy()

    def horizons(self, sim) -> tuple[float, ...]:
        """The horizons T of :meth:`potential` for ``sim``: this instance's, or (a rule) its config's."""
        if self.horizons_slots is not None:
            return self.horizons_slots
        config = getattr(sim, "config", None)
        return tuple(config.agent.potential_horizons_slots) if config is not None else (POTENTIAL_HORIZON_SLOTS,)

    def is_normalised(self, sim) -> bool:
        """Whether :meth:`potential` is divided by its largest value: this instance's, or (a rule) its config's."""
        if self.normalised is not None:
            return self.normalised
        config = getattr(sim, "config", None)
        return bool(config.agent.potential_normalised) if config is not None else False

    def potential(self, sim, remaining_mb: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """:meth:`raw_potential`, or with ``agent.potential_normalised`` the same divided by its
        largest value over the flyable cells, max(P) (at least 1e-9), so that it lies in [0, 1]
        whatever the scale of the data.  Where every node holds much more than a cell can empty in T
        slots the raw potential is small everywhere (0.11 to 0.22 on generator layout 559005), and a
        fixed cost per move then outweighs any target; divided by its maximum, the best cell is
        worth 1 on every layout."""
        raw = self.raw_potential(sim, remaining_mb, cells)
        if not self.is_normalised(sim):
            return raw
        rem = np.asarray(remaining_mb, dtype=float)
        flyable = np.nonzero(~sim.world.no_fly.reshape(-1))[0]
        top = self.remembered(sim, "potential_max", (rem.tobytes(),),
                              lambda: np.asarray(self.raw_potential(sim, rem, flyable).max()))
        return raw / max(float(top), 1e-9)

    def raw_potential(self, sim, remaining_mb: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """Collection potential of UAV cells (flat indices): how well each cell drains the backlog,

            P(c) = mean over T in H of  sum_i w_i min(log(1 + q_i(c) T / max(D_i, 1 Mb)), log 2),

        w_i the node's share of the remaining data, H the horizons ``agent.potential_horizons_slots``
        (default one, T = :data:`POTENTIAL_HORIZON_SLOTS`): a node counts fully once the cell could
        empty it in T slots with the whole band.  A short horizon asks the UAV to come close to a
        node, a long one is content with a cell that serves several from afar.  (Of the forms tried,
        on 17 layouts x 2 seeds, T = 16 let the climb rule reach 99.6% of the oracle on average:
        log(1 + q) 99.1%, min(D, q T) 99.5%.)"""
        horizons = self.horizons(sim)
        rem = np.asarray(remaining_mb, dtype=float)
        weight = rem / max(float(rem.sum()), 1e-9)
        q = self.update(sim)[cells]
        total = 0.0
        for t in horizons:
            total = total + np.minimum(np.log1p(q * t / np.maximum(rem, 1.0)), np.log(2.0)) @ weight
        return total / len(horizons)


def return_due(sim) -> bool:
    """One more hover here would leave the way home (fewest moves to L) touching E_tsd before L."""
    x, y = sim.cell
    k = float(sim.world.moves_to_landing[y, x])
    return sim.energy - 1.0 - max(k - 1.0, 0.0) * sim.uav.move_cost <= sim.config.reward.return_threshold


#: The reach rule (``--policy reach``, the default preset's upper expert): look this many moves ahead ...
REACH_RADIUS_MOVES = 4
#: ... and charge each move this much collection potential (so a nearer cell wins a near tie).
REACH_MOVE_COST = 0.003
#: Below this gain in collection potential a move is not worth it (the climb rule's hover margin).
POTENTIAL_MARGIN = 1e-3


def reach_gains(sim, knowledge: ExpectedChannel, radius_moves: int, move_cost: float) -> np.ndarray:
    """Per move N/E/S/W (:data:`MOVES` order): the best gain in collection potential the UAV can reach
    within ``radius_moves`` moves with this move first, ``[4]``, -inf for a blocked move,

        g_m = max_t [P(t) - move_cost * d(c, t)] - P(c)   over cells t with 1 <= d(c, t) <= radius
                                                          and d(n_m, t) = d(c, t) - 1,

    P the collection potential (:meth:`ExpectedChannel.potential`), c the UAV's cell, n_m the cell
    move m enters, d the fewest moves over flyable cells.  Radius 1 and cost 0 give the one-step
    change P(n_m) - P(c) of the climb rule.  Only what the planner's inputs hold is used (map,
    remaining data, the mean channel of the episode's jammer draw)."""
    world = sim.world
    size = world.size
    x, y = sim.cell
    here = y * size + x
    dist = world.all_moves  # [source, y, x]
    d_here = dist[here].reshape(-1)
    ball = np.nonzero((d_here >= 1) & (d_here <= radius_moves))[0]
    pot = knowledge.potential(sim, sim.field.remaining_mb, np.concatenate(([here], ball)))
    score = pot[1:] - move_cost * d_here[ball]
    gains = np.full(len(MOVES), -np.inf)
    for j, (nx, ny) in open_moves(world, sim.cell):
        ahead = dist[ny * size + nx].reshape(-1)[ball] == d_here[ball] - 1  # t is on a shortest path via n_m
        gains[j] = float(score[ahead].max()) - float(pot[0])
    return gains


#: The field rule's charge per move by default, in collection potential (``--policy field``,
#: ``agent.field_move_cost``): a target t is worth P(t) - cost * d(c, t) from cell c.  It must exceed
#: :data:`POTENTIAL_MARGIN`, the gain a move needs (a step toward the best target gains exactly this
#: much).  Chosen on the 20 design layouts 556000 + k (5 episodes each, the raw potential): costs
#: 0.002, 0.003, 0.006, 0.01, 0.02 scored 1051.5, 1053.3, 1059.1, 1059.8, 1059.3 on average and were
#: below greedy on 1, 1, 1, 0, 1 of them (climb 1046.6 and 3, reach 1060.1 and 0, greedy 993.6).
FIELD_MOVE_COST = AgentConfig.field_move_cost


def field_potential(sim, knowledge: ExpectedChannel, move_cost: float, cells: np.ndarray) -> np.ndarray:
    """The distance-discounted collection potential of UAV cells (flat indices),

        P_s(c) = max_t [P(t) - move_cost * d(c, t)]   over every cell t reachable from c,

    P the collection potential (:meth:`ExpectedChannel.potential`), d the fewest moves over flyable
    cells.  P_s is move_cost-Lipschitz in moves: a step toward the best target raises it by exactly
    ``move_cost`` and the step back lowers it by as much, unless another target is as good."""
    world = sim.world
    size = world.size
    dist = world.all_moves.reshape(size * size, size * size)[cells]  # [cell, target]
    flyable = np.nonzero(~world.no_fly.reshape(-1))[0]
    pot = knowledge.potential(sim, sim.field.remaining_mb, flyable)
    d = dist[:, flyable].astype(float)
    value = np.where(d >= 0, pot[None, :] - move_cost * d, -np.inf)
    return value.max(axis=1)


def drains_everything(sim, knowledge: ExpectedChannel, check: str = "full_band") -> bool:
    """Whether hovering at the UAV's cell until the way home is due empties every node under the mean
    channel of the episode's jammer draw (a sufficient fluid condition; ``agent.field_stay``).

    From cell c, k moves from L at c per move, the UAV can hover about H = E - k c - E_tsd more
    periods (1 per hover) before its way home touches E_tsd, i.e. T = H M slots.  By then node i has
    D_i + d_inc T Mb to send, r_i = (D_i + d_inc T) / T Mb per slot.  ``check``
    (``agent.field_stay_check``) is how the band is shared over those T slots:

    * ``full_band``: each node in turn with the whole band B, q_i(c) Mb per slot
      (:meth:`ExpectedChannel.update`), for r_i T / q_i slots.  All nodes fit when
          sum_i (D_i + d_inc T) / q_i(c) <= T.
    * ``band_split``: each node its own fixed share b_i of the band in every slot, the smallest with
      q_i(b_i) >= r_i (eqs. 4, 5; :func:`iot_field.bandwidth.band_to_send_hz`).  All nodes fit when
          sum_i b_i <= B.
      A share lambda of the band sends at least lambda q_i (less band, less noise), so whatever
      ``full_band`` passes this passes too, and more: on generator layout 561003 the full-band test
      fails at the cell where the oracle hovers 45 periods and empties every node (203 against 172
      slots), and the field rule toured on and scored below greedy (1180.3 against 1185.3; with
      ``band_split`` 1188.6; 5 episodes each).

    Where link capacity exceeds data growth, several cells pass and any of them collects all there
    is: moving on only spends energy (on generator layout 559017 the field rule wandered 50 moves and
    scored 94% of the oracle, which hovers at one node all mission).  False when T <= 0 or some node
    is out of reach (q_i = 0)."""
    x, y = sim.cell
    cell = y * sim.world.size + x
    q = knowledge.update(sim)[cell]
    cfg = sim.config
    home = float(sim.world.moves_to_landing[y, x])
    slots = (sim.energy - home * sim.uav.move_cost - cfg.reward.return_threshold) * sim.slots_per_period
    if slots <= 0.0 or np.any(q <= 0.0):
        return False
    backlog_mb = np.asarray(sim.field.remaining_mb, dtype=float) + cfg.field.growth_mb * slots
    if check == "full_band":
        return float((backlog_mb / q).sum()) <= slots
    if check != "band_split":
        raise ValueError(f"unknown stay check {check!r}")
    params = knowledge.channel.params
    band = band_to_send_hz(knowledge.signal_w[cell], knowledge.interference_w[cell], backlog_mb / slots,
                           params.bandwidth_hz, params.noise_psd_w_per_hz, 1.0, cfg.slot_s)
    return float(band.sum()) <= params.bandwidth_hz


def field_gains(sim, knowledge: ExpectedChannel, move_cost: float, step_weight: float = 0.0,
                step_cap: float = 0.0) -> np.ndarray:
    """Per move N/E/S/W (:data:`MOVES` order): the terms of the field rule, -inf for a blocked move,

        g_m = P_s(n_m) - P_s(c) + clip(step_weight * (P(n_m) - P(c)), -a, a),   a = step_cap * move_cost,

    P_s of :func:`field_potential` (so the first part lies in [-move_cost, move_cost]), P the
    collection potential, n_m the cell move m enters (``agent.field_step_weight``, 0 by default;
    ``agent.field_step_cap``, 0 = no clip).  The second part separates moves the first part ties
    (several shortest paths to the best target): of those, the one whose next cell collects more.
    It reads only what the planner's inputs hold, so an actor that scores every move with the same
    weights can learn the choice, where the first-in-N/E/S/W order of a tie it cannot.  Unclipped
    it can outweigh the first part: on generator layout 559005 it held the rule 54 periods on a
    local hill next to take-off.  Clipped below move_cost / 2 it reorders only moves whose first
    parts differ by less than move_cost, and a step toward the best target keeps a gain above
    move_cost / 2.

    Remembered in ``knowledge`` (:meth:`ExpectedChannel.remembered`) for the UAV's cell and remaining
    data: in training the inputs and the field expert ask for the same period's gains."""
    key = (tuple(sim.cell), np.asarray(sim.field.remaining_mb, dtype=float).tobytes(), float(move_cost),
           float(step_weight), float(step_cap))
    return knowledge.remembered(sim, "field_gains", key,
                                lambda: _field_gains(sim, knowledge, move_cost, step_weight, step_cap))


def _field_gains(sim, knowledge: ExpectedChannel, move_cost: float, step_weight: float,
                 step_cap: float) -> np.ndarray:
    size = sim.world.size
    x, y = sim.cell
    moves = open_moves(sim.world, sim.cell)
    cells = np.array([y * size + x] + [ny * size + nx for _, (nx, ny) in moves])
    value = field_potential(sim, knowledge, move_cost, cells)
    gains = np.full(len(MOVES), -np.inf)
    gains[[j for j, _ in moves]] = value[1:] - value[0]
    if step_weight:
        pot = knowledge.potential(sim, sim.field.remaining_mb, cells)
        step = step_weight * (pot[1:] - pot[0])
        if step_cap:
            step = np.clip(step, -step_cap * move_cost, step_cap * move_cost)
        gains[[j for j, _ in moves]] += step
    return gains


class ClimbPolicy:
    """Climb the collection potential, come home on time: a local rule that uses only what the
    learned planner's inputs show (the training expert of the default preset's upper level).

    Each period: on an L cell with E <= 1, land; once :func:`return_due`, step along a shortest path to
    the nearest L cell (hover on it); otherwise take the move with the largest :func:`reach_gains`
    if it exceeds :data:`POTENTIAL_MARGIN` (the first in N/E/S/W order on a tie), else hover.
    Reward-aware split per slot.  The field rule reads ``agent.field_move_cost``,
    ``agent.field_step_weight`` and ``agent.field_step_cap`` (its gains),
    ``agent.field_return`` (``first`` steps home along the first shortest move in N/E/S/W order,
    ``best`` along the shortest move with the largest field gain) and ``agent.field_stay`` (hover,
    before the return is due, wherever :func:`drains_everything` under ``agent.field_stay_check``) of the sim's config.

    ``radius_moves=1, move_cost=0`` (``--policy climb``): move to the neighbour with the highest
    potential.  It stops on a local maximum: on hand-written layout C it hovers 53 periods next to a
    jammer in 2 of 5 episodes and scores below greedy.  ``radius_moves=4, move_cost=0.003``
    (:func:`reach_policy`, ``--policy reach``) heads for the best cell within 4 moves instead; over the
    3 scenarios and the 16 unseen layouts and 20 more generator layouts it scored at least greedy on
    all but one (measured in ``docs/LEARNER.md``), where the one-step rule lost to greedy on five."""

    def __init__(self, radius_moves: int = 1, move_cost: float = 0.0, field: bool = False) -> None:
        """``field``: climb :func:`field_potential` one step (:func:`field_gains`; radius and move cost
        unused: the field rule charges ``agent.field_move_cost`` of the sim's config per move).
        :attr:`knowledge` has the horizons of the config the rule flies under; the Trainer replaces
        it with its inputs' (the same horizons) so that both compute a period's field once."""
        self.knowledge = ExpectedChannel()
        self.radius_moves = radius_moves
        self.move_cost = move_cost
        self.field = field

    def reset(self, sim, seed: int) -> None:
        self.knowledge.update(sim)

    def _field_gains(self, sim) -> np.ndarray:
        """The field rule's per-move gains under the sim's config (its move cost, step weight and cap)."""
        agent = sim.config.agent
        return field_gains(sim, self.knowledge, agent.field_move_cost, agent.field_step_weight, agent.field_step_cap)

    def option(self, sim) -> int:
        world = sim.world
        x, y = sim.cell
        if land_now(sim):
            return int(Option.LAND)
        agent = sim.config.agent
        if return_due(sim):
            home = world.moves_to_landing[y, x]
            if home == 0:
                return int(Option.HOVER)
            if not (self.field and agent.field_return == "best"):
                return step_towards(world, sim.cell, world.moves_to_landing)
            # field_return "best": of the moves one closer to L, the one with the largest field gain
            gains = self._field_gains(sim)
            closer = np.full(len(MOVES), -np.inf)
            for j, (nx, ny) in open_moves(world, sim.cell):
                if world.moves_to_landing[ny, nx] == home - 1:
                    closer[j] = gains[j]
            return list(MOVES)[int(np.argmax(closer))].value
        if self.field and agent.field_stay and drains_everything(sim, self.knowledge, agent.field_stay_check):
            return int(Option.HOVER)
        gains = (self._field_gains(sim) if self.field
                 else reach_gains(sim, self.knowledge, self.radius_moves, self.move_cost))
        best = int(np.argmax(gains))
        return list(MOVES)[best].value if gains[best] > POTENTIAL_MARGIN else int(Option.HOVER)

    def split(self, sim) -> np.ndarray:
        return reward_split(sim)


def reach_policy() -> ClimbPolicy:
    """The reach rule: :class:`ClimbPolicy` looking :data:`REACH_RADIUS_MOVES` moves ahead."""
    return ClimbPolicy(REACH_RADIUS_MOVES, REACH_MOVE_COST)


def field_policy() -> ClimbPolicy:
    """The field rule: :class:`ClimbPolicy` on the distance-discounted potential (:func:`field_gains`)."""
    return ClimbPolicy(field=True)


class OraclePolicy:
    """Waypoint-and-return planner with full knowledge of map, models and jammer draw."""

    def __init__(self, num_h: int = _NUM_H, latest_departure: bool = True,
                 alternatives: tuple[str, ...] = ALTERNATIVES) -> None:
        """``latest_departure`` (default): stay at w as long as the return allows (h = h_max), so the
        UAV heads home at the same energy margin on every layout (E > E_tsd until L).  It scored at
        least as well as searching h with the fluid model on 30 episodes over 15 layouts (the fluid
        model is a lower bound and misjudges some), and its go-home rule is a function of what a
        learner observes, so it is also the training expert.  False: search h as well.

        ``alternatives``: reference policies (:data:`ALTERNATIVES`) the plan is checked against at
        :meth:`reset` by :meth:`choose_by_rollout`; () plans alone."""
        self.num_h = num_h
        self.latest_departure = latest_departure
        self.alternatives = tuple(alternatives)
        self.knowledge = ExpectedChannel()
        self.delegate = None

    # ---- planning -----------------------------------------------------------------------------
    def reset(self, sim, seed: int) -> None:
        self.plan = self.make_plan(sim)
        moves = sim.world.all_moves
        size = sim.world.size
        self._to_landing = moves[self.plan.landing[1] * size + self.plan.landing[0]]
        self._to_waypoint = moves[self.plan.waypoint[1] * size + self.plan.waypoint[0]]
        self.delegate = self.choose_by_rollout(sim, seed) if self.alternatives else None

    def choose_by_rollout(self, sim, seed: int):
        """The one-waypoint plan, or a reference policy that does better in the expected world.

        A single hover waypoint cannot express a tour, and on some layouts greedy's tour of the nodes
        or the reach rule's walk beats every single-waypoint plan (2 of 20 held-out generator layouts
        before this check).  So each candidate (this plan, then :attr:`alternatives`) flies one whole
        episode in a twin of the mission that holds exactly what the oracle knows: the map, the
        models and this episode's jammer draw, with the shadowing variances set to 0 (the mean
        channel the plans are scored with; future shadowing samples stay unknown).  The best
        reward wins if it beats the plan by more than :data:`ROLLOUT_MARGIN` (else the plan: on
        scenario 1 the reach rule ties the plan in the twin but scores less in some real draws).  Returns the winning reference policy, reset on ``sim``,
        or None for the plan."""
        from dataclasses import replace

        from .mission import MissionSim
        from .policies import make_policy
        from .runner import run_episode

        cfg = sim.config
        expected = replace(cfg, channel=replace(cfg.channel, shadowing_var_los_db2=0.0, shadowing_var_nlos_db2=0.0))
        twin = MissionSim(sim.scenario, expected)
        twin.reset(seed)
        same_draw = (np.array_equal(twin.jammers.power_w, sim.jammers.power_w)
                     and np.array_equal(twin.jammers.beamwidth_rad, sim.jammers.beamwidth_rad)
                     and tuple(twin.cell) == tuple(sim.cell))
        if not same_draw:  # not at the start of the episode `seed`: keep the plan
            return None
        scores = {"plan": run_episode(twin, OraclePolicy(self.num_h, self.latest_departure, ()), seed)["reward"]}
        for name in self.alternatives:
            scores[name] = run_episode(twin, make_policy(name), seed)["reward"]
        best = max(scores, key=scores.get)
        self.rollout_rewards = scores
        if best == "plan" or scores[best] <= scores["plan"] + ROLLOUT_MARGIN:
            return None
        policy = make_policy(best)
        policy.reset(sim, seed)
        return policy

    def make_plan(self, sim) -> OraclePlan:
        world = sim.world
        self.capacity_mb = self.knowledge.update(sim)
        size = world.size
        dist = world.all_moves.reshape(size * size, size * size)
        start = sim.cell[1] * size + sim.cell[0]
        waypoints = np.nonzero(dist[start] >= 0)[0]
        landings = np.array([c[1] * size + c[0] for c in world.landing_cells if dist[start, c[1] * size + c[0]] >= 0])
        # every (w, L*) pair: the path out, the path home, and the longest hover at w that keeps E > E_tsd home
        w_pair = np.repeat(waypoints, landings.size)
        l_pair = np.tile(landings, waypoints.size)
        path_out = paths(world, np.full(waypoints.size, start), waypoints)  # [W, .]
        path_home = paths(world, w_pair, l_pair)  # [W * L, .]
        row_out = np.repeat(np.arange(waypoints.size), landings.size)
        hm = self._h_max(sim, dist[start, w_pair], dist[l_pair, w_pair])
        grid = np.ones(1) if self.latest_departure else np.linspace(0.0, 1.0, self.num_h)
        h = np.rint(hm[:, None] * grid[None, :]).astype(np.int64).reshape(-1)  # coarse: num_h values
        pair = np.repeat(np.arange(w_pair.size), grid.size)
        score, _ = self._score(sim, start, w_pair[pair], l_pair[pair], h, path_out[row_out[pair]], path_home[pair])
        best = pair[int(np.argmax(score))]
        h = hm[best:best + 1] if self.latest_departure else np.arange(hm[best] + 1)  # refine: every h for (w, L*)
        one = np.full(h.size, best)
        score, collected = self._score(sim, start, w_pair[one], l_pair[one], h, path_out[row_out[one]],
                                       path_home[one])
        k = int(np.argmax(score))
        e_arr = self._energies(sim, dist[start, w_pair[best]], h[k], dist[l_pair[best], w_pair[best]])[1]
        w, lstar = int(w_pair[best]), int(l_pair[best])
        return OraclePlan((w % size, w // size), (lstar % size, lstar // size), int(h[k]), float(e_arr),
                          float(score[k]), float(collected[k]))

    @staticmethod
    def _energies(sim, d_out, h, d_home):
        """(energy when leaving w, energy on reaching L*) for d_out moves, h hovers, d_home moves."""
        c = sim.uav.move_cost
        e_dep = sim.config.uav.energy_max - d_out * c - h
        return e_dep, e_dep - d_home * c

    @staticmethod
    def _h_max(sim, d_out, d_home) -> np.ndarray:
        """Hovers at w that keep every step home but the last above E_tsd (no return penalty, eq. 15)."""
        c = sim.uav.move_cost
        e_w = sim.config.uav.energy_max - d_out * c
        limit = np.where(d_home > 0, e_w - np.maximum(d_home - 1, 0) * c - sim.config.reward.return_threshold,
                         e_w - 1.0)
        return np.maximum(np.ceil(limit).astype(np.int64) - 1, 0)

    def _score(self, sim, start, w, lstar, h, path_out, path_home) -> tuple[np.ndarray, np.ndarray]:
        """Fluid-model score of the plans (w, L*, h) given their paths ([K, .] cells, padded)."""
        size = sim.world.size
        dist = sim.world.all_moves.reshape(size * size, size * size)
        d_out, d_home = dist[start, w], dist[lstar, w]
        _, e_arr = self._energies(sim, d_out, h, d_home)
        hover_l = np.maximum(np.ceil(e_arr).astype(np.int64) - 1, 0)  # hovers on L* that leave E > 0
        t1, t2, t3 = d_out, d_out + h, d_out + h + d_home
        total = t3 + hover_l
        t = np.arange(int(total.max()))[None, :]
        out_cell = np.take_along_axis(path_out, np.clip(t, 0, max(path_out.shape[1] - 1, 0)), axis=1) \
            if path_out.shape[1] else np.zeros_like(t)
        home_i = np.clip(t - t2[:, None], 0, max(path_home.shape[1] - 1, 0))
        home_cell = np.take_along_axis(path_home, home_i, axis=1) if path_home.shape[1] else np.zeros_like(t)
        positions = np.where(t < t1[:, None], out_cell,
                             np.where(t < t2[:, None], w[:, None],
                                      np.where(t < t3[:, None], home_cell,
                                               np.where(t < total[:, None], lstar[:, None], -1))))
        cfg = sim.config
        return fluid_rollout(positions, self.capacity_mb, np.asarray(sim.field.remaining_mb, dtype=float),
                             cfg.episode.slots_per_period, cfg.field.growth_mb, cfg.field.storage_mb,
                             cfg.reward.collection_factor, cfg.reward.loss_penalty)

    # ---- acting -------------------------------------------------------------------------------
    def option(self, sim) -> int:
        if self.delegate is not None:
            return self.delegate.option(sim)
        cell, energy = sim.cell, sim.energy
        world = sim.world
        x, y = cell
        if land_now(sim):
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
        return reward_split(sim) if self.delegate is None else self.delegate.split(sim)
