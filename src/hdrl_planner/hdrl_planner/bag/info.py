"""``hdrl bag info RUN``: what a bag holds (RUN = a run directory or a bag directory)."""

from __future__ import annotations

import datetime as _dt
import os
from pathlib import Path
from typing import Any

from rosbags.rosbag2 import Reader

from .reader import resolve_bag_dir

_NO_MESSAGES = 2**63 - 1  # rosbags' start time of an empty bag


def _iso(ns: int | None) -> str | None:
    if ns is None:
        return None
    return _dt.datetime.fromtimestamp(ns / 1e9, tz=_dt.timezone.utc).isoformat(timespec="milliseconds")


def bag_info(path: str | os.PathLike) -> dict[str, Any]:
    """Summary of a bag as a JSON-able dict.

    Keys: path, storage, version, ros_distro, custom_data, message_count, start_ns, end_ns
    (the last message's timestamp; both None when empty), duration_s, start_time, end_time
    (ISO 8601 UTC, meaningful for receive-time bags), topics: [{name, type, message_count,
    durability, reliability}] sorted by name.
    """
    import yaml

    bag_dir = resolve_bag_dir(path)
    meta = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    with Reader(bag_dir) as reader:
        count = reader.message_count
        start = reader.start_time if count and reader.start_time != _NO_MESSAGES else None
        end = reader.end_time - 1 if start is not None else None  # rosbags: end = last + 1 ns
        topics = []
        for name, info in sorted(reader.topics.items()):
            qos = [q for c in info.connections for q in getattr(c.ext, "offered_qos_profiles", [])]
            topics.append({
                "name": name,
                "type": info.msgtype,
                "message_count": int(info.msgcount),
                "durability": sorted({q.durability.name.lower() for q in qos}),
                "reliability": sorted({q.reliability.name.lower() for q in qos}),
            })
    return {
        "path": str(bag_dir),
        "storage": meta.get("storage_identifier"),
        "version": meta.get("version"),
        "ros_distro": meta.get("ros_distro"),
        "custom_data": meta.get("custom_data") or {},
        "message_count": int(count),
        "start_ns": start,
        "end_ns": end,
        "duration_s": (end - start) / 1e9 if start is not None else 0.0,
        "start_time": _iso(start) if start is not None else None,
        "end_time": _iso(end) if end is not None else None,
        "topics": topics,
    }


def format_info(info: dict[str, Any]) -> str:
    """The human-readable ``hdrl bag info`` text."""
    stamp = info["custom_data"].get("hdrl.stamp", "receive")
    lines = [
        f"bag:       {info['path']}",
        f"storage:   {info['storage']} (rosbag2 metadata version {info['version']})",
        f"messages:  {info['message_count']}",
        f"duration:  {info['duration_s']:.3f} s",
    ]
    if info["start_ns"] is not None:
        if stamp == "sim":
            lines += [f"start:     {info['start_ns'] / 1e9:.3f} s (sim time)",
                      f"end:       {info['end_ns'] / 1e9:.3f} s (sim time)"]
        else:
            lines += [f"start:     {info['start_time']} ({info['start_ns']} ns)",
                      f"end:       {info['end_time']} ({info['end_ns']} ns)"]
    if not info["topics"]:
        lines.append("topics:    none")
    else:
        width = max(len(t["name"]) for t in info["topics"])
        twidth = max(len(t["type"] or "?") for t in info["topics"])
        lines.append(f"topics:    {len(info['topics'])}")
        for t in info["topics"]:
            latched = "  (transient_local)" if t["durability"] == ["transient_local"] else ""
            lines.append(f"  {t['name']:<{width}}  {t['type'] or '?':<{twidth}}  {t['message_count']:>8} msgs{latched}")
    return "\n".join(lines)


def find_bag(path: str | os.PathLike) -> Path:
    """Alias of :func:`hdrl_planner.bag.reader.resolve_bag_dir`."""
    return resolve_bag_dir(path)
