"""Random valid scenario layouts and the 8 symmetries of the square, for training a planner that generalises.

Scenarios here are handled in their *dict* (YAML) form, as read by
:func:`hdrl_planner.scenario.scenario_from_dict`: ``map`` rows north to south (first row is
y = Y-1), columns west to east (x = 0..Y-1), so cell (x, y) is character ``map[Y-1-y][x]``;
``iot_nodes: [{cell: [x, y], data_mb: N}]``, ``jammers: [{cell: [x, y]}]``, optional ``start``.

Symmetries (:func:`transform_scenario_dict`), with n = Y-1 and k = 0..7:

* k = 0..3: rotation by k * 90 degrees counter-clockwise (seen with north up), one quarter turn
  being (x, y) -> (n - y, x);
* k = 4..7: the mirror flip west <-> east, (x, y) -> (n - x, y), followed by rotation k - 4.

Map codes, node cells, jammer cells and the start move together; the node order is kept.

The generator (:func:`random_scenario_dict`) draws, from ``numpy.random.default_rng(seed)`` only
(so one seed always gives one dict):

1. the take-off zone: a 2x2 block of ``T`` in a corner chosen uniformly among the 4;
2. the landing zone: a 2x2 block of ``L`` in a corner chosen uniformly among the other 3;
3. 4 to 8 (uniform) rectangular obstacle blocks, each 2 or 3 cells wide and 2 or 3 cells high
   (uniform, independently), with one code chosen uniformly among ``C``, ``F``, ``B`` and a
   uniform position inside the map.  A block that would cover a ``T``/``L`` cell or a cell of an
   earlier block is rejected and redrawn (at most :data:`BLOCK_TRIES` tries per block);
4. the obstacles are redrawn (step 3 again, at most :data:`LAYOUT_TRIES` times) unless every
   take-off cell reaches a landing cell over flyable cells (``GridMap.moves_to_landing``) in
   fewer moves than the energy budget E_max allows (the check of ``scenario_from_dict``);
5. the IoT nodes, then the jammers, on distinct free ``.`` cells drawn uniformly without replacement;
6. each node's initial data uniformly from {10, 50} Mb (the two values of Table 3).

Node sets of other sizes (Fig. 11, :func:`node_count_scenario_dict`): a base scenario (by default
scenario 1) keeps its map, jammers and start; a set of n nodes keeps the first min(n, I) nodes of
the base (in order), and adds the others from ``numpy.random.default_rng(seed)`` only: one
permutation of the free ``.`` cells that hold no node or jammer (sorted by (y, x)), then one data
draw per such cell from {10, 50} Mb; extra node k takes the k-th cell of the permutation and the
k-th data draw.  So the sets are nested (the set of n nodes is the first n nodes of every larger
set of the same seed) and the set of I nodes is the base scenario itself.

``start`` is left out (the simulator takes the take-off cell nearest the centre) and the name is
``random-<seed>``.  If a layout cannot be drawn within the bounded tries (a map too small for the
blocks, or too few free cells for the nodes and jammers) a ValueError says so.

:func:`training_layout` is the stream the trainer draws from: with probability 1/2 a built-in
scenario (1, 2 or 3, uniformly) under a uniform one of the 8 symmetries, else a random layout;
deterministic in (index, seed); :class:`FolderLayouts` the stream of a folder of the user's layouts
(``hdrl train --scenario FOLDER``).  :func:`write_layouts` writes random layouts as scenario YAML
files (``hdrl layouts``).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np

from hdrl_interfaces.energy import move_cost
from hdrl_interfaces.world import FREE, LANDING, TAKEOFF, Cell, GridMap

from hdrl_interfaces.config import IMAGE_NODES, Config, read_yaml
from hdrl_interfaces.scenario import BUILTIN, Scenario, resolve_scenario_path, scenario_from_dict

NUM_SYMMETRIES = 8
OBSTACLE_CODES = ("C", "F", "B")
DATA_CHOICES_MB = (10, 50)
NUM_NODES = IMAGE_NODES  # IoT nodes of a generated layout unless asked otherwise (the built-in scenarios' 7)
MIN_BLOCKS, MAX_BLOCKS = 4, 8
MIN_SIDE, MAX_SIDE = 2, 3
BLOCK_TRIES = 100  # draws per obstacle block before giving up on the layout
LAYOUT_TRIES = 100  # obstacle layouts drawn before giving up on reachability
CORNER_NAMES = ("SW", "SE", "NW", "NE")  # corner index 0..3


# ---- symmetries ---------------------------------------------------------------------------------
def transform_cell(cell: Cell, k: int, size: int) -> Cell:
    """Image of cell (x, y) under symmetry k of a size x size map (see the module docstring)."""
    n = size - 1
    x, y = cell
    if k >= 4:
        x = n - x  # mirror west <-> east first
    for _ in range(k % 4):
        x, y = n - y, x  # one quarter turn counter-clockwise
    return (x, y)


def transform_scenario_dict(data: dict, k: int) -> dict:
    """Scenario dict under symmetry k (0..7); k = 0 is the identity, other k add ``-sym<k>`` to the name."""
    if not isinstance(k, (int, np.integer)) or isinstance(k, bool) or not 0 <= k < NUM_SYMMETRIES:
        raise ValueError(f"symmetry index k must be an integer 0..7, got {k!r}")
    k = int(k)
    out = copy.deepcopy(data)
    if k == 0:
        return out
    rows = data["map"]
    size = len(rows)
    grid = [[""] * size for _ in range(size)]
    for y in range(size):
        for x in range(size):
            nx, ny = transform_cell((x, y), k, size)
            grid[size - 1 - ny][nx] = rows[size - 1 - y][x]
    out["map"] = ["".join(r) for r in grid]

    def moved(cell: Any) -> list[int]:
        return list(transform_cell((int(cell[0]), int(cell[1])), k, size))

    for item in out.get("iot_nodes") or []:
        item["cell"] = moved(item["cell"])
    for item in out.get("jammers") or []:
        item["cell"] = moved(item["cell"])
    if out.get("start") is not None:
        out["start"] = moved(out["start"])
    if "name" in out:
        out["name"] = f"{out['name']}-sym{k}"
    return out


# ---- random layouts -----------------------------------------------------------------------------
def corner_block(corner: int, size: int) -> list[Cell]:
    """The 4 cells of the 2x2 block in corner 0..3 (SW, SE, NW, NE) of a size x size map."""
    x0 = 0 if corner in (0, 2) else size - 2
    y0 = 0 if corner in (0, 1) else size - 2
    return [(x0 + dx, y0 + dy) for dy in (0, 1) for dx in (0, 1)]


def _rows_from_grid(grid: np.ndarray) -> list[str]:
    """Map rows (north to south) from a [y, x] array of codes."""
    return ["".join(grid[y]) for y in range(grid.shape[0] - 1, -1, -1)]


def _draw_blocks(rng: np.random.Generator, base: np.ndarray) -> np.ndarray | None:
    """Step 3: a copy of ``base`` with 4..8 non-overlapping obstacle blocks, or None if one would not fit."""
    size = base.shape[0]
    grid = base.copy()
    for _ in range(int(rng.integers(MIN_BLOCKS, MAX_BLOCKS + 1))):
        for _try in range(BLOCK_TRIES):
            w, h = (int(v) for v in rng.integers(MIN_SIDE, MAX_SIDE + 1, size=2))
            code = OBSTACLE_CODES[int(rng.integers(len(OBSTACLE_CODES)))]
            if w > size or h > size:
                continue
            x0 = int(rng.integers(size - w + 1))
            y0 = int(rng.integers(size - h + 1))
            patch = grid[y0 : y0 + h, x0 : x0 + w]
            if np.all(patch == FREE):
                patch[...] = code
                break
        else:
            return None
    return grid


def _landing_reachable(world: GridMap, config: Config) -> bool:
    """Step 4: every take-off cell reaches a landing cell within E_max (as scenario_from_dict checks)."""
    cost = move_cost(config.uav.speed_mps, config.uav.rotorcraft)
    for x, y in world.takeoff_cells:
        moves = int(world.moves_to_landing[y, x])
        if moves < 0 or moves * cost >= config.uav.energy_max:
            return False
    return True


def random_scenario_dict(seed: int, size: int = 16, num_nodes: int = NUM_NODES, num_jammers: int = 2,
                         config: Config | None = None) -> dict:
    """A random valid scenario dict drawn by the rules of the module docstring from ``default_rng(seed)``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if size < 4:
        raise ValueError(f"size must be at least 4 (two 2x2 corner zones), got {size}")
    if num_nodes < 1 or num_jammers < 0:
        raise ValueError(f"need at least one node and no negative jammer count, got {num_nodes}, {num_jammers}")
    cfg = config or Config()
    rng = np.random.default_rng(int(seed))

    takeoff_corner = int(rng.integers(4))
    others = [c for c in range(4) if c != takeoff_corner]
    landing_corner = others[int(rng.integers(3))]
    base = np.full((size, size), FREE, dtype="<U1")  # [y, x]
    for code, corner in ((TAKEOFF, takeoff_corner), (LANDING, landing_corner)):
        for x, y in corner_block(corner, size):
            base[y, x] = code

    for _layout in range(LAYOUT_TRIES):
        grid = _draw_blocks(rng, base)
        if grid is None:
            continue
        world = GridMap(tuple(_rows_from_grid(grid)), d_cell_m=cfg.episode.d_cell_m)
        if _landing_reachable(world, cfg):
            break
    else:
        raise ValueError(f"seed {seed}: no {size}x{size} layout with {MIN_BLOCKS}..{MAX_BLOCKS} obstacle blocks "
                         f"and a reachable landing zone in {LAYOUT_TRIES} tries")

    free = world.cells_with(FREE)  # sorted by (y, x): a fixed order for the draw
    wanted = num_nodes + num_jammers
    if wanted > len(free):
        raise ValueError(f"seed {seed}: {wanted} nodes and jammers need {wanted} free cells, the layout has {len(free)}")
    picks = [free[int(i)] for i in rng.choice(len(free), size=wanted, replace=False)]
    data_mb = [DATA_CHOICES_MB[int(i)] for i in rng.integers(len(DATA_CHOICES_MB), size=num_nodes)]
    return {
        "name": f"random-{int(seed)}",
        "map": list(world.rows),
        "iot_nodes": [{"cell": list(c), "data_mb": d} for c, d in zip(picks[:num_nodes], data_mb)],
        "jammers": [{"cell": list(c)} for c in picks[num_nodes:]],
    }


def node_count_scenario_dict(base: dict, count: int, seed: int = 0) -> dict:
    """``base`` (a scenario dict) with ``count`` IoT nodes, by the nested rule of the module docstring."""
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not 1 <= count <= 32:
        raise ValueError(f"count must be an integer 1..32, got {count!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    out = copy.deepcopy(base)
    nodes = list(out.get("iot_nodes") or [])
    size = len(out["map"])
    world = GridMap(tuple(out["map"]))
    taken = {tuple(int(v) for v in n["cell"]) for n in nodes} | {tuple(int(v) for v in j["cell"])
                                                                  for j in out.get("jammers") or []}
    free = [c for c in world.cells_with(FREE) if tuple(c) not in taken]
    rng = np.random.default_rng(int(seed))
    perm = rng.permutation(len(free))
    data = rng.integers(len(DATA_CHOICES_MB), size=len(free))
    extra = max(0, int(count) - len(nodes))
    if extra > len(free):
        raise ValueError(f"{count} nodes need {extra} more free cells, the map has {len(free)} (size {size})")
    nodes = nodes[: int(count)] + [{"cell": list(free[int(perm[k])]), "data_mb": DATA_CHOICES_MB[int(data[k])]}
                                   for k in range(extra)]
    out["iot_nodes"] = nodes
    out["name"] = f"{base.get('name', 'scenario')}-nodes{int(count)}"
    out["description"] = (f"{base.get('name', 'scenario')} with {int(count)} IoT nodes "
                          f"(hdrl_planner.layouts.node_count_scenario_dict, seed {int(seed)})")
    return out


# ---- the training stream ------------------------------------------------------------------------
def builtin_scenario_dict(key: str) -> dict:
    """The YAML dict of built-in scenario '1', '2' or '3'."""
    return read_yaml(resolve_scenario_path(key))


def training_layout_dict(index: int, seed: int, config: Config | None = None) -> dict:
    """The dict of :func:`training_layout` (index, seed): a symmetric built-in image or a random
    layout with a node count drawn from ``agent.random_layout_nodes`` (with its default, 7 alone,
    the stream every earlier model trained on)."""
    rng = np.random.default_rng([int(seed), int(index), 7])
    if rng.random() < 0.5:
        keys = sorted(BUILTIN)
        key = keys[int(rng.integers(len(keys)))]
        return transform_scenario_dict(builtin_scenario_dict(key), int(rng.integers(NUM_SYMMETRIES)))
    layout_seed = int(rng.integers(2**31))
    counts = (config or Config()).agent.random_layout_nodes  # drawn after the layout's seed: (7,) changes nothing
    num_nodes = int(counts[int(rng.integers(len(counts)))])
    return random_scenario_dict(layout_seed, num_nodes=num_nodes, config=config)


def training_layout(index: int, seed: int, config: Config | None = None) -> Scenario:
    """Layout ``index`` of the training stream with ``seed``, validated (deterministic in (index, seed))."""
    data = training_layout_dict(index, seed, config)
    return scenario_from_dict(data, f"<layout seed {seed} index {index}>", config)


RANDOM_LAYOUTS = "random"  # hdrl train --scenario random: a new layout every episode (training_layout)


def is_layout_folder(scenario: str) -> bool:
    """Whether a ``--scenario`` of ``hdrl train`` names a folder of scenario files (:class:`FolderLayouts`;
    a built-in name, or ``random``, wins over a folder of that name, as for ``hdrl eval``)."""
    return scenario not in (RANDOM_LAYOUTS, *BUILTIN) and Path(scenario).is_dir()


class FolderLayouts:
    """The training stream of ``hdrl train --scenario FOLDER``: the user's layouts, every scenario
    file of the folder, validated together (one error lists every file's problems).  Episode
    ``index`` of seed ``seed`` flies one file, uniformly, under one of the 8 symmetries, uniformly
    (k = 0 is the file as written), drawn from ``default_rng([seed, index, 11])`` only: as the
    built-in images of :func:`training_layout`, the symmetries show the learner every orientation
    of the field, which the planner inputs do not fix."""

    def __init__(self, folder, config: Config | None = None) -> None:
        from hdrl_interfaces.scenario import load_scenario_folder, scenario_to_dict

        self.folder, self.config = Path(folder), config
        loaded = load_scenario_folder(folder, config)
        self.files = [path for path, _ in loaded]
        self.scenarios = [scenario for _, scenario in loaded]  # as written (the evaluation layouts)
        self._dicts = [scenario_to_dict(s) for s in self.scenarios]

    @property
    def node_counts(self) -> tuple[int, ...]:
        """The node counts of the folder's layouts, sorted, each once."""
        return tuple(sorted({s.num_nodes for s in self.scenarios}))

    @property
    def map_sizes(self) -> dict[int, list[str]]:
        """The file names of each map size (Y of a Y x Y map)."""
        out: dict[int, list[str]] = {}
        for path, s in zip(self.files, self.scenarios):
            out.setdefault(s.world.size, []).append(path.name)
        return out

    def layout(self, index: int, seed: int) -> Scenario:
        """Layout ``index`` of the stream with ``seed`` (deterministic in (index, seed))."""
        rng = np.random.default_rng([int(seed), int(index), 11])
        k = int(rng.integers(len(self._dicts)))
        symmetry = int(rng.integers(NUM_SYMMETRIES))
        source = f"{self.files[k]} (symmetry {symmetry})"
        return scenario_from_dict(transform_scenario_dict(self._dicts[k], symmetry), source, self.config)


# ---- the generalisation set ----------------------------------------------------------------------
#: Generator seeds of the unseen layouts in the learner reports (the training stream draws its
#: layout seeds from ``default_rng([seed, index, 7])`` and the validation set from 31_337_000 + k).
UNSEEN_LAYOUT_SEED = 555_000
#: A second, larger group of unseen generator layouts (never in a model's training stream).  The reach
#: rule's radius and move cost were chosen on 556_000 + k (k < 20) and the 16 layouts before it, never
#: on these; the field-rule variants and the save margin of the 2026-12-22 default preset were chosen
#: looking at them too, and then checked on generator seeds 558_000 + k (k < 20), which nothing
#: before had looked at (models/README.md).
HELD_OUT_LAYOUT_SEED = 557_000
HELD_OUT_LAYOUT_COUNT = 20
#: Folders (relative to the repository root) whose scenario YAML files join the unseen set: the
#: hand-written layouts, and generator layouts written by ``hdrl layouts`` (see their headers).
UNSEEN_LAYOUT_DIRS = ("tests/data/layouts", "docs/results/layouts")


def unseen_layouts(root, config: Config | None = None, count: int = 4,
                   held_out: int = HELD_OUT_LAYOUT_COUNT) -> list[tuple[str, Scenario]]:
    """(label, scenario) of the layouts no shipped model trained on: ``count`` generator layouts of
    :data:`UNSEEN_LAYOUT_SEED` + k, every YAML file of :data:`UNSEEN_LAYOUT_DIRS` under ``root``,
    then ``held_out`` generator layouts of :data:`HELD_OUT_LAYOUT_SEED` + k."""
    from pathlib import Path

    from hdrl_interfaces.scenario import load_scenario

    out = generator_layouts(UNSEEN_LAYOUT_SEED, count, config)
    for folder in UNSEEN_LAYOUT_DIRS:
        for path in sorted((Path(root) / folder).glob("*.yaml")):
            out.append((f"{'hand' if folder.startswith('tests') else 'file'} {path.stem}",
                        load_scenario(str(path), config)))
    return out + generator_layouts(HELD_OUT_LAYOUT_SEED, held_out, config, "held-out")


#: The generalisation criterion of the learned planner: on a layout it never saw, a planner must
#: reach greedy and this share of the oracle on the same seeds, land every episode and never collide.
ORACLE_SHARE = 0.95
#: Rewards this close count as a tie with greedy (the same path summed in another order differs by ~1e-13).
TIE_TOLERANCE = 1e-9


def generalisation_misses(reward: float, greedy: float, oracle: float, landed_rate: float = 1.0,
                          collisions: float = 0.0) -> list[str]:
    """The parts of the criterion a layout's mean result misses: ``crash`` (not every episode landed,
    or a collision), ``below greedy``, ``below 95% oracle``; [] when it passes.  One definition for
    scripts/layout_sweep.py and the learner report."""
    out = []
    if landed_rate < 1.0 or collisions > 0.0:
        out.append("crash")
    if reward < greedy - TIE_TOLERANCE:
        out.append("below greedy")
    if reward < ORACLE_SHARE * oracle:
        out.append(f"below {ORACLE_SHARE:.0%} oracle")
    return out


#: Generator seeds of the design layouts: the rules' constants (the reach rule's radius and move
#: cost, the field rule's move cost) were chosen on DESIGN_LAYOUT_SEED + k, k < DESIGN_LAYOUT_COUNT.
DESIGN_LAYOUT_SEED = 556_000
DESIGN_LAYOUT_COUNT = 20


def generator_layouts(first_seed: int, count: int, config: Config | None = None,
                      label: str = "generator", num_nodes: int = NUM_NODES) -> list[tuple[str, Scenario]]:
    """(``"<label> <seed>"``, scenario) of the generator layouts of seeds first_seed, ..., first_seed +
    count - 1 (:func:`random_scenario_dict` with ``num_nodes`` nodes, validated, named
    ``random-<seed>``, or ``random-<seed>-nodes<n>`` for another node count than :data:`NUM_NODES`)."""
    tag = "" if num_nodes == NUM_NODES else f"-nodes{num_nodes}"
    return [(f"{label} {seed}{tag}", scenario_from_dict(random_scenario_dict(seed, num_nodes=num_nodes),
                                                       f"random-{seed}{tag}", config))
            for seed in range(first_seed, first_seed + count)]


def design_layouts(config: Config | None = None, count: int = DESIGN_LAYOUT_COUNT) -> list[tuple[str, Scenario]]:
    """(label, scenario) of the design layouts (:data:`DESIGN_LAYOUT_SEED` + k): seen by the rules'
    design, never by a shipped model's training stream; a second check beside :func:`unseen_layouts`."""
    return generator_layouts(DESIGN_LAYOUT_SEED, count, config, "design")


# ---- files --------------------------------------------------------------------------------------
def layout_seed(seed: int, k: int) -> int:
    """The random_scenario_dict seed of file k written by ``write_layouts(..., seed, ...)``."""
    return int(np.random.default_rng([int(seed), int(k), 11]).integers(2**31))


def scenario_yaml(data: dict, header: str = "") -> str:
    """A scenario dict as YAML in the style of the built-in files (comment header, ``# y=`` per row)."""
    size = len(data["map"])
    lines = [f"# {h}" if h else "#" for h in header.splitlines()]
    lines += [f"# Rows are north to south (first row is y = {size - 1}), columns west to east (x = 0..{size - 1}).",
              "# Codes: . free, C communication obstacle, F flight obstacle, B both, T take-off, L landing.",
              f"name: {data['name']}"]
    if data.get("description"):
        lines.append(f"description: {json.dumps(str(data['description']))}")  # a JSON string is a YAML string
    lines.append("map:")
    lines += [f'  - "{row}"  # y={size - 1 - i}' for i, row in enumerate(data["map"])]
    lines.append("iot_nodes:  # node 1 first")
    lines += [f"  - {{cell: [{n['cell'][0]}, {n['cell'][1]}], data_mb: {n['data_mb']}}}" for n in data["iot_nodes"]]
    jammers = data.get("jammers") or []
    lines.append("jammers:" if jammers else "jammers: []")
    lines += [f"  - {{cell: [{j['cell'][0]}, {j['cell'][1]}]}}" for j in jammers]
    if data.get("start") is not None:
        lines.append(f"start: [{data['start'][0]}, {data['start'][1]}]")
    return "\n".join(lines) + "\n"


def write_layouts(out_dir: str | Path, seed: int, count: int, config: Config | None = None,
                  num_nodes: int = NUM_NODES) -> list[Path]:
    """Write ``count`` random layouts of ``num_nodes`` nodes as ``random-<seed>-<k>.yaml`` in
    ``out_dir``; return the paths."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if count <= 0:
        raise ValueError(f"count must be positive, got {count}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for k in range(count):
        sub = layout_seed(seed, k)
        data = random_scenario_dict(sub, num_nodes=num_nodes, config=config)
        data["name"] = f"random-{seed}-{k}"
        other = num_nodes != NUM_NODES
        header = (f"Random layout {k} of `hdrl layouts --seed {seed}{f' --nodes {num_nodes}' if other else ''}` "
                  f"(hdrl_planner.layouts):\nrandom_scenario_dict({sub}{f', num_nodes={num_nodes}' if other else ''}) "
                  "renamed; generator rules in the layouts module docstring.")
        path = out / f"random-{seed}-{k}.yaml"
        path.write_text(scenario_yaml(data, header))
        paths.append(path)
    return paths
