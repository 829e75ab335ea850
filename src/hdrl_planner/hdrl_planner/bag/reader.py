"""Reading bags: resolve a run/bag directory, decode messages with rosbags' Jazzy typestore.

    from hdrl_planner.bag.reader import iter_messages, read_topic
    for m in iter_messages("runs/20260101-120000", topics=["/uav/pose"]):
        print(m.topic, m.timestamp, m.msg.pose.position.x)

Decoded messages are rosbags dataclasses with the ROS field names (``msg.header.stamp.sec``...),
not rclpy message objects.  Types outside the Jazzy store are registered from the definitions
stored in the bag.
"""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rosbags.interfaces import MessageDefinitionFormat
from rosbags.typesys import Stores, get_types_from_idl, get_types_from_msg, get_typestore

from .storage import BagError, OpenBag
from .storage import open_bag as _open_bag

__all__ = ["BagError", "BagMessage", "OpenBag", "iter_messages", "open_bag", "read_topic", "resolve_bag_dir",
           "topic_types"]


def resolve_bag_dir(path: str | os.PathLike) -> Path:
    """A rosbag2 directory from a bag directory or a run directory (one with ``bag/``).

    A directory with ``*.mcap`` files but no metadata.yaml (a recorder that did not stop cleanly)
    is a bag directory too: :func:`open_bag` reads its MCAP files directly.
    """
    path = Path(path)
    if (path / "metadata.yaml").is_file():
        return path
    if (path / "bag" / "metadata.yaml").is_file():
        return path / "bag"
    if not path.exists():
        raise BagError(f"{path}: no such run or bag directory")
    if path.is_file():
        raise BagError(f"{path}: a file; give the bag directory (the one with metadata.yaml) or the run directory")
    if any(path.glob("*.mcap")):
        return path
    if (path / "bag").is_dir():
        if any((path / "bag").glob("*.mcap")):
            return path / "bag"
        raise BagError(f"{path / 'bag'}: no metadata.yaml and no .mcap file (the recorder wrote nothing)")
    raise BagError(f"{path}: not a bag directory (no metadata.yaml) nor a run directory (no bag/)")


def open_bag(path: str | os.PathLike) -> OpenBag:
    """The bag of a run or bag directory, opened (see :mod:`hdrl_planner.bag.storage`: damaged
    bags are read as far as they go, with :attr:`OpenBag.problems` saying what is wrong)."""
    return _open_bag(resolve_bag_dir(path))


@functools.lru_cache(maxsize=1)
def _jazzy():
    return get_typestore(Stores.ROS2_JAZZY)


def new_typestore():
    """A fresh Jazzy typestore (own copy: registering types does not leak between bags)."""
    return get_typestore(Stores.ROS2_JAZZY)


def _share_dirs() -> list[Path]:
    dirs = [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    dirs.append(Path(sys.prefix) / "share")
    return dirs


def ensure_type(typestore, msgtype: str) -> bool:
    """Make sure ``msgtype`` (e.g. "std_msgs/msg/String") is in ``typestore``; look for its .msg
    file in the ament share directories otherwise.  Returns False if it cannot be found."""
    if msgtype in typestore.fielddefs:
        return True
    pkg, _, name = msgtype.partition("/msg/")
    for share in _share_dirs():
        msg_file = share / pkg / "msg" / f"{name}.msg"
        if msg_file.is_file():
            try:
                typestore.register(get_types_from_msg(msg_file.read_text(), msgtype))
                return msgtype in typestore.fielddefs
            except Exception:  # noqa: BLE001 - a broken definition only means "cannot record"
                return False
    return False


def typestore_for(reader):
    """A typestore that can decode every connection of an open reader."""
    store = None
    for conn in reader.connections:
        if conn.msgtype in _jazzy().fielddefs:
            continue
        store = store or new_typestore()
        if conn.msgtype in store.fielddefs:
            continue
        if conn.msgdef.format == MessageDefinitionFormat.MSG and conn.msgdef.data:
            store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        elif conn.msgdef.format == MessageDefinitionFormat.IDL and conn.msgdef.data:
            store.register(get_types_from_idl(conn.msgdef.data))
        else:
            ensure_type(store, conn.msgtype)
    return store or _jazzy()


@dataclass(frozen=True)
class BagMessage:
    topic: str
    msgtype: str
    timestamp: int          # ns, as recorded (see hdrl_planner.bag.recorder: receive or sim time)
    raw: bytes              # CDR bytes as received
    msg: Any = None         # decoded (rosbags dataclass) when decode=True


def iter_messages(path: str | os.PathLike, topics: Iterable[str] | None = None, *, decode: bool = True,
                  start: int | None = None, stop: int | None = None) -> Iterator[BagMessage]:
    """Messages of a bag (or run directory), in timestamp order, optionally only ``topics``.

    Unknown topic names raise BagError listing the bag's topics.
    """
    bag_dir = resolve_bag_dir(path)
    with _open_bag(bag_dir) as reader:
        conns = reader.connections
        if topics is not None:
            wanted = set(topics)
            missing = wanted - {c.topic for c in conns}
            if missing:
                have = ", ".join(sorted({c.topic for c in conns})) or "none"
                raise BagError(f"{bag_dir}: no topic(s) {', '.join(sorted(missing))} (topics: {have})")
            conns = [c for c in conns if c.topic in wanted]
            if not conns:
                return
        store = typestore_for(reader) if decode else None
        for conn, timestamp, raw in reader.messages(connections=conns, start=start, stop=stop):
            msg = store.deserialize_cdr(raw, conn.msgtype) if store is not None else None
            yield BagMessage(conn.topic, conn.msgtype, timestamp, bytes(raw), msg)


def read_topic(path: str | os.PathLike, topic: str) -> list[tuple[int, Any]]:
    """[(timestamp_ns, decoded message)] of one topic."""
    return [(m.timestamp, m.msg) for m in iter_messages(path, [topic])]


def topic_types(path: str | os.PathLike) -> dict[str, str]:
    """topic -> message type of a bag."""
    with open_bag(path) as reader:
        return {c.topic: c.msgtype for c in reader.connections}


def offered_qos(path: str | os.PathLike) -> dict[str, list]:
    """topic -> the rosbags Qos profiles its publishers offered when recorded."""
    with open_bag(path) as reader:
        out: dict[str, list] = {}
        for c in reader.connections:
            out.setdefault(c.topic, []).extend(getattr(c.ext, "offered_qos_profiles", []))
        return out
