"""The lockstep protocol: record layouts, sim time, and the scenario/config fingerprint.

Records
-------
Every lockstep command and reply is a ``std_msgs/Float64MultiArray`` *record*: a flat (1-D)
float64 vector with one layout dimension whose ``label`` names the record type and its fields in
order, e.g. ``"FIELD_SPLIT: session seq stamp_ns period slot cell_x cell_y slots
bandwidth_hz[28]"``, the 4 splits of 7 nodes of one flight period (``name[n]`` = a vector of n
values, plain ``name`` = one scalar); ``size`` = ``stride`` = number of values, ``data_offset`` = 0.
:func:`read_record` decodes any record from its label.  Integers (seq, cells, counts, seeds < 2**53) are exact in float64, and float64 values
go through DDS unchanged, so a ROS episode equals the in-process one bit for bit.

Every record starts with the same header::

    session   random id of the client (a new client takes over a node with its first reset)
    seq       command number, increasing within a session; the reply repeats it
    stamp_ns  sim time of the (period, slot) the command belongs to, ns
    period    0-based flight period of the episode (-1 at reset)
    slot      0-based slot of the period

A node answers each command once, on its reply topic, with the command's header.  Records that
carry several slots of a period (:class:`SlotBatch`: ``FIELD_CHANNEL``, ``FIELD_SPLIT``,
``FIELD_SLOT``) have a ``slots`` field, the header ``slot`` being the first one.  A command whose
(session, seq) equals the last one it processed is answered again from a cache (a retransmission);
an older one is ignored.  So a client may resend, and replies are matched by seq: nothing is lost,
duplicated or reordered.

Sim time
--------
Flight period n (0-based, counted from the start of the episode), slot m (0-based) starts at
``base + n * T + m * T / M`` with T = d_cell / v (1 s) and M slots (4): :class:`SimTime`.
``base`` is where the previous episode ended, so /clock never goes backwards.
"""

from __future__ import annotations

import array
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from .config import Config
from .scenario import fingerprint, scenario_to_dict  # noqa: F401  (re-exported: their home is scenario.py)

HEADER = ("session", "seq", "stamp_ns", "period", "slot")
MAX_EXACT_INT = 2**53


class ProtocolError(ValueError):
    """A record that does not have the expected layout."""


@dataclass(frozen=True)
class Field:
    name: str
    size: int = 1
    vector: bool = False  # decode as an array even when size == 1


def vec(name: str, size: int) -> Field:
    return Field(name, int(size), True)


class Schema:
    """The layout of one record type; encodes and decodes ``Float64MultiArray`` messages."""

    def __init__(self, name: str, fields: Sequence[Field | str]) -> None:
        self.name = name
        self.fields = tuple(Field(f) if isinstance(f, str) else f for f in (*HEADER, *fields))
        names = [f.name for f in self.fields]
        if len(set(names)) != len(names):
            raise ValueError(f"{name}: duplicate field names")
        self.offsets: dict[str, tuple[int, int, bool]] = {}
        off = 0
        for f in self.fields:
            self.offsets[f.name] = (off, f.size, f.vector)
            off += f.size
        self.size = off
        self._layout: MultiArrayLayout | None = None

    @property
    def label(self) -> str:
        parts = [f"{f.name}[{f.size}]" if f.vector else f.name for f in self.fields]
        return f"{self.name}: {' '.join(parts)}"

    def layout(self) -> MultiArrayLayout:
        if self._layout is None:
            self._layout = MultiArrayLayout(
                dim=[MultiArrayDimension(label=self.label, size=self.size, stride=self.size)], data_offset=0)
        return self._layout

    def encode(self, header: Sequence[float], **values: Any) -> Float64MultiArray:
        """A message with ``header`` (5 values, :data:`HEADER`) and every other field from ``values``."""
        buf = np.empty(self.size, dtype=np.float64)
        buf[: len(HEADER)] = header
        for f in self.fields[len(HEADER):]:
            off = self.offsets[f.name][0]
            try:
                v = values[f.name]
            except KeyError:
                raise ProtocolError(f"{self.name}: missing field {f.name!r}") from None
            if f.vector:
                v = np.asarray(v, dtype=np.float64).reshape(-1)
                if v.size != f.size:
                    raise ProtocolError(f"{self.name}.{f.name}: expected {f.size} values, got {v.size}")
                buf[off: off + f.size] = v
            else:
                buf[off] = v
        msg = Float64MultiArray()
        msg.layout = self.layout()
        msg.data = array.array("d", buf.tobytes())
        return msg

    def decode(self, msg: Float64MultiArray) -> dict[str, Any]:
        """Field name -> float (scalars) or a float64 array (vectors, copied)."""
        data = np.frombuffer(msg.data, dtype=np.float64) if len(msg.data) else np.zeros(0)
        if data.size != self.size:
            got = msg.layout.dim[0].label if msg.layout.dim else "no layout"
            raise ProtocolError(f"{self.name}: expected {self.size} values, got {data.size} ({got})")
        out: dict[str, Any] = {}
        for name, (off, size, vector) in self.offsets.items():
            out[name] = data[off: off + size].copy() if vector else float(data[off])
        return out


def parse_label(label: str) -> tuple[str, list[Field]]:
    """``"NAME: a b[3]"`` -> ("NAME", [Field("a"), Field("b", 3, True)])."""
    name, sep, rest = label.partition(":")
    if not sep:
        raise ProtocolError(f"not a record label: {label!r}")
    fields = []
    for token in rest.split():
        if token.endswith("]") and "[" in token:
            fname, _, n = token[:-1].partition("[")
            fields.append(Field(fname, int(n), True))
        else:
            fields.append(Field(token))
    return name.strip(), fields


def read_record(msg: Float64MultiArray) -> tuple[str, dict[str, Any]]:
    """Decode any record by its own label (for tools such as bag replay).

    Returns (record type, {field: float or float64 array}).
    """
    if len(msg.layout.dim) != 1:
        raise ProtocolError(f"a record has one layout dimension, this message has {len(msg.layout.dim)}")
    name, fields = parse_label(msg.layout.dim[0].label)
    data = np.frombuffer(msg.data, dtype=np.float64) if len(msg.data) else np.zeros(0)
    total = sum(f.size for f in fields)
    if total != data.size:
        raise ProtocolError(f"{name}: the label covers {total} values, the message has {data.size}")
    out: dict[str, Any] = {}
    off = 0
    for f in fields:
        out[f.name] = data[off: off + f.size].copy() if f.vector else float(data[off])
        off += f.size
    return name, out


def header_of(msg: Float64MultiArray) -> tuple[int, int]:
    """(session, seq) without decoding the whole record."""
    d = msg.data
    if len(d) < len(HEADER) or not (d[0].is_integer() and d[1].is_integer()):  # (NaN, inf: no command of ours)
        return -1, -1
    return int(d[0]), int(d[1])


# ---- the record types ------------------------------------------------------------------------------
def uav_schemas() -> dict[str, Schema]:
    return {
        "reset": Schema("UAV_RESET", ["start_x", "start_y"]),
        "fly": Schema("UAV_FLY", ["option"]),
        "state": Schema("UAV_STATE", ["fingerprint", "cell_x", "cell_y", "energy", "energy_used", "collided",
                                      "landed", "energy_max", "move_cost", "hover_cost"]),
    }


class SlotBatch:
    """A record type that carries ``slots`` consecutive slots of one flight period in one message.

    Layout: the header (its ``slot`` = the first slot carried), the fields given once, ``slots``,
    then every per-slot field for all the slots, slot after slot (``signal_w[14]`` for 2 slots of 7
    nodes: slot 0's 7 values, then slot 1's).  The planner sends a period's splits in one
    FIELD_SPLIT and the node answers the M channels and the M outcomes in one record each: three
    messages per period instead of 3 M (real time sends one slot per message, ``slots`` = 1).
    """

    def __init__(self, name: str, once: Sequence[Field | str], per_slot: Sequence[Field | str]) -> None:
        self.name = name
        self.once = tuple(Field(f) if isinstance(f, str) else f for f in once)
        self.per_slot = tuple(Field(f) if isinstance(f, str) else f for f in per_slot)
        self.slots_index = len(HEADER) + sum(f.size for f in self.once)  # where ``slots`` is in the record
        self._schemas: dict[int, Schema] = {}

    def schema(self, slots: int) -> Schema:
        """The layout for ``slots`` slots (cached)."""
        k = int(slots)
        if k < 1:
            raise ProtocolError(f"{self.name}: a record carries at least 1 slot, got {slots!r}")
        if k not in self._schemas:
            self._schemas[k] = Schema(self.name, [*self.once, "slots", *(vec(f.name, f.size * k) for f in self.per_slot)])
        return self._schemas[k]

    def encode(self, header: Sequence[float], rows: Sequence[dict[str, Any]], **once: Any) -> Float64MultiArray:
        """A message with ``header``, the ``once`` fields and one row (per-slot field -> value) per slot."""
        stacked = {f.name: np.concatenate([np.asarray(r[f.name], dtype=np.float64).reshape(-1) for r in rows])
                   for f in self.per_slot}
        return self.schema(len(rows)).encode(header, slots=len(rows), **once, **stacked)

    def slots_of(self, msg: Float64MultiArray) -> int:
        """The ``slots`` field, read without decoding (ProtocolError if it is not a count >= 1)."""
        d = msg.data
        k = float(d[self.slots_index]) if len(d) > self.slots_index else float("nan")
        if not (k.is_integer() and k >= 1):
            raise ProtocolError(f"{self.name}: 'slots' must be a whole number >= 1, got {k!r}")
        return int(k)

    def decode(self, msg: Float64MultiArray) -> tuple[dict[str, Any], list[dict[str, Any]]]:
        """(header and once fields, one dict per slot): what :meth:`encode` was given."""
        rec = self.schema(self.slots_of(msg)).decode(msg)
        return rec, self.rows(rec)

    def rows(self, rec: dict[str, Any]) -> list[dict[str, Any]]:
        """The per-slot rows of a decoded record (also a :func:`read_record` one), each with the
        header, its own ``slot`` and the once fields.  A record without ``slots`` (recorded before
        records carried several slots) is one slot's row."""
        if "slots" not in rec:
            return [dict(rec)]
        k = int(rec["slots"])
        base = {name: v for name, v in rec.items() if name not in {f.name for f in self.per_slot} | {"slots"}}
        out = []
        for j in range(k):
            row = dict(base, slot=base["slot"] + j)
            for f in self.per_slot:
                v = rec[f.name][j * f.size: (j + 1) * f.size]
                row[f.name] = v.copy() if f.vector else float(v[0])
            out.append(row)
        return out


def field_schemas(num_nodes: int, num_jammers: int, size: int) -> dict[str, Schema | SlotBatch]:
    """The iot_field records; ``channel``, ``split`` and ``slot`` are :class:`SlotBatch` types."""
    i, j = num_nodes, num_jammers
    totals = [vec("remaining_mb", i), vec("collected_total_mb", i), vec("lost_total_mb", i),
              vec("generated_total_mb", i)]
    return {
        "reset": Schema("FIELD_RESET", ["seed"]),
        "episode": Schema("FIELD_EPISODE", ["fingerprint", vec("jammer_power_w", j), vec("jammer_beamwidth_rad", j),
                                            vec("jammer_layer", size * size), *totals]),
        "begin": Schema("FIELD_BEGIN", ["cell_x", "cell_y", "slots"]),
        "channel": SlotBatch("FIELD_CHANNEL", ["cell_x", "cell_y"],
                             [vec("signal_w", i), "interference_w", "noise_factor"]),
        "split": SlotBatch("FIELD_SPLIT", ["cell_x", "cell_y"], [vec("bandwidth_hz", i)]),
        "slot": SlotBatch("FIELD_SLOT", [], [vec("rate_bps", i), vec("collected_mb", i), vec("lost_mb", i),
                                             "nodes_at_capacity", *totals]),
    }


def mission_period_schema() -> Schema:
    return Schema("MISSION_PERIOD", ["option", "collided", "r_f", "r_up", "reward_total", "energy", "cell_x",
                                     "cell_y", "done", "landed", "crashed"])


def node_array(values: np.ndarray, label: str = "node") -> Float64MultiArray:
    """A per-node (1-D) Float64MultiArray with a labelled layout."""
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    msg = Float64MultiArray()
    msg.layout = MultiArrayLayout(dim=[MultiArrayDimension(label=label, size=v.size, stride=v.size)])
    msg.data = array.array("d", v.tobytes())
    return msg


def grid_array(values_yx: np.ndarray) -> Float64MultiArray:
    """A [y, x] map as a row-major Float64MultiArray (dims 'y', 'x'), exact float64."""
    v = np.ascontiguousarray(values_yx, dtype=np.float64)
    ny, nx = v.shape
    msg = Float64MultiArray()
    msg.layout = MultiArrayLayout(dim=[MultiArrayDimension(label="y", size=ny, stride=ny * nx),
                                       MultiArrayDimension(label="x", size=nx, stride=nx)])
    msg.data = array.array("d", v.tobytes())
    return msg


# ---- sim time ------------------------------------------------------------------------------------
class SimTime:
    """Sim time in integer ns: period n, slot m of an episode at ``base + n * T + m * T / M``."""

    def __init__(self, config: Config) -> None:
        self.slot_ns = int(round(config.slot_s * 1e9))
        self.slots_per_period = config.episode.slots_per_period
        self.period_ns = self.slot_ns * self.slots_per_period
        self.base_ns = 0

    def at(self, period: int, slot: int = 0) -> int:
        return self.base_ns + max(period, 0) * self.period_ns + slot * self.slot_ns

    def end_of(self, periods: int) -> int:
        """Sim time after ``periods`` complete flight periods of this episode."""
        return self.base_ns + periods * self.period_ns


def stamp_msg(stamp_ns: int):
    """builtin_interfaces/Time of a sim time in ns."""
    from builtin_interfaces.msg import Time

    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    return Time(sec=sec, nanosec=nsec)


def check_exact_int(value: int, what: str) -> int:
    value = int(value)
    if not -MAX_EXACT_INT < value < MAX_EXACT_INT:
        raise ValueError(f"{what} must be smaller than 2**53 in magnitude for the ROS backend, got {value}")
    return value
