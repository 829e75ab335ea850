"""The ``iot_field`` ROS 2 node: a thin adapter over :class:`iot_field.field.IoTFieldSim`.

Lockstep commands (records, :mod:`hdrl_interfaces.records`):

* ``iot_field/cmd/reset`` (seed) -> ``iot_field/episode``: jammer draw, jammer layer, initial data;
  then the per-episode views (jammer and SINR maps, markers) are published, latched;
* ``iot_field/cmd/begin_slot`` (UAV cell, slots) -> ``iot_field/slot_channel``: the channels of the
  next ``slots`` slots of the flight period drawn at that cell (perfect CSI for the planner's
  policies), in one record (:class:`~hdrl_interfaces.records.SlotBatch`).  The planner asks
  for all of a period's slots at once (:meth:`IoTFieldSim.draw_slots`: the same random numbers in
  the same order as one draw per slot), so it can send the period's splits without waiting;
* ``iot_field/cmd/split`` (UAV cell, ``slots`` bandwidth splits) -> ``iot_field/slot``: the splits
  applied to the next slots begun, one after another (they must be at the cell the slots were
  begun at: the pose of the same period), and per slot the data collected (eq. 8), growth and
  loss, in one record.  The planner sends a period's splits in one command (one per slot when it
  paces real time).  A split with no slot begun begins its own slots at its cell: the node draws
  their channels as a begin_slot would and publishes them on ``iot_field/slot_channel`` (header:
  the split's) before the ``iot_field/slot`` record.  A planner that draws the same channels itself
  (``make_ros_sim(..., mirror="all")``) sends no begin_slot and checks both records.

Views: ``iot_field/remaining_mb``, ``collected_mb``, ``lost_mb`` (Float64MultiArray, dim 'node')
after every reset and slot; ``iot_field/jammer_map`` / ``sinr_map`` (OccupancyGrid 0..100) and
``jammer_layer`` / ``sinr_db`` (exact float64 [y, x]) per episode; ``iot_field/markers``
(MarkerArray) at reset and then at ``marker_rate_hz`` (wall clock) while the data changes.

Parameters: ``scenario``, ``config``, ``overrides`` (must match the planner's; checked with a
fingerprint at every reset), ``marker_rate_hz``, ``sinr_grid_range_db`` ([lo, hi] dB mapped to
0..100 in ``sinr_map``), ``extra_subscribers`` (at a session's first reset, wait until each topic has
this many subscribers besides the planner: a bag recorder; :class:`~hdrl_interfaces.runtime.LockstepServer`),
``use_sim_time``.

Run: ``hdrl run iot_field iot_field_node --ros-args -p scenario:=2`` (or ``python -m iot_field.node``).
"""

from __future__ import annotations

import sys
from collections import deque

import numpy as np
from nav_msgs.msg import OccupancyGrid
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from visualization_msgs.msg import Marker, MarkerArray

from hdrl_interfaces.config import ConfigError
from hdrl_interfaces import topics as T
from hdrl_interfaces.runtime import LockstepServer, declare, declare_mission, nonnegative, run_node
from hdrl_interfaces.records import HEADER, field_schemas, grid_array, node_array, stamp_msg

from .channel import beam_radius_m, gain_from_loss_db, sinr
from .field import IoTFieldSim


def mean_sinr_db(sim: IoTFieldSim) -> np.ndarray:
    """Per UAV cell [y, x]: the mean SINR (no shadowing) in dB of the best node with the whole band
    B, under this episode's jammer draw (eqs. 1-4 through the channel model's own functions)."""
    ch = sim.channel
    p = ch.params
    signal = p.node_tx_power_w * gain_from_loss_db(ch.mean_loss_db[:, : ch.num_nodes])  # [cells, I]
    s = sinr(signal, p.bandwidth_hz, ch.mean_interference_w()[:, None], p.noise_psd_w_per_hz)
    with np.errstate(divide="ignore"):
        db = 10.0 * np.log10(s.max(axis=1))
    return db.reshape(sim.world.size, sim.world.size)


class IoTFieldNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__(T.FIELD_NODE, **kwargs)
        setup = declare_mission(self)
        sc, cfg = setup.scenario, setup.config
        self.fingerprint = setup.fingerprint
        self.world = sc.world
        self.altitude_m = cfg.uav.altitude_m
        self.storage_mb = cfg.field.storage_mb
        # exactly the arguments MissionSim gives its in-process field
        self.sim = IoTFieldSim(self.world, list(sc.node_cells), list(sc.initial_data_mb), list(sc.jammer_cells),
                               cfg.uav.altitude_m, cfg.channel, cfg.field_params())
        self._marker_timer = None
        marker_rate = declare(self, "marker_rate_hz", 2.0, "re-publish the markers at this wall-clock rate while "
                              "data changes (0 = only at reset; writable)", check=nonnegative,
                              on_set=self._set_marker_rate)
        lo_hi = declare(self, "sinr_grid_range_db", [-50.0, 70.0],
                        "SINR range [lo, hi] in dB mapped to 0..100 in iot_field/sinr_map")
        if len(lo_hi) != 2 or not lo_hi[0] < lo_hi[1]:
            raise ConfigError([f"parameter sinr_grid_range_db: must be [lo, hi] with lo < hi, got {list(lo_hi)}"])
        self.sinr_range_db = (float(lo_hi[0]), float(lo_hi[1]))

        self.schemas = field_schemas(self.sim.num_nodes, len(sc.jammer_cells), self.world.size)
        self.server = LockstepServer(self, T.FIELD_NODE, T.FIELD_ERROR)
        pub = self.create_publisher
        self.episode_pub = pub(T.FIELD_EPISODE.msg_type, T.FIELD_EPISODE.name, T.FIELD_EPISODE.qos)
        self.channel_pub = pub(T.FIELD_SLOT_CHANNEL.msg_type, T.FIELD_SLOT_CHANNEL.name, T.FIELD_SLOT_CHANNEL.qos)
        self.slot_pub = pub(T.FIELD_SLOT.msg_type, T.FIELD_SLOT.name, T.FIELD_SLOT.qos)
        self.remaining_pub = pub(T.FIELD_REMAINING.msg_type, T.FIELD_REMAINING.name, T.FIELD_REMAINING.qos)
        self.collected_pub = pub(T.FIELD_COLLECTED.msg_type, T.FIELD_COLLECTED.name, T.FIELD_COLLECTED.qos)
        self.lost_pub = pub(T.FIELD_LOST.msg_type, T.FIELD_LOST.name, T.FIELD_LOST.qos)
        self.jammer_map_pub = pub(OccupancyGrid, T.FIELD_JAMMER_MAP.name, T.FIELD_JAMMER_MAP.qos)
        self.jammer_layer_pub = pub(T.FIELD_JAMMER_LAYER.msg_type, T.FIELD_JAMMER_LAYER.name, T.FIELD_JAMMER_LAYER.qos)
        self.sinr_map_pub = pub(OccupancyGrid, T.FIELD_SINR_MAP.name, T.FIELD_SINR_MAP.qos)
        self.sinr_db_pub = pub(T.FIELD_SINR_DB.msg_type, T.FIELD_SINR_DB.name, T.FIELD_SINR_DB.qos)
        self.markers_pub = pub(MarkerArray, T.FIELD_MARKERS.name, T.FIELD_MARKERS.qos)
        self.server.watch(replies=[self.episode_pub, self.channel_pub, self.slot_pub],
                          views=[self.remaining_pub, self.collected_pub, self.lost_pub, self.jammer_map_pub,
                                 self.jammer_layer_pub, self.sinr_map_pub, self.sinr_db_pub, self.markers_pub])
        sub = self.create_subscription
        self.lockstep_subscriptions = [
            sub(T.FIELD_CMD_RESET.msg_type, T.FIELD_CMD_RESET.name, self.on_reset, T.FIELD_CMD_RESET.qos),
            sub(T.FIELD_CMD_BEGIN.msg_type, T.FIELD_CMD_BEGIN.name, self.on_begin, T.FIELD_CMD_BEGIN.qos),
            sub(T.FIELD_CMD_SPLIT.msg_type, T.FIELD_CMD_SPLIT.name, self.on_split, T.FIELD_CMD_SPLIT.qos),
        ]

        self.slot_cell: tuple[int, int] | None = None  # the cell the pending slots were begun at
        self.pending: deque = deque()  # the channels of the slots begun and not split yet
        self.slots_per_period = cfg.episode.slots_per_period
        self.stamp_ns = 0
        self.markers_dirty = False
        self._set_marker_rate(marker_rate)
        self.get_logger().info(f"ready: {sc.name}, {self.sim.num_nodes} nodes, {len(sc.jammer_cells)} jammers, "
                               f"fingerprint {self.fingerprint:012x}")

    def _set_marker_rate(self, rate_hz: float) -> None:
        """(Re)create the marker timer (marker_rate_hz, writable)."""
        if self._marker_timer is not None:
            self.destroy_timer(self._marker_timer)
            self._marker_timer = None
        if rate_hz > 0.0:
            self._marker_timer = self.create_timer(1.0 / rate_hz, self._marker_tick,
                                                   clock=Clock(clock_type=ClockType.STEADY_TIME))

    # ---- lockstep commands ---------------------------------------------------------------------
    @staticmethod
    def _header(cmd) -> list[float]:
        return [cmd[k] for k in HEADER]

    def _cell(self, msg, cmd) -> tuple[int, int] | None:
        x, y = cmd["cell_x"], cmd["cell_y"]
        cell = (int(x), int(y)) if x.is_integer() and y.is_integer() else None  # (not NaN or inf)
        if cell is None or not self.world.inside(cell):
            self.server.refuse(msg, f"UAV cell {[x, y]} is not a cell of the {self.world.size}x{self.world.size} map")
            return None
        return cell

    def on_reset(self, msg) -> None:
        if not self.server.accept(msg, is_reset=True):
            return
        cmd = self.server.decode(self.schemas["reset"], msg)
        if cmd is None:
            return
        seed = cmd["seed"]
        if not (seed.is_integer() and seed >= 0):
            self.server.refuse(msg, f"seed must be a non-negative integer, got {seed!r}")
            return
        draw = self.sim.reset(int(seed))
        self.server.episode_ready = True
        self.slot_cell, self.pending = None, deque()
        self.stamp_ns = int(cmd["stamp_ns"])
        reply = self.schemas["episode"].encode(
            self._header(cmd), fingerprint=self.fingerprint, jammer_power_w=draw.power_w,
            jammer_beamwidth_rad=draw.beamwidth_rad, jammer_layer=self.sim.channel.jammer_layer(), **self.sim.totals())
        self.server.reply((self.episode_pub, reply))
        self.publish_data()
        self.publish_maps()
        self.publish_markers()

    def on_begin(self, msg) -> None:
        if not self.server.accept(msg):
            return
        cmd = self.server.decode(self.schemas["begin"], msg)
        if cmd is None:
            return
        if not self.server.episode_ready:
            self.server.refuse(msg, "begin_slot before reset")
            return
        cell = self._cell(msg, cmd)
        if cell is None:
            return
        slot, slots = cmd["slot"], cmd["slots"]
        left = self.slots_per_period - slot
        if not (slots.is_integer() and slot.is_integer() and 1 <= slots <= left):
            self.server.refuse(msg, f"begin_slot for {slots!r} slots from slot {slot!r}: a flight period has "
                               f"{self.slots_per_period} slots (0-based), so 1 to {left:g} can be begun")
            return
        self.server.reply((self.channel_pub, self._channel_record(cmd, cell, int(slots))))

    def _channel_record(self, cmd, cell, slots: int):
        """Draw the channels of the next ``slots`` slots at ``cell`` (they become the pending slots)
        and return their FIELD_CHANNEL record, with the header of ``cmd``."""
        self.pending = deque(self.sim.draw_slots(cell, slots))
        self.slot_cell = cell
        rows = [{"signal_w": ch.signal_w, "interference_w": ch.interference_w, "noise_factor": ch.noise_factor}
                for ch in self.pending]
        return self.schemas["channel"].encode(self._header(cmd), rows, cell_x=cell[0], cell_y=cell[1])

    def on_split(self, msg) -> None:
        if not self.server.accept(msg):
            return
        decoded = self.server.decode(self.schemas["split"], msg)
        if decoded is None:
            return
        cmd, rows = decoded
        if not self.server.episode_ready:
            self.server.refuse(msg, "split before reset")
            return
        cell = self._cell(msg, cmd)
        if cell is None:
            return
        bands = [r["bandwidth_hz"] for r in rows]
        if not all(np.all(np.isfinite(b)) and np.all(b >= 0) for b in bands):
            self.server.refuse(msg, f"bandwidth split must be finite and non-negative, got "
                               f"{np.asarray(bands).tolist()}")
            return
        channel_reply = None
        if not self.pending:  # no begin_slot before it: the split begins its slots (drawn at its cell)
            slot = cmd["slot"]
            if not (slot.is_integer() and 0 <= slot and slot + len(bands) <= self.slots_per_period):
                self.server.refuse(msg, f"{len(bands)} splits from slot {slot!r}: a flight period has "
                                   f"{self.slots_per_period} slots (0-based)")
                return
            channel_reply = (self.channel_pub, self._channel_record(cmd, cell, len(bands)))
        if len(bands) > len(self.pending):
            self.server.refuse(msg, f"{len(bands)} splits but only {len(self.pending)} slot(s) begun")
            return
        if cell != self.slot_cell:
            self.server.refuse(msg, f"split for UAV cell {list(cell)} but the slot was begun at {list(self.slot_cell)}")
            return
        out_rows = []
        for b in bands:  # slot after slot, as one split per message would
            out = self.sim.apply_split(b, channel=self.pending.popleft())
            out_rows.append({"rate_bps": out.rate_bps, "collected_mb": out.collected_mb, "lost_mb": out.lost_mb,
                             "nodes_at_capacity": out.nodes_at_capacity, **self.sim.totals()})
            self.publish_data()  # the views after every slot (built only when someone listens)
        self.stamp_ns = int(cmd["stamp_ns"])
        slot_reply = (self.slot_pub, self.schemas["slot"].encode(self._header(cmd), out_rows))
        self.server.reply(*([channel_reply] if channel_reply else []), slot_reply)

    # ---- views -----------------------------------------------------------------------------------
    def publish_data(self) -> None:
        for pub, values in ((self.remaining_pub, self.sim.remaining_mb), (self.collected_pub, self.sim.collected_total_mb),
                            (self.lost_pub, self.sim.lost_total_mb)):
            if pub.get_subscription_count():  # (volatile: nobody listening, nothing to build)
                pub.publish(node_array(values))
        self.markers_dirty = True

    def _grid(self, values_0_1: np.ndarray) -> OccupancyGrid:
        g = OccupancyGrid()
        g.header.frame_id = T.FRAME_ID
        g.header.stamp = stamp_msg(self.stamp_ns)
        g.info.map_load_time = g.header.stamp
        g.info.resolution = float(self.world.d_cell_m)
        g.info.width = g.info.height = self.world.size
        g.info.origin.orientation.w = 1.0  # cell (0, 0) at the origin, row-major from y = 0
        g.data = np.clip(np.rint(np.nan_to_num(values_0_1, nan=0.0) * 100.0), 0, 100).astype(np.int8).ravel().tolist()
        return g

    def publish_maps(self) -> None:
        layer = self.sim.channel.jammer_layer()
        self.jammer_map_pub.publish(self._grid(layer))
        self.jammer_layer_pub.publish(grid_array(layer))
        db = mean_sinr_db(self.sim)
        lo, hi = self.sinr_range_db
        self.sinr_map_pub.publish(self._grid((db - lo) / (hi - lo)))
        self.sinr_db_pub.publish(grid_array(db))

    def _marker_tick(self) -> None:
        if self.markers_dirty:
            self.publish_markers()

    def publish_markers(self) -> None:
        self.markers_dirty = False
        stamp = stamp_msg(self.stamp_ns)
        d = self.world.d_cell_m
        out = MarkerArray()

        def marker(ns: str, mid: int, kind: int, cell, z: float) -> Marker:
            m = Marker()
            m.header.frame_id = T.FRAME_ID
            m.header.stamp = stamp
            m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
            x, y = self.world.cell_centre_m(cell)
            m.pose.position.x, m.pose.position.y, m.pose.position.z = float(x), float(y), float(z)
            m.pose.orientation.w = 1.0
            return m

        for i, cell in enumerate(self.sim.node_cells):
            fill = float(np.clip(self.sim.remaining_mb[i] / self.storage_mb, 0.0, 1.0))
            m = marker("iot_nodes", i, Marker.CYLINDER, cell, 2.5)
            m.scale.x = m.scale.y = 0.6 * d
            m.scale.z = 5.0
            m.color.r, m.color.g, m.color.b, m.color.a = fill, 1.0 - fill, 0.2, 0.9
            out.markers.append(m)
            t = marker("iot_labels", i, Marker.TEXT_VIEW_FACING, cell, 10.0)
            t.scale.z = 6.0
            t.color.r = t.color.g = t.color.b = t.color.a = 1.0
            t.text = f"{i + 1}: {self.sim.remaining_mb[i]:.1f} Mb"
            out.markers.append(t)
        draw = self.sim.jammers
        for j, cell in enumerate(self.sim.jammer_cells):
            m = marker("jammers", j, Marker.CUBE, cell, 2.5)
            m.scale.x = m.scale.y = 0.5 * d
            m.scale.z = 5.0
            m.color.r, m.color.g, m.color.b, m.color.a = 0.9, 0.1, 0.1, 1.0
            out.markers.append(m)
            radius = float(beam_radius_m(draw.beamwidth_rad[j], self.altitude_m))
            f = marker("jammer_lobes", j, Marker.CYLINDER, cell, self.altitude_m)
            f.scale.x = f.scale.y = 2.0 * radius
            f.scale.z = 0.5
            f.color.r, f.color.g, f.color.b, f.color.a = 1.0, 0.2, 0.2, 0.25
            out.markers.append(f)
            t = marker("jammer_labels", j, Marker.TEXT_VIEW_FACING, cell, 12.0)
            t.scale.z = 6.0
            t.color.r, t.color.g, t.color.b, t.color.a = 1.0, 0.6, 0.6, 1.0
            dbm = 10.0 * np.log10(draw.power_w[j]) + 30.0
            t.text = f"J{j + 1}: {dbm:.0f} dBm, {np.rad2deg(draw.beamwidth_rad[j]):.0f} deg"
            out.markers.append(t)
        self.markers_pub.publish(out)


def main(args: list[str] | None = None) -> int:
    return run_node(IoTFieldNode, args)


if __name__ == "__main__":
    sys.exit(main())
