"""``hdrl bag replay``: republish a bag's raw messages, or rebuild the recorded mission from it.

:func:`republish` is generic (any bag): every message goes out again on its topic, paced by the
recorded timestamps.

The mission part (``hdrl bag replay RUN [--json] [--plot out.png]``) needs no ROS graph, only the
recorded topics (:data:`hdrl_interfaces.topics.REPLAY_TOPICS`, names with or without a namespace):

* :func:`recompute_summaries` / :func:`recompute_summary`: ``MissionSim.summary()`` of every
  recorded episode, recomputed by :func:`hdrl_planner.ros.replay_summary.summaries_from_messages`
  (MissionSim driven again with the recorded flight options and bandwidth splits, the recorded
  node replies standing in for the nodes) -- bit for bit the planner's summary;
* :func:`recorded_summaries`: what the planner published on ``mission/summary`` (to compare with);
* :func:`replay_trace`: the Fig. 7 data of an episode from the recorded topics alone -- the scenario
  from ``mission/episode``, the flown cells from ``uav/state`` (reset, then one per flight period),
  the cumulative collected data per slot from ``iot_field/slot`` and the bandwidth ratio per slot
  from ``iot_field/cmd/split`` -- the arrays :class:`hdrl_planner.runner.EpisodeTrace` gives;
* :func:`plot_replay`: :func:`hdrl_planner.plotting.plot_episode` of that trace.
"""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from .qos import publisher_qos
from .reader import open_bag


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

    topics = None if topics is None else set(topics)
    own_node = node is None
    if own_node:
        node = rclpy.create_node("hdrl_replay")
    counts: dict[str, int] = {}
    try:
        with open_bag(bag_dir) as reader:
            path = reader.path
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


# ---- the recorded mission ---------------------------------------------------------------------
@functools.cache
def mission_topics() -> tuple[str, ...]:
    """The relative names of the topics the mission replay reads: the one list,
    :data:`hdrl_interfaces.topics.REPLAY_TOPICS` (imported here, not at module level: the topic table
    imports rclpy's QoS and the message types, and bag/ is ROS-free)."""
    from hdrl_interfaces.topics import REPLAY_TOPICS

    return tuple(t.name for t in REPLAY_TOPICS)


@functools.cache
def _needed_topics() -> tuple[str, ...]:
    """The replay topics without which a bag holds no mission (:data:`~hdrl_interfaces.topics.REPLAY_INPUTS`)."""
    from hdrl_interfaces.topics import REPLAY_INPUTS

    return tuple(t.name for t in REPLAY_INPUTS)


def _topic_key(topic: str) -> str | None:
    """The relative topic name of :func:`mission_topics` that ``topic`` (maybe namespaced) is."""
    for name in mission_topics():
        if topic.lstrip("/") == name or topic.endswith("/" + name):
            return name
    return None


def mission_messages(bag_dir: str | os.PathLike) -> list[tuple[str, Any]]:
    """(bag topic, decoded message) of the mission topics, in bag order (only those are decoded)."""
    from .reader import iter_messages, topic_types

    topics = [t for t in topic_types(bag_dir) if _topic_key(t) is not None]
    if not topics:
        return []
    return [(m.topic, m.msg) for m in iter_messages(bag_dir, topics)]


def _check_present(bag_dir, messages) -> None:
    from ..ros.replay_summary import ReplayError

    have = {_topic_key(t) for t, _ in messages}
    missing = [t for t in _needed_topics() if t not in have]
    if missing:
        raise ReplayError(f"{bag_dir}: no recorded mission: no messages on {', '.join(missing)} "
                          "(record the planner's graph, e.g. with hdrl bringup)")


def recompute_summaries(bag_dir: str | os.PathLike, messages=None, incomplete: list | None = None
                        ) -> list[dict[str, Any]]:
    """``MissionSim.summary()`` of every complete episode recorded in ``bag_dir``, in order.

    Raises :class:`hdrl_planner.ros.replay_summary.ReplayError` naming what is missing.  An episode
    whose recording ends early (killed recorder, aborted mission) goes to ``incomplete`` (a list of
    :class:`~hdrl_planner.ros.replay_summary.IncompleteEpisode`) when given, else raises.
    """
    from ..ros.replay_summary import summaries_from_messages

    messages = mission_messages(bag_dir) if messages is None else messages
    _check_present(bag_dir, messages)
    return summaries_from_messages(messages, incomplete)


def recorded_summaries(bag_dir: str | os.PathLike, messages=None) -> list[str]:
    """The JSON texts published on ``mission/summary`` (the planner's own summaries), in order."""
    from hdrl_interfaces.topics import MISSION_SUMMARY

    messages = mission_messages(bag_dir) if messages is None else messages
    return [msg.data for t, msg in messages if _topic_key(t) == MISSION_SUMMARY.name]


def pick_episode(items: list, episode: int | None, what: str):
    """``items[episode]`` (default: the last one), or a ReplayError saying how many there are."""
    from ..ros.replay_summary import ReplayError

    if not items:
        raise ReplayError(f"no complete {what} recorded")
    if episode is None:
        return items[-1]
    try:
        return items[episode]
    except IndexError:
        raise ReplayError(f"episode {episode}: the bag holds {len(items)} {what}(s)") from None


def recompute_summary(bag_dir: str | os.PathLike, episode: int | None = None) -> dict[str, Any]:
    """The mission summary (same keys and values as ``hdrl episode --json``) recomputed from the
    recorded node topics of ``bag_dir``: episode ``episode`` (0-based; default: the last one)."""
    return pick_episode(recompute_summaries(bag_dir), episode, "episode")


@dataclass
class ReplayTrace:
    """One recorded episode: its scenario and the Fig. 7 arrays (as ``EpisodeTrace.arrays()``)."""

    setup: dict[str, Any]              # the mission/episode JSON (scenario, config, seed, start, ...)
    scenario: Any                      # hdrl_planner.scenario.Scenario rebuilt from it
    config: Any                        # hdrl_planner.config.Config rebuilt from it
    cells: np.ndarray                  # [N + 1, 2]: start cell, then the cell after each flight period
    cumulative_collected_mb: np.ndarray  # [slots, I]
    bandwidth_ratio: np.ndarray        # [slots, I], each row sums to 1

    def arrays(self) -> dict[str, np.ndarray]:
        return {"cells": self.cells, "cumulative_collected_mb": self.cumulative_collected_mb,
                "bandwidth_ratio": self.bandwidth_ratio}


def replay_trace(bag_dir: str | os.PathLike, episode: int | None = None, messages=None) -> ReplayTrace:
    """The Fig. 7 data of recorded episode ``episode`` (default: the last), from the bag alone: the
    same replay through MissionSim that recomputes the summary records it (one pass, one pairing of
    commands and replies, in :func:`hdrl_planner.ros.replay_summary.replay_episodes`)."""
    from ..ros.replay_summary import replay_episodes

    messages = mission_messages(bag_dir) if messages is None else messages
    _check_present(bag_dir, messages)
    e = pick_episode(replay_episodes(messages, []), episode, "episode")
    a = e.trace.arrays()
    return ReplayTrace(e.setup, e.scenario, e.config, a["cells"], a["cumulative_collected_mb"], a["bandwidth_ratio"])


def plot_replay(bag_dir: str | os.PathLike, out: str | os.PathLike, episode: int | None = None,
                summary: dict[str, Any] | None = None) -> Path:
    """Draw the Fig. 7 row of a recorded episode into ``out`` (PNG), from the recorded topics alone
    (:func:`replay_trace`; the title from :func:`recompute_summary` unless ``summary`` is given)."""
    from ..plotting import plot_episode

    messages = mission_messages(bag_dir)
    trace = replay_trace(bag_dir, episode, messages)
    if summary is None:
        summary = pick_episode(recompute_summaries(bag_dir, messages, []), episode, "episode")
    sc = trace.scenario
    title = (f"{sc.name}, seed {trace.setup['seed']} (replayed from the bag): reward {summary['reward']:.1f}, "
             f"collected {summary['collected_mb']:.1f} Mb")
    return plot_episode(sc.world, sc.node_cells, sc.jammer_cells, trace.cells, trace.cumulative_collected_mb,
                        trace.bandwidth_ratio, out, title)
