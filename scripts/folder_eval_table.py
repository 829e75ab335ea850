#!/usr/bin/env python3
"""A markdown table of ``hdrl eval --scenario FOLDER --json`` files: per model, the mean reward over
the folder's layouts, the layouts where it is at least greedy, at least 95% of the oracle and never
crashes (the generalisation criterion, ``hdrl_planner.layouts.generalisation_misses``), and greedy's
and the oracle's means.

    python scripts/folder_eval_table.py NAME=FILE.json [NAME=FILE.json ...]

Every file must be an evaluation of a folder (``{"folder", "summary", "layouts"}``); one flown with
``--references none`` takes the greedy and oracle references of the first file before it of the
same folder and layout files that has them (the default of ``hdrl eval``).  Files of one folder
should share ``--episodes`` and ``--seed``, so that every model flew the same episodes.  Needs the
packages importable (the venv).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from hdrl_planner.layouts import generalisation_misses


def with_references(data: dict, earlier: list[dict], path: Path) -> dict:
    """``data`` with each layout's references: its own, else those of the first of ``earlier`` (the
    files before it) of the same folder and layout files that has them."""
    if all(r.get("references") for r in data["layouts"]):
        return data
    files = [r["file"] for r in data["layouts"]]
    for other in earlier:
        if other["folder"] == data["folder"] and [r.get("file") for r in other["layouts"]] == files \
                and all(r.get("references") for r in other["layouts"]):
            layouts = [dict(r, references=o["references"]) for r, o in zip(data["layouts"], other["layouts"])]
            return dict(data, layouts=layouts)
    raise SystemExit(f"error: {path}: no greedy and oracle references, and no file before it of the folder "
                     f"{data['folder']} has them (list one evaluated with references first)")


def row(name: str, data: dict) -> str:
    layouts = data["layouts"]
    n = len(layouts)
    mean = {key: sum(r["references"][key]["reward"]["mean"] for r in layouts) / n for key in ("greedy", "oracle")}
    misses = [generalisation_misses(r["reward"]["mean"], r["references"]["greedy"]["reward"]["mean"],
                                    r["references"]["oracle"]["reward"]["mean"], r["landed_rate"],
                                    r["collisions"]["mean"] if isinstance(r["collisions"], dict) else r["collisions"])
              for r in layouts]
    count = {what: sum(what not in m for m in misses) for what in ("below greedy", "below 95% oracle", "crash")}
    reward = sum(r["reward"]["mean"] for r in layouts) / n
    return (f"| {name} | {data['folder']} | {n} | {reward:.1f} | {count['below greedy']} / {n} "
            f"| {count['below 95% oracle']} / {n} | {count['crash']} / {n} | {mean['greedy']:.1f} | {mean['oracle']:.1f} |")


def main(argv: list[str]) -> int:
    if not argv or any("=" not in a for a in argv):
        print(__doc__.strip().splitlines()[3].strip(), file=sys.stderr)
        return 2
    print("| model | layouts | n | mean reward | >= greedy | >= 95% oracle | no crash | greedy | oracle |")
    print("|---|---|---|---|---|---|---|---|---|")
    earlier: list[dict] = []
    for arg in argv:
        name, path = arg.split("=", 1)
        data = with_references(json.loads(Path(path).read_text()), earlier, Path(path))
        earlier.append(data)
        print(row(name, data))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
