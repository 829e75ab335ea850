#!/usr/bin/env python3
"""A markdown table of ``hdrl eval --scenario FOLDER --json`` files: per model, the mean reward over
the folder's layouts, the layouts where it is at least greedy, at least 95% of the oracle and never
crashes (the generalisation criterion, ``hdrl_planner.layouts.generalisation_misses``), and greedy's
and the oracle's means.

    python scripts/folder_eval_table.py NAME=FILE.json [NAME=FILE.json ...]

Every file must be an evaluation of a folder (``{"folder", "summary", "layouts"}``) with the greedy
and oracle references (the default of ``hdrl eval``); files of one folder should share
``--episodes`` and ``--seed``, so that every model flew the same episodes.  Needs the packages
importable (the venv).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from hdrl_planner.layouts import generalisation_misses


def row(name: str, path: Path) -> str:
    data = json.loads(path.read_text())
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
    for arg in argv:
        name, path = arg.split("=", 1)
        print(row(name, Path(path)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
