"""Optional planner inputs beside the frozen CNN features (``agent.upper_inputs`` / ``agent.lower_inputs``).

The paper's state (section 3.1) is the five centred map layers plus the battery; the actors only see
them through frozen random convolutions.  Two things a planner needs are hard to read from those
features: how far the landing zone is in *moves* around no-fly zones (it decides when to head home,
eq. 15), and which output belongs to which IoT node (the lower actor's scores are per node, but the
map is centred on the UAV, so a node's pixel moves with it).  These inputs give them directly.
Everything here is computed from what the observation already holds (map layers, node cells and
remaining data, the episode's jammer layer, the battery) plus, for the lower level, the current
slot's channel (perfect CSI: the allocator knows it, eq. 4; MODEL.md 4).  No oracle, search over
plans or optimal split is involved.

Upper ("planner" features), per flight period:
    [E / E_max, min(E, 10) / 10, (E - k c_move - E_tsd) / 10 (clipped to [-1, 3]), on-L flag,
     E <= 1 flag, return-due flag (E - 1 - (k - 1) c_move <= E_tsd),
     per move N/E/S/W: (cancelled flag, k(next) - k(here), change in LoS coverage, change in the
     jammer layer, change in collection potential) -- zeros after the flag for a cancelled move,
     per node i: D_rem_i / D_max, dx_i / Y, dy_i / Y, LoS_i(here),
     jammer layer, LoS coverage and collection potential at the UAV's cell]
with LoS coverage = the share of the remaining data held by nodes in line of sight of a cell, and
collection potential = sum_i w_i min(log(1 + 16 q_i(c) / max(D_i, 1)), log 2), w_i the node's share
of the remaining data and q_i(c) the Mb it could send per slot with the whole band at cell c under
the mean channel (path loss, LoS and the episode's jammers: the channel knowledge the paper's
planner has, eq. 4; :meth:`hdrl_planner.oracle.ExpectedChannel.potential`).
with k = fewest moves to an L cell (the BFS distance field of the map, precomputed per map).

Lower ("nodes" features), per slot:
    per node i: D_rem_i / D_max, SNR_i over the whole band in dB / 50 (this slot's channel),
    log1p(q_i) / 3 with q_i the Mb node i could send in this slot with the whole band,
    then E / E_max and the one-hot slot index.

Optional parts appended after these (each documented at its method): ``planner+gated``
(:meth:`PlannerFeatures.upper_gated`), ``planner+scaled`` (:meth:`PlannerFeatures.upper_scaled`) and
``nodes+risk`` (:meth:`PlannerFeatures.lower_risk`); ``planner+scaled+land`` appends the land-now flag
(on an L cell with E <= 1), the one period per episode whose expert option is LAND;
``planner+reach+land`` (:meth:`PlannerFeatures.upper_reach`) and ``planner+field+land``
(:meth:`PlannerFeatures.upper_field`) have the reach or field rule's terms in place of the one-step
climb terms.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from iot_field.bandwidth import slot_data_mb
from uav_sim.flight import MOVES

from hdrl_interfaces.config import LOWER_INPUTS, UPPER_INPUTS, AgentConfig  # noqa: F401  (the input choices live with the config)
from ..oracle import (POTENTIAL_MARGIN, REACH_MOVE_COST, REACH_RADIUS_MOVES, drains_everything, field_gains,
                      reach_gains)
from ..policies import open_moves


#: The first per-node column of the planner inputs: after the 6 energy flags and 5 columns per move.
_FIRST_NODE_COLUMN = 6 + 5 * len(MOVES)


def upper_planner_dim(num_nodes: int) -> int:
    return _FIRST_NODE_COLUMN + 4 * num_nodes + 3


def upper_gated_dim() -> int:
    return 2 * len(MOVES)


def upper_scaled_dim() -> int:
    return 2 * len(MOVES) + 1


def upper_land_dim() -> int:
    return 1


def upper_reach_dim() -> int:
    return 2 * len(MOVES) + 1


def lower_nodes_dim(num_nodes: int, num_slots: int) -> int:
    return 3 * num_nodes + 1 + num_slots


def lower_risk_dim(num_nodes: int) -> int:
    return 3 * num_nodes


def lower_node_layout(lower_inputs: str, num_nodes: int, num_slots: int) -> tuple[list[list[int]], list[int]]:
    """Columns of the lower inputs per node and shared, for :class:`~.networks.PerNodeActor`:
    ``nodes`` is [3 per node, E, slot one-hot], ``risk`` appends 3 per node (see the methods below)."""
    parts = lower_inputs.split("+")
    if "maps" in parts or "nodes" not in parts:
        raise ValueError(f"a per-node lower actor needs per-node inputs (nodes or nodes+risk), got {lower_inputs!r}")
    per_node = [[3 * i + k for k in range(3)] for i in range(num_nodes)]
    shared = list(range(3 * num_nodes, 3 * num_nodes + 1 + num_slots))
    if "risk" in parts:
        base = lower_nodes_dim(num_nodes, num_slots)
        per_node = [cols + [base + 3 * i + k for k in range(3)] for i, cols in enumerate(per_node)]
    return per_node, shared


def upper_option_layout(upper_inputs: str, num_nodes: int) -> tuple[list[list[int]], list[int]]:
    """Columns of the upper inputs per move (N, E, S, W) and shared, for :class:`~.networks.PerOptionActor`:
    a move's 5 planner columns (cancelled, change in moves to L, coverage, jammer layer, potential)
    and its 2 terms of each gated / scaled / reach / field part; every other column is shared (the
    layout of :meth:`StateEncoder.upper`: planner, then gated, scaled, reach, field, land)."""
    parts = upper_inputs.split("+")
    if "maps" in parts or "planner" not in parts:
        raise ValueError(f"a per-option upper actor needs the planner inputs without maps, got {upper_inputs!r}")
    moves = [[6 + 5 * m + k for k in range(5)] for m in range(len(MOVES))]
    width = upper_planner_dim(num_nodes)
    for part, dim in (("gated", upper_gated_dim()), ("scaled", upper_scaled_dim()), ("reach", upper_reach_dim()),
                      ("field", upper_reach_dim()), ("land", upper_land_dim())):
        if part not in parts:
            continue
        if part != "land":
            for m in range(len(MOVES)):
                moves[m] += [width + 2 * m, width + 2 * m + 1]
        width += dim
    taken = {c for cols in moves for c in cols}
    return moves, [c for c in range(width) if c not in taken]


def upper_node_columns(upper_inputs: str, num_nodes: int) -> list[list[int]]:
    """Columns of the upper planner inputs per IoT node (D_rem_i / D_max, dx_i / Y, dy_i / Y, LoS_i),
    for ``agent.upper_actor: per_option_land_pooled`` (:class:`~.networks.PerOptionActor`)."""
    if "planner" not in upper_inputs.split("+"):
        raise ValueError(f"upper inputs {upper_inputs!r} hold no per-node planner columns")
    return [[_FIRST_NODE_COLUMN + 4 * i + k for k in range(4)] for i in range(num_nodes)]


def upper_land_column(upper_inputs: str, num_nodes: int) -> int:
    """The column of the land-now flag in the upper inputs (the last one: ``land`` ends the layout of
    :meth:`StateEncoder.upper`), for ``agent.upper_actor: per_option_land``."""
    parts = upper_inputs.split("+")
    if "land" not in parts:
        raise ValueError(f"upper inputs {upper_inputs!r} hold no land-now flag")
    _, shared = upper_option_layout(upper_inputs, num_nodes)
    return shared[-1]


def upper_mask_columns(upper_inputs: str, num_nodes: int) -> list[int]:
    """The node mask's columns of the upper inputs (``agent.node_mask``): one per node, after every
    part of :meth:`StateEncoder.upper`."""
    moves, shared = upper_option_layout(upper_inputs, num_nodes)
    width = sum(len(cols) for cols in moves) + len(shared)
    return list(range(width, width + num_nodes))


def lower_mask_columns(lower_inputs: str, num_nodes: int, num_slots: int) -> list[int]:
    """The node mask's columns of the lower inputs (``agent.node_mask``): one per node, after every
    part of :meth:`StateEncoder.lower`."""
    width = lower_nodes_dim(num_nodes, num_slots) + (lower_risk_dim(num_nodes) if "risk" in lower_inputs.split("+")
                                                      else 0)
    return list(range(width, width + num_nodes))


class _MapTables:
    """What depends only on the map and node cells: BFS moves to L, LoS from every cell (the LoS
    table of the channel model the collection potential already holds)."""

    def __init__(self, world, node_cells, channel) -> None:
        self.moves = world.moves_to_landing.astype(np.float32)  # [y, x], -1 unreachable
        self.los = channel.los[:, : len(node_cells)].astype(np.float32)  # [cells, I], nodes come first
        self.node_xy = np.asarray(node_cells, dtype=np.float32).reshape(-1, 2)


@dataclasses.dataclass(frozen=True)
class FieldSettings:
    """How the planner inputs compute the collection potential and the field rule's terms: the seven
    ``agent.`` keys of the same names (defaults: :class:`AgentConfig`'s).  A model is trained with
    them and flies with them whatever the sim's config says, so its actors file stores them
    (:meth:`to_actors`, :meth:`from_actors`)."""

    potential_horizons_slots: tuple[float, ...] = AgentConfig.potential_horizons_slots
    potential_normalised: bool = AgentConfig.potential_normalised
    field_step_weight: float = AgentConfig.field_step_weight
    field_stay: bool = AgentConfig.field_stay
    field_stay_check: str = AgentConfig.field_stay_check
    field_move_cost: float = AgentConfig.field_move_cost
    field_step_cap: float = AgentConfig.field_step_cap

    def __post_init__(self) -> None:  # one type per field, whatever the source (YAML, actors file)
        object.__setattr__(self, "potential_horizons_slots", tuple(float(t) for t in self.potential_horizons_slots))
        for name, kind in (("potential_normalised", bool), ("field_step_weight", float), ("field_stay", bool),
                           ("field_stay_check", str), ("field_move_cost", float), ("field_step_cap", float)):
            object.__setattr__(self, name, kind(getattr(self, name)))

    @classmethod
    def of(cls, agent: AgentConfig) -> FieldSettings:
        """The settings of an agent config (``agent.potential_horizons_slots`` ...)."""
        return cls(**{f.name: getattr(agent, f.name) for f in dataclasses.fields(cls)})

    @classmethod
    def from_actors(cls, actors: dict[str, Any]) -> FieldSettings:
        """The settings an actors file holds; a key it lacks (an older file) takes the default."""
        return cls(**{f.name: actors[f.name] for f in dataclasses.fields(cls) if f.name in actors})

    def to_actors(self) -> dict[str, Any]:
        """The entries of an actors file (:meth:`from_actors` reads them back)."""
        out = dataclasses.asdict(self)
        out["potential_horizons_slots"] = list(self.potential_horizons_slots)
        return out


class PlannerFeatures:
    """Computes the optional inputs from a sim (direct or ROS proxy: the same attributes)."""

    def __init__(self, field: FieldSettings = FieldSettings()) -> None:
        """``field``: the collection potential's horizons and normalisation and the field terms' step
        weight, stay flag and check, move cost and step cap of the trained model, not the sim's."""
        from ..oracle import ExpectedChannel

        self._key = None
        self._tables: _MapTables | None = None
        self.field = field
        self.knowledge = ExpectedChannel(field.potential_horizons_slots, field.potential_normalised)

    def _tables_for(self, sim) -> _MapTables:
        self.knowledge.update(sim)  # the episode's channel knowledge (rebuilt only when it changes)
        key = (sim.world.rows, tuple(sim.scenario.node_cells))
        if key != self._key:
            self._key = key
            self._tables = _MapTables(sim.world, sim.scenario.node_cells, self.knowledge.channel)
        return self._tables

    def upper(self, sim) -> np.ndarray:
        from ..oracle import return_due

        t = self._tables_for(sim)
        world, cfg = sim.world, sim.config
        size = world.size
        x, y = sim.cell
        e = float(sim.energy)
        k = float(t.moves[y, x])
        c, e_tsd = sim.uav.move_cost, cfg.reward.return_threshold
        out = [e / cfg.uav.energy_max, min(e, 10.0) / 10.0,
               float(np.clip((e - k * c - e_tsd) / 10.0, -1.0, 3.0)),  # energy margin, 0.1 per hover
               float(world.landing_distance_cells[y, x] == 0.0),
               float(e <= 1.0),  # one more hover (cost 1) would empty the battery (MODEL.md 6)
               float(return_due(sim))]
        rem = np.asarray(sim.field.remaining_mb, dtype=np.float32) / cfg.field.storage_mb
        weight = rem / max(float(rem.sum()), 1e-6)  # share of the remaining data per node
        los = t.los[y * size + x]
        coverage = float(los @ weight)  # share of the remaining data held by nodes in LoS
        jam = sim.observation.jammer_at((x, y))
        entered = dict(open_moves(world, (x, y)))  # move index -> the cell it enters; blocked moves absent
        cells = [y * size + x] + [entered[j][1] * size + entered[j][0] if j in entered else y * size + x
                                  for j in range(len(MOVES))]
        pot = self.knowledge.potential(sim, sim.field.remaining_mb, np.array(cells))
        for j in range(len(MOVES)):
            if j not in entered:
                out += [1.0, 0.0, 0.0, 0.0, 0.0]
            else:
                nx, ny = entered[j]
                out += [0.0, float(t.moves[ny, nx] - k), float(t.los[ny * size + nx] @ weight) - coverage,
                        sim.observation.jammer_at((nx, ny)) - jam, float(pot[j + 1] - pot[0])]
        rel = (t.node_xy - np.array([x, y], dtype=np.float32)) / size
        nodes = np.stack([rem, rel[:, 0], rel[:, 1], los], axis=1).reshape(-1)
        return np.concatenate([np.asarray(out, dtype=np.float32), nodes,
                               [jam, coverage, float(pot[0])]]).astype(np.float32)

    def upper_gated(self, planner: np.ndarray) -> np.ndarray:
        """``planner+gated``: per move, -(change in moves to L) x return-due and change in potential x
        (1 - return-due), from the planner features (the two terms the climb rule compares, each
        only in the phase where it decides)."""
        due = planner[5]
        per_move = planner[6:6 + 5 * len(MOVES)].reshape(len(MOVES), 5)
        return np.stack([-per_move[:, 1] * due, per_move[:, 4] * (1.0 - due)], axis=1).reshape(-1).astype(np.float32)

    def upper_scaled(self, planner: np.ndarray) -> np.ndarray:
        """``planner+scaled``: the gated terms with the potential change rescaled per period.

        The raw change in collection potential between neighbours is about 1e-2 to 1e-4 (a slot's
        share of log 2), far below the other inputs, so an actor fitted on a few layouts reads it
        poorly on others (on a generator layout the default model agreed with its expert on 17 of
        86 periods).  Here each move's change is divided by max(the largest |change| over the moves,
        POTENTIAL_MARGIN): the best move reads 1 exactly when it gains more than the margin, every
        value lies in [-1, 1] on any layout, and hovering is right when no move reads 1.  Per move:
        -(change in moves to L) x return-due, scaled potential change x (1 - return-due); then the
        flag "some move gains more than the margin" x (1 - return-due)."""
        due = planner[5]
        per_move = planner[6:6 + 5 * len(MOVES)].reshape(len(MOVES), 5)
        gain = per_move[:, 4]
        scale = max(float(np.abs(gain).max()), POTENTIAL_MARGIN)
        climb = float(gain.max() > POTENTIAL_MARGIN) * (1.0 - due)
        terms = np.stack([-per_move[:, 1] * due, gain / scale * (1.0 - due)], axis=1).reshape(-1)
        return np.concatenate([terms, [climb]]).astype(np.float32)

    def upper_reach(self, sim, planner: np.ndarray) -> np.ndarray:
        """``planner+reach``: the terms of the reach rule (:func:`hdrl_planner.oracle.reach_gains`
        with radius :data:`REACH_RADIUS_MOVES` and move cost :data:`REACH_MOVE_COST`), laid out and
        scaled as :meth:`upper_scaled`: per move, -(change in moves to L) x return-due and the reach
        gain divided by max(the largest |gain|, POTENTIAL_MARGIN) x (1 - return-due), -1 for a
        blocked move; then the flag "some move gains more than the margin" x (1 - return-due).  The
        reach rule's option is the argmax of the gain terms whenever the flag is 1 (hover otherwise)."""
        self._tables_for(sim)  # the episode's channel knowledge
        return self._rule_terms(planner, reach_gains(sim, self.knowledge, REACH_RADIUS_MOVES, REACH_MOVE_COST))

    def upper_field(self, sim, planner: np.ndarray) -> np.ndarray:
        """``planner+field``: the terms of the field rule (:func:`hdrl_planner.oracle.field_gains`, the
        one-step change of the distance-discounted potential with move cost ``field_move_cost``),
        laid out and scaled as :meth:`upper_reach`.  Unlike the reach gains, which differ between two
        near-equal targets by a few move costs out of their size, these are +-1 after scaling: the
        step toward the best target reads 1, the step back -1 unless another target is as good.
        With ``field_stay`` the climb flag is 0 wherever :func:`hdrl_planner.oracle.drains_everything`
        (the rule hovers there), so the rule's option stays the argmax of the terms when the flag is 1
        and hover otherwise."""
        self._tables_for(sim)
        f = self.field
        hold = f.field_stay and drains_everything(sim, self.knowledge, f.field_stay_check)
        gains = field_gains(sim, self.knowledge, f.field_move_cost, f.field_step_weight, f.field_step_cap)
        return self._rule_terms(planner, gains, hold)

    @staticmethod
    def _rule_terms(planner: np.ndarray, gains: np.ndarray, hold: bool = False) -> np.ndarray:
        """Per move [-(change in moves to L) x return-due, scaled gain x (1 - return-due)], then the
        climb flag, for a rule's per-move gains (-inf = blocked, read as -1); ``hold``: the rule hovers
        whatever the gains (climb flag 0)."""
        due = planner[5]
        per_move = planner[6:6 + 5 * len(MOVES)].reshape(len(MOVES), 5)
        valid = np.isfinite(gains)
        scale = max(float(np.abs(gains[valid]).max()) if valid.any() else 0.0, POTENTIAL_MARGIN)
        scaled = np.where(valid, gains / scale, -1.0) if valid.any() else np.full(len(MOVES), -1.0)
        climb = float(valid.any() and gains[valid].max() > POTENTIAL_MARGIN and not hold) * (1.0 - due)
        terms = np.stack([-per_move[:, 1] * due, scaled * (1.0 - due)], axis=1).reshape(-1)
        return np.concatenate([terms, [climb]]).astype(np.float32)

    @staticmethod
    def full_band_mb(sim) -> np.ndarray | None:
        """q_i: the Mb each node could send in this slot with the whole band B (eqs. 4, 5); None
        between periods (no channel yet).  Both lower parts read it; :class:`StateEncoder` computes
        it once per slot and passes it to both."""
        ch, cfg = sim.slot_channel, sim.config
        if ch is None:
            return None
        return slot_data_mb(np.full(sim.num_nodes, cfg.channel.bandwidth_hz), ch.signal_w, ch.interference_w,
                            cfg.channel.noise_psd_w_per_hz, ch.noise_factor, cfg.slot_s)

    def lower(self, sim, slot: int, q: np.ndarray | None = None) -> np.ndarray:
        """The ``nodes`` features; ``q`` = :meth:`full_band_mb` when the caller has it already."""
        cfg = sim.config
        ch = sim.slot_channel
        n = sim.num_nodes
        rem = np.asarray(sim.field.remaining_mb, dtype=np.float64) / cfg.field.storage_mb
        onehot = np.zeros(sim.slots_per_period)
        onehot[slot] = 1.0
        if ch is None:  # between periods (the next state after a period's last slot): no channel yet
            nodes = np.stack([rem, np.zeros(n), np.zeros(n)], axis=1).reshape(-1)
            return np.concatenate([nodes, [sim.energy / cfg.uav.energy_max], onehot]).astype(np.float32)
        b = cfg.channel.bandwidth_hz
        noise = ch.noise_factor * b * cfg.channel.noise_psd_w_per_hz + ch.interference_w
        snr_db = 10.0 * np.log10(np.maximum(ch.signal_w / noise, 1e-30))
        q = self.full_band_mb(sim) if q is None else q
        nodes = np.stack([rem, np.clip(snr_db / 50.0, -2.0, 3.0), np.log1p(q) / 3.0], axis=1).reshape(-1)
        return np.concatenate([nodes, [sim.energy / cfg.uav.energy_max], onehot]).astype(np.float32)

    def lower_risk(self, sim, q: np.ndarray | None = None) -> np.ndarray:
        """``nodes+risk``: per node, the two caps of the lower reward as shares of this slot's band.

        * The storage cap (eq. 12): node i is at risk when D_i + d_inc >= D_max; after this slot's
          growth it holds D_max and costs r_ls unless it delivers more than need_i = D_i + d_inc -
          D_max Mb.  D_rem / D_max shows this only as 0.997 against 0.996 (D_max = 65, d_inc = 0.2).
        * The data cap (eq. 8): a node delivers at most D_i, so band beyond what empties it is wasted;
          the split that maximises the slot's data gives a weak node with little data a large share
          and a strong one only what empties it, which the SNR and D_rem inputs show only jointly.

        Per node [at-risk flag, min(max(need_i, xi) / q_i, 2) when at risk else 0, min(D_i / q_i, 2)],
        q_i the Mb node i could send in this slot with the whole band B (> 1: the whole band cannot
        save / empty it); the two ratios are 0 between periods (no channel yet).  ``q`` =
        :meth:`full_band_mb` when the caller has it already."""
        cfg = sim.config
        d = np.asarray(sim.field.remaining_mb, dtype=np.float64)
        need = d + cfg.field.growth_mb - cfg.field.storage_mb
        at_risk = need >= 0.0
        need_share = np.zeros(sim.num_nodes)
        empty_share = np.zeros(sim.num_nodes)
        q = self.full_band_mb(sim) if q is None else q
        if q is not None:
            q = np.maximum(q, 1e-12)
            target = np.maximum(need, cfg.field.threshold_mb)  # eq. 8: below xi nothing is collected
            need_share = np.where(at_risk, np.minimum(target / q, 2.0), 0.0)
            empty_share = np.minimum(d / q, 2.0)
        return np.stack([at_risk.astype(np.float64), need_share, empty_share], axis=1).reshape(-1).astype(np.float32)


class StateEncoder:
    """The actors' inputs for the configured ``upper_inputs`` / ``lower_inputs`` (one place, used by
    training, evaluation and the planner node): frozen CNN features and/or the features above."""

    def __init__(self, encoder, upper_inputs: str, lower_inputs: str, num_nodes: int, num_slots: int,
                 field: FieldSettings = FieldSettings(), node_mask: bool = False,
                 features: PlannerFeatures | None = None) -> None:
        """``node_mask`` (``agent.node_mask``): both inputs end with one 1 per node (the node mask;
        :class:`NodePadding` sets it to 0 for the padded nodes).  ``features``: the planner features
        to share (with their channel knowledge), else new ones with ``field``."""
        if upper_inputs not in UPPER_INPUTS or lower_inputs not in LOWER_INPUTS:
            raise ValueError(f"inputs must be one of {UPPER_INPUTS} / {LOWER_INPUTS}, "
                             f"got {upper_inputs!r} / {lower_inputs!r}")
        self.encoder = encoder
        self.upper_parts = upper_inputs.split("+")
        self.lower_parts = lower_inputs.split("+")
        self.num_slots = num_slots
        self.features = features or PlannerFeatures(field)
        self.mask = np.ones(num_nodes if node_mask else 0, dtype=np.float32)
        self.upper_dim = ((encoder.feature_dim if "maps" in self.upper_parts else 0)
                          + (upper_planner_dim(num_nodes) if "planner" in self.upper_parts else 0)
                          + (upper_gated_dim() if "gated" in self.upper_parts else 0)
                          + (upper_scaled_dim() if "scaled" in self.upper_parts else 0)
                          + (upper_reach_dim() if "reach" in self.upper_parts else 0)
                          + (upper_reach_dim() if "field" in self.upper_parts else 0)
                          + (upper_land_dim() if "land" in self.upper_parts else 0))
        self.lower_dim = ((encoder.lower_feature_dim(num_slots) if "maps" in self.lower_parts else 0)
                          + (lower_nodes_dim(num_nodes, num_slots) if "nodes" in self.lower_parts else 0)
                          + (lower_risk_dim(num_nodes) if "risk" in self.lower_parts else 0))
        self.upper_dim += len(self.mask)
        self.lower_dim += len(self.mask)

    def upper(self, sim) -> np.ndarray:
        parts = []
        if "maps" in self.upper_parts:
            maps, energy = sim.upper_features()
            parts.append(self.encoder.encode(maps, energy))
        if "planner" in self.upper_parts:
            parts.append(self.features.upper(sim))
            planner = parts[-1]
            if "gated" in self.upper_parts:
                parts.append(self.features.upper_gated(planner))
            if "scaled" in self.upper_parts:
                parts.append(self.features.upper_scaled(planner))
            if "reach" in self.upper_parts:
                parts.append(self.features.upper_reach(sim, planner))
            if "field" in self.upper_parts:
                parts.append(self.features.upper_field(sim, planner))
            if "land" in self.upper_parts:  # on an L cell with E <= 1 (policies.land_now): the one landing period
                parts.append(np.array([planner[3] * planner[4]], dtype=np.float32))
        if len(self.mask):
            parts.append(self.mask)
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    def lower(self, sim, slot: int) -> np.ndarray:
        parts = []
        if "maps" in self.lower_parts:
            maps, energy = sim.upper_features()
            parts.append(self.encoder.encode_lower(maps, energy, slot, self.num_slots))
        per_node = {"nodes", "risk"} & set(self.lower_parts)
        q = self.features.full_band_mb(sim) if per_node else None  # once per slot, read by both parts
        if "nodes" in self.lower_parts:
            parts.append(self.features.lower(sim, slot, q))
        if "risk" in self.lower_parts:
            parts.append(self.features.lower_risk(sim, q))
        if len(self.mask):
            parts.append(self.mask)
        return parts[0] if len(parts) == 1 else np.concatenate(parts)


class NodePadding:
    """The inputs of a layout with any number of nodes up to ``max_nodes``, in the columns of
    ``max_nodes`` nodes (``agent.random_layout_nodes``: one replay buffer and one critic for every
    count).  :class:`StateEncoder`'s ``upper`` / ``lower`` for the layout's own count, with the node
    mask, are scattered: node i's columns (and its mask column) into node i's, every other column in
    its order; the columns of the absent nodes are 0, their mask too, so the networks pool over the
    present nodes alone (networks.PerOptionActor, PerNodeActor) and give the absent ones no band.
    One :class:`PlannerFeatures` (its channel knowledge: the upper expert reads it) serves every count."""

    def __init__(self, encoder, upper_inputs: str, lower_inputs: str, max_nodes: int, num_slots: int,
                 field: FieldSettings = FieldSettings()) -> None:
        self.max_nodes = max_nodes
        self.features = PlannerFeatures(field)
        self._args = (encoder, upper_inputs, lower_inputs, num_slots)
        full = self._inputs(max_nodes)
        self.upper_dim, self.lower_dim = full.upper_dim, full.lower_dim
        self._full_columns = self._node_columns(max_nodes)
        self._by_count: dict[int, tuple] = {max_nodes: (full, None, None)}

    def _inputs(self, num_nodes: int) -> StateEncoder:
        encoder, upper_inputs, lower_inputs, num_slots = self._args
        return StateEncoder(encoder, upper_inputs, lower_inputs, num_nodes, num_slots, node_mask=True,
                            features=self.features)

    def _node_columns(self, num_nodes: int) -> tuple[list[list[int]], list[list[int]]]:
        """Each node's upper and lower columns, its mask column last."""
        _, upper_inputs, lower_inputs, num_slots = self._args
        upper = zip(upper_node_columns(upper_inputs, num_nodes), upper_mask_columns(upper_inputs, num_nodes))
        lower = zip(lower_node_layout(lower_inputs, num_nodes, num_slots)[0],
                    lower_mask_columns(lower_inputs, num_nodes, num_slots))
        return [cols + [m] for cols, m in upper], [cols + [m] for cols, m in lower]

    def _for(self, num_nodes: int) -> tuple:
        """(the count's StateEncoder, where its upper columns go, where its lower ones go; None: in place)."""
        if num_nodes not in self._by_count:
            if not 1 <= num_nodes <= self.max_nodes:
                raise ValueError(f"a layout with {num_nodes} nodes: the inputs are padded to at most {self.max_nodes}")
            inputs = self._inputs(num_nodes)
            own = self._node_columns(num_nodes)
            self._by_count[num_nodes] = (inputs, _padding_index(own[0], inputs.upper_dim, self._full_columns[0],
                                                                self.upper_dim),
                                         _padding_index(own[1], inputs.lower_dim, self._full_columns[1],
                                                        self.lower_dim))
        return self._by_count[num_nodes]

    def upper(self, sim) -> np.ndarray:
        inputs, where, _ = self._for(sim.num_nodes)
        return _scatter(inputs.upper(sim), where, self.upper_dim)

    def lower(self, sim, slot: int) -> np.ndarray:
        inputs, _, where = self._for(sim.num_nodes)
        return _scatter(inputs.lower(sim, slot), where, self.lower_dim)

    def split(self, per_node: np.ndarray, fill: float = 0.0) -> np.ndarray:
        """A per-node vector of the layout (a split, a label, scores) padded with ``fill`` to ``max_nodes``."""
        out = np.full(self.max_nodes, fill, dtype=np.float32)
        out[:len(per_node)] = per_node
        return out


def _padding_index(own: list[list[int]], width: int, full: list[list[int]], full_width: int) -> np.ndarray:
    """Where each of ``width`` columns goes among ``full_width``: the columns of node i (``own[i]``)
    to ``full[i]``, the others to the others, in order."""
    where = np.empty(width, dtype=np.int64)
    others = sorted(set(range(width)) - {c for cols in own for c in cols})
    full_others = sorted(set(range(full_width)) - {c for cols in full for c in cols})
    if len(others) != len(full_others):  # pragma: no cover - the layouts differ in their node columns alone
        raise ValueError(f"NodePadding: {len(others)} shared columns against {len(full_others)}")
    where[others] = full_others
    for cols, full_cols in zip(own, full):
        where[cols] = full_cols
    return where


def _scatter(x: np.ndarray, where: np.ndarray | None, width: int) -> np.ndarray:
    if where is None:
        return x
    out = np.zeros(width, dtype=np.float32)
    out[where] = x
    return out
