"""The lockstep protocol: record layouts, sim time, and the scenario/config fingerprint.

Records
-------
Every lockstep command and reply is a ``std_msgs/Float64MultiArray`` *record*: a flat (1-D)
float64 vector with one layout dimension whose ``label`` names the record type and its fields in
order, e.g. ``"FIELD_SPLIT: session seq stamp_ns period slot cell_x cell_y
bandwidth_hz[7]"`` (``name[n]`` = a vector of n values, plain ``name`` = one scalar); ``size`` =
``stride`` = number of values, ``data_offset`` = 0.  :func:`read_record` decodes any record from
its label.  Integers (seq, cells, counts, seeds < 2**53) are exact in float64, and float64 values
go through DDS unchanged, so a ROS episode equals the in-process one bit for bit.

Every record starts with the same header::

    session   random id of the client (a new client takes over a node with its first reset)
    seq       command number, increasing within a session; the reply repeats it
    stamp_ns  sim time of the (period, slot) the command belongs to, ns
    period    0-based flight period of the episode (-1 at reset)
    slot      0-based slot of the period

A node answers each command once, on its reply topic, with the command's header.  (A
``FIELD_BEGIN`` for ``slots`` slots is answered with that many ``FIELD_CHANNEL`` records, each
carrying in ``slot`` the slot whose channel it is.)  A command whose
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
    if len(d) < len(HEADER):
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


def field_schemas(num_nodes: int, num_jammers: int, size: int) -> dict[str, Schema]:
    i, j = num_nodes, num_jammers
    totals = [vec("remaining_mb", i), vec("collected_total_mb", i), vec("lost_total_mb", i),
              vec("generated_total_mb", i)]
    return {
        "reset": Schema("FIELD_RESET", ["seed"]),
        "episode": Schema("FIELD_EPISODE", ["fingerprint", vec("jammer_power_w", j), vec("jammer_beamwidth_rad", j),
                                            vec("jammer_layer", size * size), *totals]),
        "begin": Schema("FIELD_BEGIN", ["cell_x", "cell_y", "slots"]),
        "channel": Schema("FIELD_CHANNEL", ["cell_x", "cell_y", vec("signal_w", i), "interference_w",
                                            "noise_factor"]),
        "split": Schema("FIELD_SPLIT", ["cell_x", "cell_y", vec("bandwidth_hz", i)]),
        "slot": Schema("FIELD_SLOT", [vec("rate_bps", i), vec("collected_mb", i), vec("lost_mb", i),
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
