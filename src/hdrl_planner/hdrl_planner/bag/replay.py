"""``hdrl bag replay``: republish a bag's raw messages on their topics, paced by their timestamps.

:func:`republish` is generic (any bag).  The mission-specific part of ``hdrl bag replay RUN
--plot out.png`` -- recomputing the mission summary from the recorded node topics and drawing it --
needs the node topic semantics and is left to the integrator: see :func:`recompute_summary` and
:func:`plot_replay` (TODO hooks, they raise NotImplementedError until written).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import Reader

from .qos import publisher_qos
from .reader import resolve_bag_dir


def republish(bag_dir: str | os.PathLike, rate: float = 1.0, topics: Iterable[str] | None = None, *,
              node=None, wait_for_subscribers: float = 0.0, min_subscribers: int = 1,
              clock: Callable[[], float] = time.monotonic, sleep: Callable[[float], None] = time.sleep,
              should_stop: Callable[[], bool] | None = None) -> dict[str, int]:
    """Publish every message of ``bag_dir`` (bag or run directory) as raw CDR bytes on its topic.

    rate:    playback speed (1.0 = as recorded, 2.0 = twice as fast, 0 or inf = as fast as possible);
             message k goes out at (t_k - t_0) / rate after the start.
    topics:  only these topics (default all).
    node:    an rclpy node to publish from (default: a new node ``hdrl_replay`` in rclpy's default
             context, which must be initialised; destroyed at the end).
    wait_for_subscribers: before the first message, wait up to this many seconds until every
             publisher has ``min_subscribers`` subscriptions (otherwise early messages of
             volatile topics go nowhere).
    should_stop: polled between messages; True ends the replay early.

    Publishers use the recorded durability/reliability (transient_local stays latched).
    Returns {topic: messages published}.
    """
    import rclpy

    from .recorder import message_class

    path = resolve_bag_dir(bag_dir)
    topics = None if topics is None else set(topics)
    own_node = node is None
    if own_node:
        node = rclpy.create_node("hdrl_replay")
    counts: dict[str, int] = {}
    try:
        with Reader(path) as reader:
            conns = [c for c in reader.connections if topics is None or c.topic in topics]
            if topics is not None:
                missing = topics - {c.topic for c in conns}
                if missing:
                    from .reader import BagError

                    raise BagError(f"{path}: no topic(s) {', '.join(sorted(missing))}")
            pubs: dict[int, Any] = {}
            by_topic: dict[str, Any] = {}
            for c in conns:
                if c.topic not in by_topic:
                    by_topic[c.topic] = node.create_publisher(
                        message_class(c.msgtype), c.topic,
                        publisher_qos(list(getattr(c.ext, "offered_qos_profiles", []))))
                pubs[c.id] = by_topic[c.topic]
                counts.setdefault(c.topic, 0)
            if wait_for_subscribers > 0 and by_topic:
                deadline = clock() + wait_for_subscribers
                while clock() < deadline and any(
                        p.get_subscription_count() < min_subscribers for p in by_topic.values()):
                    sleep(0.02)
            fast = not rate or rate == float("inf")
            t0_bag = t0_wall = None
            for conn, timestamp, raw in reader.messages(connections=conns):
                if should_stop is not None and should_stop():
                    break
                if t0_bag is None:
                    t0_bag, t0_wall = timestamp, clock()
                if not fast:
                    due = t0_wall + (timestamp - t0_bag) / 1e9 / rate
                    delay = due - clock()
                    if delay > 0:
                        sleep(delay)
                pubs[conn.id].publish(bytes(raw))
                counts[conn.topic] += 1
    finally:
        if own_node:
            node.destroy_node()
    return counts


# ---- TODO hooks for the integrator (mission semantics) -----------------------------------------
def recompute_summary(bag_dir: str | os.PathLike) -> dict[str, Any]:
    """TODO(integrator): the mission summary (same keys as ``hdrl episode --json``) recomputed from
    the recorded node topics of ``bag_dir`` (use :func:`hdrl_planner.bag.reader.iter_messages`)."""
    raise NotImplementedError(
        "hdrl bag replay --plot: recomputing the mission summary from a bag is not implemented yet "
        "(hook hdrl_planner.bag.replay.recompute_summary, needs the node topics)")


def plot_replay(bag_dir: str | os.PathLike, out: str | os.PathLike) -> Path:
    """TODO(integrator): draw the Fig. 7 row of the recorded mission into ``out`` (PNG) using
    :func:`recompute_summary` and the recorded trajectory / bandwidth topics."""
    raise NotImplementedError(
        "hdrl bag replay --plot is not implemented yet (hook hdrl_planner.bag.replay.plot_replay, "
        "needs the node topics)")
