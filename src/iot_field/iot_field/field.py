"""IoT nodes: remaining data, collection (eq. 8), growth and storage loss (MODEL.md 3, 5).

:class:`IoTFieldSim` composes the nodes, the channel model and the per-episode jammer draw; it is
the whole ``iot_field`` core and imports no ROS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdrl_interfaces.params import FieldParams
from hdrl_interfaces.world import Cell, GridMap

from .channel import ChannelModel, ChannelParams, SlotChannel, dbm_to_w


def collected_mb(q_mb: np.ndarray, remaining_mb: np.ndarray, threshold_mb: float) -> np.ndarray:
    """Eq. (8): q if xi <= q <= D_rem; D_rem if q >= max(xi, D_rem); else 0.

    That is min(q, D_rem) once q >= xi (min returns exactly q or D_rem), and 0 below xi."""
    return np.where(q_mb >= threshold_mb, np.minimum(q_mb, remaining_mb), 0.0)


@dataclass
class SlotOutcome:
    """What one communication slot did, per node (Mb) plus the slot's rates."""

    rate_bps: np.ndarray
    collected_mb: np.ndarray
    lost_mb: np.ndarray
    nodes_at_capacity: int  # nodes holding D_max after growth (r_loss of eq. 12)


@dataclass(frozen=True)
class JammerDraw:
    power_w: np.ndarray
    beamwidth_rad: np.ndarray


class IoTFieldSim:
    """Nodes + channel + jammers for one scenario.  All randomness comes from the rngs given to
    :meth:`reset`, so an episode is a pure function of its seeds."""

    TOTALS = ("remaining_mb", "collected_total_mb", "lost_total_mb", "generated_total_mb")  # per node, Mb

    def __init__(self, world: GridMap, node_cells: list[Cell], initial_data_mb: list[float],
                 jammer_cells: list[Cell], altitude_m: float, channel: ChannelParams = ChannelParams(),
                 params: FieldParams = FieldParams()) -> None:
        self.world = world
        self.node_cells = list(node_cells)
        self.jammer_cells = list(jammer_cells)
        self.initial_data_mb = np.asarray(initial_data_mb, dtype=float)
        self.params = params
        self.channel = ChannelModel(world, self.node_cells, self.jammer_cells, altitude_m, channel)
        self.num_nodes = len(self.node_cells)
        self.reset(0)

    @property
    def bandwidth_hz(self) -> float:
        return self.channel.params.bandwidth_hz

    def reset(self, seed: int) -> JammerDraw:
        """New episode: jammer powers and beamwidths drawn from one child of ``seed``, the per-slot
        shadowing from another (numpy SeedSequence spawning), data back to its initial volumes."""
        jammer_ss, shadow_ss = np.random.SeedSequence(seed).spawn(2)
        jammer_rng = np.random.default_rng(jammer_ss)
        p = self.channel.params
        j = len(self.jammer_cells)
        power_w = dbm_to_w(jammer_rng.choice(np.asarray(p.jammer_power_dbm_choices), size=j))
        beam_rad = np.deg2rad(jammer_rng.choice(np.asarray(p.jammer_beamwidth_deg_choices), size=j))
        self.jammers = JammerDraw(power_w, beam_rad)
        self.channel.set_jammers(power_w, beam_rad)
        self._shadow_rng = np.random.default_rng(shadow_ss)
        self.remaining_mb = self.initial_data_mb.copy()
        self.collected_total_mb = np.zeros(self.num_nodes)
        self.lost_total_mb = np.zeros(self.num_nodes)
        self.generated_total_mb = np.zeros(self.num_nodes)
        self.slot_channel: SlotChannel | None = None
        return self.jammers

    def totals(self) -> dict[str, np.ndarray]:
        """The field's data state (:attr:`TOTALS`, copies): what the lockstep records carry."""
        return {name: getattr(self, name).copy() for name in self.TOTALS}

    def set_totals(self, totals: dict[str, np.ndarray]) -> None:
        """Set the data state from a record (e.g. the iot_field node's); the slot's channel is dropped."""
        for name in self.TOTALS:
            setattr(self, name, np.array(totals[name], dtype=float))
        self.slot_channel = None

    def begin_slot(self, uav_cell: Cell) -> SlotChannel:
        """Draw this slot's channel at the UAV's cell (known to the allocator: perfect CSI, eq. 4)."""
        self.slot_channel = self.channel.draw_slot(uav_cell, self._shadow_rng)
        return self.slot_channel

    def draw_slots(self, uav_cell: Cell, count: int) -> list[SlotChannel]:
        """The channels of ``count`` consecutive slots at one cell, drawn now: the same numbers, in
        the same order, as ``count`` calls of :meth:`begin_slot` (the shadowing depends only on the
        cell and the episode's shadowing stream, not on the splits).  Pass each to
        :meth:`apply_split` as ``channel``.  The ``iot_field`` node draws a flight period's slots at
        once this way, so the planner gets them in one round trip."""
        channels = [self.channel.draw_slot(uav_cell, self._shadow_rng) for _ in range(int(count))]
        self.slot_channel = None
        return channels

    def apply_split(self, bandwidth_hz: np.ndarray, channel: SlotChannel | None = None) -> SlotOutcome:
        """Collect with this bandwidth split (eq. 8), then grow every node by d_inc and cap at D_max.

        ``channel``: the slot's channel when it was drawn ahead (:meth:`draw_slots`); by default the
        one :meth:`begin_slot` drew."""
        channel = self.slot_channel if channel is None else channel
        if channel is None:
            raise RuntimeError("apply_split() called before begin_slot()")
        p = self.params
        rate = self.channel.rates_bps(channel, bandwidth_hz)
        q_mb = rate * p.slot_s / 1e6
        got = collected_mb(q_mb, self.remaining_mb, p.threshold_mb)
        self.remaining_mb = self.remaining_mb - got
        self.collected_total_mb += got
        # growth after the slot (MODEL.md 3); what exceeds D_max is lost
        grown = self.remaining_mb + p.growth_mb
        lost = np.maximum(grown - p.storage_mb, 0.0)
        self.remaining_mb = np.minimum(grown, p.storage_mb)
        self.generated_total_mb += p.growth_mb
        self.lost_total_mb += lost
        at_cap = int(np.count_nonzero(self.remaining_mb >= p.storage_mb))
        self.slot_channel = None
        return SlotOutcome(rate, got, lost, at_cap)
