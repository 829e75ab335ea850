"""Scenario files: map layout, IoT nodes, jammers, start (MODEL.md 2, validation of MODEL.md 10).

Format (YAML)::

    name: scenario-1
    map:                 # rows north to south (first row is y = Y-1), columns west to east
      - "TT.............."
      - ...
    iot_nodes:           # in node order; (x, y) cells on free cells
      - {cell: [4, 11], data_mb: 50}
    jammers:
      - {cell: [6, 4]}
    start: [0, 15]       # optional: a take-off cell; default is the one nearest the map centre
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import PACKAGE_DIR
from .config import MAX_IOT_NODES, Config, ConfigError, config_to_dict, read_yaml
from .energy import move_cost
from .inputs import key_text, short, yaml_files_in
from .world import CELL_CODES, FREE, Cell, GridMap

SCENARIO_KEYS = {"name", "description", "map", "iot_nodes", "jammers", "start"}
# Size limits (issue 8; README "Valid ranges"): the LoS table costs cells x ground points x C/B
# cells, ~2 s at the limits (32 x 32 mostly C/B, 32 nodes, 32 jammers) against 0.1 s for 16 x 16.
MAX_MAP_SIZE = 32  # cells per side
MAX_NODES = MAX_IOT_NODES
MAX_JAMMERS = 32
MAX_TEXT = 200  # name, description
BUILTIN = {"1": "scenario_1.yaml", "2": "scenario_2.yaml", "3": "scenario_3.yaml"}
#: the built-in scenarios by their names (the YAML ``name`` every summary and eval.json prints)
BUILTIN_NAMES = {f"scenario-{key}": key for key in BUILTIN}


@dataclass(frozen=True)
class Scenario:
    name: str
    world: GridMap
    node_cells: tuple[Cell, ...]
    initial_data_mb: tuple[float, ...]
    jammer_cells: tuple[Cell, ...]
    start: Cell | None = None
    source: str = ""

    @property
    def num_nodes(self) -> int:
        return len(self.node_cells)

    @property
    def start_cell(self) -> Cell:
        return self.start if self.start is not None else self.world.default_start()


def builtin_path(key: str) -> Path:
    return PACKAGE_DIR / "scenarios" / BUILTIN[key]


def resolve_scenario_path(ref: str | int | Path) -> Path:
    """'1'/'2'/'3' (or their names 'scenario-1' ...) name the built-in scenarios; anything else is a
    file path."""
    key = BUILTIN_NAMES.get(str(ref), str(ref))
    return builtin_path(key) if key in BUILTIN else Path(key)


def _cell(value: Any, where: str, problems: list[str]) -> Cell | None:
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        problems.append(f"{where}: expected a cell [x, y] of two integers, got {short(value)}")
        return None
    return (value[0], value[1])


def scenario_from_dict(data: Any, source: str, config: Config | None = None) -> Scenario:
    """Validate and build a scenario; raise ConfigError listing every problem."""
    cfg = config or Config()
    problems: list[str] = []
    if not isinstance(data, dict):
        raise ConfigError([f"{source}: expected a mapping with keys {sorted(SCENARIO_KEYS)}"])
    for key in data:
        if key not in SCENARIO_KEYS:
            problems.append(f"{source}: {key_text(key)}: unknown key (allowed: {', '.join(sorted(SCENARIO_KEYS))})")
    for key in ("name", "description"):
        if key in data and (not isinstance(data[key], str) or len(data[key]) > MAX_TEXT):
            problems.append(f"{source}: {key}: expected a string of at most {MAX_TEXT} characters, "
                            f"got {short(data[key])}")
    for key in ("map", "iot_nodes"):
        if key not in data:
            problems.append(f"{source}: {key}: missing")
    rows = data.get("map")
    world = None
    if rows is not None:
        if not isinstance(rows, list) or not all(isinstance(r, str) for r in rows) or not rows:
            problems.append(f"{source}: map: expected a list of strings (rows north to south)")
        elif len(rows) > MAX_MAP_SIZE:
            problems.append(f"{source}: map: {len(rows)} rows; the largest map is {MAX_MAP_SIZE} x {MAX_MAP_SIZE}")
        elif any(len(r) != len(rows) for r in rows):
            lens = sorted({len(r) for r in rows})
            problems.append(f"{source}: map: wrong map size: {len(rows)} rows but row lengths {short(lens)}; "
                            "the map must be square")
        else:
            codes_ok = True  # only map problems may stop the map checks (an unknown key elsewhere must not)
            for i, r in enumerate(rows):
                bad = sorted(set(r) - set(CELL_CODES))
                if bad:
                    codes_ok = False
                    problems.append(f"{source}: map[{i}] (y={len(rows) - 1 - i}): unknown cell code(s) "
                                    f"{short(''.join(bad))}; allowed: {''.join(CELL_CODES)}")
            if codes_ok:
                world = GridMap(tuple(rows), d_cell_m=cfg.episode.d_cell_m)
    if world is not None:
        if not world.takeoff_cells:
            problems.append(f"{source}: map: no take-off cell (T)")
        if not world.landing_cells:
            problems.append(f"{source}: map: no landing cell (L)")

    def on_free(cell: Cell, where: str, what: str) -> None:
        if world is None:
            return
        if not world.inside(cell):
            problems.append(f"{source}: {where}: {what} {list(cell)} is outside the {world.size}x{world.size} map")
        elif world.code(cell) != FREE:
            problems.append(f"{source}: {where}: {what} {list(cell)} is on a '{world.code(cell)}' cell, "
                            "not a free '.' cell")

    nodes: list[Cell] = []
    data_mb: list[float] = []
    raw_nodes = data.get("iot_nodes", [])
    if not isinstance(raw_nodes, list) or (not raw_nodes and "iot_nodes" in data):
        problems.append(f"{source}: iot_nodes: expected a non-empty list of {{cell: [x, y], data_mb: N}}")
        raw_nodes = []
    elif len(raw_nodes) > MAX_NODES:
        problems.append(f"{source}: iot_nodes: {len(raw_nodes)} nodes; at most {MAX_NODES}")
        raw_nodes = []
    for i, item in enumerate(raw_nodes):
        where = f"iot_nodes[{i}]"
        if not isinstance(item, dict):
            problems.append(f"{source}: {where}: expected {{cell: [x, y], data_mb: N}}, got {short(item)}")
            continue
        for key in item:
            if key not in ("cell", "data_mb"):
                problems.append(f"{source}: {where}.{key_text(key)}: "
                                "unknown key (allowed: cell, data_mb)")
        cell = _cell(item.get("cell"), f"{source}: {where}.cell", problems) if "cell" in item else None
        if "cell" not in item:
            problems.append(f"{source}: {where}.cell: missing")
        d = item.get("data_mb")
        if "data_mb" not in item:
            problems.append(f"{source}: {where}.data_mb: missing")
        elif isinstance(d, bool) or not isinstance(d, (int, float)):
            problems.append(f"{source}: {where}.data_mb: expected a number, got {short(d)}")
        elif (isinstance(d, int) and abs(d) > 1e300) or not math.isfinite(d) or d < 0:
            problems.append(f"{source}: {where}.data_mb: must be finite and not negative, got {short(d)}")
        elif d > cfg.field.storage_mb:
            problems.append(f"{source}: {where}.data_mb: {d} exceeds the storage limit D_max = "
                            f"{cfg.field.storage_mb} Mb")
        else:
            data_mb.append(float(d))
        if cell is not None:
            on_free(cell, f"{where}.cell", "node")
            if cell in nodes:
                problems.append(f"{source}: {where}.cell: two nodes on one cell {list(cell)}")
            nodes.append(cell)

    jammers: list[Cell] = []
    raw_jam = data.get("jammers", [])
    if not isinstance(raw_jam, list):
        problems.append(f"{source}: jammers: expected a list of {{cell: [x, y]}}")
        raw_jam = []
    elif len(raw_jam) > MAX_JAMMERS:
        problems.append(f"{source}: jammers: {len(raw_jam)} jammers; at most {MAX_JAMMERS}")
        raw_jam = []
    for i, item in enumerate(raw_jam):
        where = f"jammers[{i}]"
        if not isinstance(item, dict) or set(item) != {"cell"}:
            problems.append(f"{source}: {where}: expected {{cell: [x, y]}}, got {short(item)}")
            continue
        cell = _cell(item["cell"], f"{source}: {where}.cell", problems)
        if cell is not None:
            on_free(cell, f"{where}.cell", "jammer")
            if cell in nodes:
                problems.append(f"{source}: {where}.cell: jammer on the same cell as a node {list(cell)}")
            jammers.append(cell)

    start = None
    if data.get("start") is not None:
        start = _cell(data["start"], f"{source}: start", problems)
        if start is not None and world is not None:
            if not world.inside(start):
                problems.append(f"{source}: start: {list(start)} is outside the map")
                start = None
            elif world.code(start) != "T":
                problems.append(f"{source}: start: {list(start)} is on a '{world.code(start)}' cell, "
                                "not a take-off 'T' cell")
                start = None

    if world is not None and world.takeoff_cells and world.landing_cells:
        # reachable within E_max: k moves leave energy > 0, then land (MODEL.md 6)
        cost = move_cost(cfg.uav.speed_mps, cfg.uav.rotorcraft)
        starts = [start] if start is not None else [world.default_start()]
        if cfg.episode.randomize_start:
            starts = world.takeoff_cells
        for s in starts:
            k = int(world.moves_to_landing[s[1], s[0]])
            if k < 0:
                problems.append(f"{source}: map: no landing cell is reachable from take-off {list(s)} "
                                "over flyable cells")
            elif k * cost >= cfg.uav.energy_max:
                problems.append(f"{source}: map: the nearest landing cell is {k} moves from take-off {list(s)}, "
                                f"needing {k * cost:.2f} energy; E_max = {cfg.uav.energy_max} is not enough")

    if problems:
        raise ConfigError(problems)
    name = data.get("name", Path(source).stem)
    return Scenario(str(name), world, tuple(nodes), tuple(data_mb), tuple(jammers), start, source)


def load_scenario(ref: str | int | Path, config: Config | None = None) -> Scenario:
    """The scenario ``ref`` names (:func:`resolve_scenario_path`), validated; ConfigError otherwise
    (a file that is not there also lists the built-in names: a mistyped one is the likelier mistake)."""
    path = resolve_scenario_path(ref)
    try:
        data = read_yaml(path)
    except ConfigError as exc:
        if path.is_dir():  # a folder of layouts where one scenario is wanted
            raise ConfigError([f"{exc.problems[0]}: this takes one scenario (name one of its files); "
                               "hdrl eval, hdrl train and hdrl validate also take a folder of them"]) from None
        if path.exists():
            raise
        raise ConfigError([f"{exc.problems[0]} (a scenario is a YAML file or a built-in one: "
                           f"{', '.join(BUILTIN)}, or {', '.join(BUILTIN_NAMES)})", *exc.problems[1:]]) from None
    return scenario_from_dict(data, str(path), config)


def load_scenario_folder(folder: str | Path, config: Config | None = None) -> list[tuple[Path, Scenario]]:
    """(file, scenario) of every scenario file of ``folder`` (``*.yaml``, ``*.yml``; sorted by name),
    each validated; one ConfigError with every file's problems, so nothing flies until all are
    right.  A folder without scenario files is an error, not an empty set."""
    files = yaml_files_in(folder)
    if not files:
        raise ConfigError([f"{folder}: no scenario files (*.yaml, *.yml) in this folder"])
    out, problems = [], []
    for path in files:
        try:
            out.append((path, load_scenario(path, config)))
        except ConfigError as exc:
            problems += exc.problems
    if problems:
        raise ConfigError(problems)
    return out


# ---- what a node must agree on ---------------------------------------------------------------------
def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """The scenario as the YAML mapping :func:`scenario_from_dict` reads."""
    out: dict[str, Any] = {
        "name": scenario.name,
        "map": list(scenario.world.rows),
        "iot_nodes": [{"cell": [int(c[0]), int(c[1])], "data_mb": float(d)}
                      for c, d in zip(scenario.node_cells, scenario.initial_data_mb)],
        "jammers": [{"cell": [int(c[0]), int(c[1])]} for c in scenario.jammer_cells],
    }
    if scenario.start is not None:
        out["start"] = [int(scenario.start[0]), int(scenario.start[1])]
    return out


def canonical_json(scenario: Scenario, config: Config) -> str:
    """The scenario and config as one canonical JSON text (exact in float64): equal texts, equal
    missions."""
    return json.dumps({"scenario": scenario_to_dict(scenario), "config": config_to_dict(config),
                       "d_cell_m": scenario.world.d_cell_m}, sort_keys=True)


def fingerprint(scenario: Scenario, config: Config) -> int:
    """A 48-bit hash of :func:`canonical_json`: client and nodes must agree."""
    return int(hashlib.sha256(canonical_json(scenario, config).encode()).hexdigest()[:12], 16)
