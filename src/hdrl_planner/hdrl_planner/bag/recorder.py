"""The bag recorder node: ``python -m hdrl_planner.bag.recorder`` (or ``hdrl bag record``).

It polls the ROS graph (every ``--poll`` s, default 0.1) and subscribes, with ``raw=True``, to
every topic that has a publisher (or only the ``--topics`` given), and writes the CDR bytes as
they arrive into a rosbag2 directory (metadata version 9, storage mcap by default) with rosbags:
``runs/<timestamp>/bag`` unless ``--out`` / ``--run-dir`` say otherwise.

QoS: per topic, matched to the publishers seen when the topic is discovered (rosbag2's rule):
transient_local only if all publishers are (so a latched map published before the recorder
started is still recorded), best_effort if any publisher is; keep_last 1000.  The publishers'
offered profiles are stored in the bag (``offered_qos_profiles``), which replay uses.

Excluded by default: ``/rosout``, ``/parameter_events`` and hidden topics (a name component
starting with ``_``); ``--exclude REGEX`` adds more.

Pre-declared topics (``--preset hdrl``: every topic of :data:`hdrl_planner.ros.topics.TOPICS`, with
its type and QoS) are subscribed at start-up, before any publisher exists, so that a publisher
that appears later is matched in its first discovery round instead of at the next graph poll
(``hdrl bringup`` uses it).  Messages published before the match are still lost, and so is a
latched message whose publisher exits before the match (DDS discovery of a new process can take
seconds on a loaded machine): a publisher whose messages must all be in the bag has to wait,
before publishing, until the recorder's subscription (node ``hdrl_recorder``) is matched to it,
``pub.get_subscription_count()`` on the publisher's side.  The graph's nodes do so with
``extra_subscribers`` = 1 (``hdrl bringup`` sets it): the planner for its commands, /clock and
mission/*, uav_sim and iot_field for all their topics (``LockstepServer.wait_for_subscribers``).

Timestamps (``--stamp``):
  receive  (default) the time the message was received (DDS reception timestamp, system clock,
           ns since the epoch) -- what ``ros2 bag record`` writes without ``--use-sim-time``;
  sim      simulation time: ``header.stamp`` of messages whose first field is a std_msgs/Header,
           otherwise the latest ``/clock`` received (rosgraph_msgs/Clock), 0 before any /clock
           -- what ``ros2 bag record --use-sim-time`` writes, plus header stamps.  Use it when the
           graph runs on sim time (lockstep), so that bag time is mission time.
The mode is stored in the bag's custom_data (``hdrl.stamp``).

Writing as it goes (``--flush-period``, default 0.5 s): the pending MCAP chunk is closed and the
file flushed at least that often (and whenever a chunk reaches 1 MiB), so a recorder that is killed
leaves a bag whose MCAP file holds every message up to its last flush; ``hdrl bag info`` and
``hdrl bag replay`` read it (:mod:`hdrl_planner.bag.storage`; there is no metadata.yaml then, as
with ``ros2 bag record``).

SIGINT / SIGTERM stop it cleanly: it closes the bag (metadata.yaml written, MCAP summary
flushed) and prints one line: ``recorded N messages on K topics to DIR``.

A write that fails (disk full, file too large, I/O error) stops it at once: one ``recorder: error:``
line naming the bag and the error, exit status 1 (``hdrl bringup`` then fails too).  What was
flushed before stays readable.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import struct
import sys
import time
from collections.abc import Iterable, Sequence
from importlib import import_module
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import StoragePlugin, Writer

from hdrl_interfaces.rosenv import ros_env
from .qos import rclpy_to_rosbags, subscription_qos
from .reader import ensure_type, new_typestore

DEFAULT_EXCLUDE = (r"^/rosout$", r"^/parameter_events$")
STAMP_MODES = ("receive", "sim")
DEFAULT_NODE_NAME = "hdrl_recorder"


def message_class(msgtype: str):
    """rclpy message class of "pkg/msg/Type" (ImportError/AttributeError if not installed)."""
    pkg, kind, name = msgtype.split("/")
    return getattr(import_module(f"{pkg}.{kind}"), name)


def _cdr_stamp(raw: bytes) -> int:
    """ns of a builtin_interfaces/Time at the start of a CDR message (Header.stamp, Clock.clock)."""
    endian = "<" if raw[1] & 1 else ">"
    sec, nsec = struct.unpack_from(endian + "iI", raw, 4)
    return sec * 1_000_000_000 + nsec


def _hidden(topic: str) -> bool:
    return any(part.startswith("_") for part in topic.split("/") if part)


class Recorder:
    """Records topics of the graph into a rosbag2 bag (see the module docstring).

    The node is created in ``context`` (default: rclpy's default context, which must be
    initialised).  Spin ``self.node`` (the graph-poll timer and the subscriptions run in its
    callbacks) and call :meth:`close` at the end.
    """

    def __init__(self, bag_dir: str | os.PathLike, *, topics: Iterable[str] | None = None,
                 exclude: Sequence[str] = DEFAULT_EXCLUDE, storage: str = "mcap", stamp: str = "receive",
                 poll_period: float = 0.1, depth: int = 1000, node_name: str = DEFAULT_NODE_NAME,
                 declared: Sequence[tuple[str, str, Any]] = (), context=None, log=None,
                 flush_period: float = 0.5):
        import rclpy

        if stamp not in STAMP_MODES:
            raise ValueError(f"stamp must be one of {STAMP_MODES}, got {stamp!r}")
        self.bag_dir = Path(bag_dir)
        self.topics = None if topics is None else {t if t.startswith("/") else "/" + t for t in topics}
        self.exclude = [re.compile(x) for x in exclude]
        self.stamp = stamp
        self.depth = depth
        self._log = log or (lambda text: print(text, flush=True))
        self.typestore = new_typestore()
        self.counts: dict[str, int] = {}
        self.types: dict[str, str] = {}
        self._subs: dict[str, Any] = {}
        self._skipped: set[str] = set()
        self._sim_ns = 0
        self._closed = False
        self.failed: OSError | None = None  # the write error that stopped the recorder

        self.bag_dir.parent.mkdir(parents=True, exist_ok=True)
        plugin = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}[storage]
        self.writer = Writer(self.bag_dir, version=9, storage_plugin=plugin)
        self.writer.set_custom_data("hdrl.recorder", "hdrl_planner.bag.recorder")
        self.writer.set_custom_data("hdrl.stamp", stamp)
        self.writer.open()

        self.node = rclpy.create_node(node_name, context=context)
        if stamp == "sim":
            from rclpy.qos import qos_profile_sensor_data
            from rosgraph_msgs.msg import Clock

            self._clock_sub = self.node.create_subscription(
                Clock, "/clock", self._on_clock, qos_profile_sensor_data, raw=True)
        for topic, msgtype, qos in declared:
            self._subscribe(topic, [msgtype], qos_profiles=[qos])
        self.poll_graph()
        self._timer = self.node.create_timer(poll_period, self.poll_graph)
        self._flush_timer = self.node.create_timer(flush_period, self.flush) if flush_period > 0 else None

    # ---- discovery -----------------------------------------------------------------------------
    def wanted(self, topic: str) -> bool:
        if self.topics is not None:
            return topic in self.topics
        return not _hidden(topic) and not any(rx.search(topic) for rx in self.exclude)

    def poll_graph(self) -> None:
        if self._closed:
            return
        for topic, types in self.node.get_topic_names_and_types():
            if topic in self._subs or topic in self._skipped or not self.wanted(topic):
                continue
            infos = [i for i in self.node.get_publishers_info_by_topic(topic)
                     if i.node_name != self.node.get_name() or i.node_namespace != self.node.get_namespace()]
            if not infos:
                continue  # no publisher yet: QoS unknown, try again at the next poll
            self._subscribe(topic, types, [i.qos_profile for i in infos])

    def _subscribe(self, topic: str, types: Sequence[str], qos_profiles) -> None:
        """Subscribe (raw) and add the bag connection; ``qos_profiles``: the publishers' offers."""
        msgtype = types[0]
        if len(types) > 1:
            self._log(f"recorder: {topic} has several types {list(types)}; recording {msgtype} only")
        try:
            cls = message_class(msgtype)
        except (ImportError, AttributeError, ValueError):
            self._log(f"recorder: skipping {topic}: message type {msgtype} is not installed")
            self._skipped.add(topic)
            return
        if not ensure_type(self.typestore, msgtype):
            self._log(f"recorder: skipping {topic}: no definition of {msgtype} for the bag")
            self._skipped.add(topic)
            return
        offered = list(qos_profiles)
        conn = self.writer.add_connection(
            topic, msgtype, typestore=self.typestore, serialization_format="cdr",
            offered_qos_profiles=[rclpy_to_rosbags(q) for q in offered])
        header_first = self._header_first(msgtype)

        def on_msg(raw: bytes, info: dict) -> None:
            self._write(conn, topic, raw, info, header_first)

        self._subs[topic] = self.node.create_subscription(
            cls, topic, on_msg, subscription_qos(offered, self.depth), raw=True)
        self.counts[topic] = 0
        self.types[topic] = msgtype

    def _header_first(self, msgtype: str) -> bool:
        fields = self.typestore.fielddefs[msgtype][1]
        return bool(fields) and fields[0][1][1] == "std_msgs/msg/Header"

    # ---- writing -------------------------------------------------------------------------------
    def _on_clock(self, raw: bytes) -> None:
        self._sim_ns = _cdr_stamp(raw)

    def _write(self, conn, topic: str, raw: bytes, info: dict, header_first: bool) -> None:
        if self._closed or self.failed is not None:
            return
        if self.stamp == "receive":
            stamp = int(info.get("received_timestamp") or 0) or time.time_ns()
        elif header_first:
            stamp = _cdr_stamp(raw)
        elif topic == "/clock":
            stamp = self._sim_ns = _cdr_stamp(raw)
        else:
            stamp = self._sim_ns
        try:
            self.writer.write(conn, stamp, raw)
        except OSError as exc:
            self._fail(exc)
            return
        self.counts[topic] += 1

    def flush(self) -> None:
        """Close the pending chunk and flush the file: everything written so far survives a kill."""
        if self._closed or self.failed is not None:
            return
        try:
            flush_writer(self.writer)
        except OSError as exc:
            self._fail(exc)

    def _fail(self, exc: OSError) -> None:
        if self.failed is None:
            self.failed = exc
            self._log(f"recorder: error: cannot write the bag {self.bag_dir}: {exc.strerror or exc}; "
                      "stopping (what was flushed before stays readable)")

    def close(self) -> None:
        """Stop recording and close the bag (metadata.yaml written).  Idempotent.  After a write
        error the bag is left as flushed (no metadata.yaml, MCAP without its summary)."""
        if self._closed:
            return
        self._closed = True
        try:
            for sub in self._subs.values():
                self.node.destroy_subscription(sub)
            self.node.destroy_timer(self._timer)
            if self._flush_timer is not None:
                self.node.destroy_timer(self._flush_timer)
        finally:
            if self.failed is None:
                try:
                    self.writer.close()
                except OSError as exc:
                    self._fail(exc)
            if self.failed is not None:
                _abandon(self.writer)

    def destroy(self) -> None:
        self.close()
        self.node.destroy_node()

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())


def flush_writer(writer) -> None:
    """Write out what a rosbags Writer holds in memory: the pending MCAP chunk (closed early, when
    it has messages) and the file buffer; for sqlite3, a commit.  OSError when the disk refuses.
    (rosbags 0.11.9 keeps a chunk in memory until it reaches 1 MiB and flushes only at close.)"""
    storage = writer.storage
    if storage is None:
        return
    chunk = getattr(storage, "chunk", None)
    if chunk is not None and getattr(chunk, "msgs", None):
        storage.close_chunk()
    bio = getattr(storage, "bio", None)
    if bio is not None:
        bio.flush()
    conn = getattr(storage, "conn", None)
    if conn is not None:
        conn.commit()


def _abandon(writer) -> None:
    """After a write error: release the file without writing more (no summary, no metadata.yaml)."""
    storage, writer.storage = writer.storage, None
    bio = getattr(storage, "bio", None)
    if bio is not None:
        try:
            bio.close()  # flushes what it can; the rest of the buffer is lost
        except OSError:
            pass
    elif storage is not None:
        try:
            storage.abort()
        except Exception:  # noqa: BLE001
            pass
    tmp = writer.metapath.with_suffix(".yaml.tmp")
    try:
        tmp.unlink()
    except OSError:
        pass


# ---- presets ------------------------------------------------------------------------------------
def hdrl_topics() -> list[tuple[str, str, Any]]:
    """(absolute topic, type, QoS) of every topic of this project's graph (root namespace)."""
    from hdrl_interfaces import topics as T

    return [(spec.name if spec.name.startswith("/") else "/" + spec.name, spec.type_name, spec.qos)
            for spec in T.TOPICS]


PRESETS = {"hdrl": hdrl_topics}


# ---- process entry point -----------------------------------------------------------------------
def default_bag_dir(run_dir: str | os.PathLike | None = None, runs_root: str | os.PathLike = "runs") -> Path:
    """``<run_dir>/bag``; without run_dir a new ``runs/<timestamp>/bag``."""
    if run_dir is None:
        from ..ros.supervisor import make_run_dir

        run_dir = make_run_dir(runs_root)
    return Path(run_dir) / "bag"


def build_parser(prog: str = "python -m hdrl_planner.bag.recorder") -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(p)
    return p


def add_arguments(p: argparse.ArgumentParser) -> None:
    where = p.add_mutually_exclusive_group()
    where.add_argument("--out", "-o", default=None, help="bag directory to create (must not exist)")
    where.add_argument("--run-dir", default=None, help="record into RUN_DIR/bag")
    p.add_argument("--topics", nargs="+", default=None, metavar="TOPIC",
                   help="record only these topics (default: all, see --exclude)")
    p.add_argument("--exclude", action="append", default=[], metavar="REGEX",
                   help="also skip topics matching REGEX (repeatable; /rosout and /parameter_events "
                        "are always skipped unless named in --topics)")
    p.add_argument("--preset", choices=sorted(PRESETS), default=None,
                   help="subscribe to a known topic set at start-up (hdrl: hdrl_planner.ros.topics.TOPICS)")
    p.add_argument("--storage", default="mcap", choices=("mcap", "sqlite3"))
    p.add_argument("--stamp", default="receive", choices=STAMP_MODES,
                   help="message timestamps: receive time (default) or sim time (header.stamp, /clock)")
    p.add_argument("--poll", type=float, default=0.1, help="graph polling period in s (default 0.1)")
    p.add_argument("--flush-period", type=float, default=0.5, metavar="S",
                   help="close the MCAP chunk and flush the file at least every S seconds, so that a killed "
                        "recorder leaves a readable bag (default 0.5; 0: only at 1 MiB chunks and at the end)")
    p.add_argument("--max-duration", type=float, default=0.0, help="stop after this many s (0: never)")
    p.add_argument("--node-name", default=DEFAULT_NODE_NAME)
    p.add_argument("--domain-id", type=int, default=None, help="ROS_DOMAIN_ID (default: inherited)")


def record(args) -> int:
    """Run the recorder until SIGINT/SIGTERM (or --max-duration); args from :func:`add_arguments`."""
    ros_env(domain_id=args.domain_id)  # discovery range (LOCALHOST unless the user set one), before rclpy.init
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    bag_dir = Path(args.out) if args.out else default_bag_dir(args.run_dir)
    if bag_dir.exists():
        print(f"error: {bag_dir} exists already; the recorder never overwrites a bag", file=sys.stderr)
        return 2
    stop = {"signal": None}

    def on_signal(signum, frame):
        stop["signal"] = signal.Signals(signum).name

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    ros_args = getattr(args, "ros_args", None)
    rclpy.init(args=ros_args, signal_handler_options=SignalHandlerOptions.NO)
    rec = None
    try:
        rec = Recorder(bag_dir, topics=args.topics, exclude=[*DEFAULT_EXCLUDE, *args.exclude],
                       storage=args.storage, stamp=args.stamp, poll_period=args.poll,
                       node_name=args.node_name, flush_period=getattr(args, "flush_period", 0.5),
                       declared=PRESETS[args.preset]() if getattr(args, "preset", None) else ())
        rec.flush()  # the MCAP header is on disk from the start
        print(f"recording to {bag_dir}", flush=True)
        t_end = time.monotonic() + args.max_duration if args.max_duration > 0 else None
        while stop["signal"] is None and rec.failed is None and (t_end is None or time.monotonic() < t_end):
            rclpy.spin_once(rec.node, timeout_sec=0.05)
        # Drain what DDS already delivered before closing: until 0.2 s pass with no message (at most 2 s).
        drain_end = time.monotonic() + 2.0
        quiet_since = time.monotonic()
        while rec.failed is None and time.monotonic() < drain_end and time.monotonic() - quiet_since < 0.2:
            before = rec.message_count
            rclpy.spin_once(rec.node, timeout_sec=0.02)
            if rec.message_count != before:
                quiet_since = time.monotonic()
    except OSError as exc:  # the bag directory or its first bytes cannot be written
        print(f"recorder: error: cannot write the bag {bag_dir}: {exc.strerror or exc}", file=sys.stderr, flush=True)
        return 1
    finally:
        if rec is not None:
            rec.destroy()
            if rec.failed is None:
                print(f"recorded {rec.message_count} messages on {len(rec.counts)} topics to {bag_dir}",
                      flush=True)
        rclpy.try_shutdown()
        for s, h in old.items():
            signal.signal(s, h)
    return 1 if rec is not None and rec.failed is not None else 0


def main(argv: Sequence[str] | None = None) -> int:
    from rclpy.utilities import remove_ros_args

    argv = list(sys.argv if argv is None else ["recorder", *argv])
    args = build_parser().parse_args(remove_ros_args(argv)[1:])
    args.ros_args = argv
    return record(args)


if __name__ == "__main__":
    sys.exit(main())
