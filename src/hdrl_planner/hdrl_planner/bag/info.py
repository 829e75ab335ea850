"""``hdrl bag info RUN``: what a bag holds (RUN = a run directory or a bag directory)."""

from __future__ import annotations

import datetime as _dt
import os
from pathlib import Path
from typing import Any

from .reader import open_bag, resolve_bag_dir


def _iso(ns: int | None) -> str | None:
    if ns is None:
        return None
    return _dt.datetime.fromtimestamp(ns / 1e9, tz=_dt.timezone.utc).isoformat(timespec="milliseconds")


def bag_info(path: str | os.PathLike) -> dict[str, Any]:
    """Summary of a bag as a JSON-able dict.

    Keys: path, storage, version, ros_distro, custom_data, message_count, start_ns, end_ns
    (the last message's timestamp; both None when empty), duration_s, start_time, end_time
    (ISO 8601 UTC, meaningful for receive-time bags), topics: [{name, type, message_count,
    durability, reliability}] sorted by name, problems: what is wrong with a damaged bag (one
    line each; [] when it was closed cleanly), whose readable part the rest describes.
    BagError when it cannot be read at all.
    """
    with open_bag(path) as bag:
        meta = bag.metadata
        start, end = bag.start_time, bag.end_time
        topics = []
        for name, conns in sorted(bag.topics.items()):
            qos = [q for c in conns for q in getattr(c.ext, "offered_qos_profiles", [])]
            types = {c.msgtype for c in conns}
            topics.append({
                "name": name,
                "type": types.pop() if len(types) == 1 else None,
                "message_count": int(sum(c.msgcount for c in conns)),
                "durability": sorted({q.durability.name.lower() for q in qos}),
                "reliability": sorted({q.reliability.name.lower() for q in qos}),
            })
        return {
            "path": str(bag.path),
            "storage": meta.get("storage_identifier", bag.storage),
            "version": meta.get("version"),
            "ros_distro": meta.get("ros_distro"),
            "custom_data": bag.custom_data,
            "message_count": int(bag.message_count),
            "start_ns": start,
            "end_ns": end,
            "duration_s": (end - start) / 1e9 if start is not None else 0.0,
            "start_time": _iso(start) if start is not None else None,
            "end_time": _iso(end) if end is not None else None,
            "topics": topics,
            "problems": list(bag.problems),
        }


def format_info(info: dict[str, Any]) -> str:
    """The human-readable ``hdrl bag info`` text."""
    stamp = info["custom_data"].get("hdrl.stamp", "receive")
    lines = [
        f"bag:       {info['path']}",
        f"storage:   {info['storage']} " + (f"(rosbag2 metadata version {info['version']})"
                                            if info["version"] is not None else "(no metadata.yaml)"),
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
    lines += [f"damaged:   {p}" for p in info.get("problems", [])]
    return "\n".join(lines)


def find_bag(path: str | os.PathLike) -> Path:
    """Alias of :func:`hdrl_planner.bag.reader.resolve_bag_dir`."""
    return resolve_bag_dir(path)
