"""The world map: a Y x Y grid of cells with zone codes (MODEL.md sections 1-2).

Arrays are indexed ``[y, x]`` (row = y = north, column = x = east), so ``imshow(...,
origin="lower")`` draws the map the right way up.  Cell (x, y) has its centre at
((x + 0.5) * d_cell_m, (y + 0.5) * d_cell_m) in the ENU ``map`` frame (REP-103).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

#: Cell codes of MODEL.md section 2.
FREE, COMM_OBSTACLE, FLIGHT_OBSTACLE, BOTH_OBSTACLE, TAKEOFF, LANDING = ".", "C", "F", "B", "T", "L"
CELL_CODES = (FREE, COMM_OBSTACLE, FLIGHT_OBSTACLE, BOTH_OBSTACLE, TAKEOFF, LANDING)

Cell = tuple[int, int]  # (x, y)


@dataclass(frozen=True)
class GridMap:
    """Zone codes of a square map.  ``rows`` are listed north to south (first row is y = Y-1)."""

    rows: tuple[str, ...]
    d_cell_m: float = 20.0
    codes: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        size = len(self.rows)
        if size == 0 or any(len(r) != size for r in self.rows):
            raise ValueError(f"map must be square, got {size} rows of lengths {[len(r) for r in self.rows]}")
        bad = sorted({c for r in self.rows for c in r} - set(CELL_CODES))
        if bad:
            raise ValueError(f"unknown cell code(s) {bad}; allowed: {''.join(CELL_CODES)}")
        codes = np.array([list(r) for r in reversed(self.rows)], dtype="<U1")  # [y, x]
        codes.flags.writeable = False
        object.__setattr__(self, "codes", codes)

    @property
    def size(self) -> int:
        """Y, the number of cells per side."""
        return len(self.rows)

    def code(self, cell: Cell) -> str:
        x, y = cell
        return str(self.codes[y, x])

    def inside(self, cell: Cell) -> bool:
        x, y = cell
        return 0 <= x < self.size and 0 <= y < self.size

    # ---- boolean layers [y, x] --------------------------------------------------------------
    @cached_property
    def no_fly(self) -> np.ndarray:
        """F and B cells: may not be entered."""
        return np.isin(self.codes, (FLIGHT_OBSTACLE, BOTH_OBSTACLE))

    @cached_property
    def comm_obstacle(self) -> np.ndarray:
        """C and B cells: block line of sight."""
        return np.isin(self.codes, (COMM_OBSTACLE, BOTH_OBSTACLE))

    @cached_property
    def takeoff_landing(self) -> np.ndarray:
        return np.isin(self.codes, (TAKEOFF, LANDING))

    def cells_with(self, code: str) -> list[Cell]:
        ys, xs = np.nonzero(self.codes == code)
        return sorted(((int(x), int(y)) for x, y in zip(xs, ys)), key=lambda c: (c[1], c[0]))

    @cached_property
    def landing_cells(self) -> list[Cell]:
        return self.cells_with(LANDING)

    @cached_property
    def takeoff_cells(self) -> list[Cell]:
        return self.cells_with(TAKEOFF)

    def cell_centre_m(self, cell: Cell) -> tuple[float, float]:
        x, y = cell
        return ((x + 0.5) * self.d_cell_m, (y + 0.5) * self.d_cell_m)

    def default_start(self) -> Cell:
        """The take-off cell nearest the map centre, ties broken by lowest (y, x) (MODEL.md 2)."""
        centre = self.size / 2.0
        return min(
            self.takeoff_cells,
            key=lambda c: ((c[0] + 0.5 - centre) ** 2 + (c[1] + 0.5 - centre) ** 2, c[1], c[0]),
        )

    # ---- distances ----------------------------------------------------------------------------
    @cached_property
    def landing_distance_cells(self) -> np.ndarray:
        """d_re of eqs. (15)-(16): Euclidean distance in cells to the nearest L cell, [y, x]."""
        ys, xs = np.mgrid[0 : self.size, 0 : self.size]
        lx = np.array([c[0] for c in self.landing_cells], dtype=float)
        ly = np.array([c[1] for c in self.landing_cells], dtype=float)
        if lx.size == 0:
            return np.full((self.size, self.size), np.inf)
        d = np.hypot(xs[..., None] - lx, ys[..., None] - ly)
        return d.min(axis=-1)

    def bfs_distances(self, source: Cell) -> np.ndarray:
        """Number of moves from ``source`` to every cell over flyable cells ([y, x]; -1 = unreachable)."""
        dist = np.full((self.size, self.size), -1, dtype=np.int64)
        sx, sy = source
        if self.no_fly[sy, sx]:
            return dist
        dist[sy, sx] = 0
        queue: deque[Cell] = deque([source])
        while queue:
            x, y = queue.popleft()
            for dx, dy in ((0, 1), (1, 0), (0, -1), (-1, 0)):
                nx, ny = x + dx, y + dy
                if 0 <= nx < self.size and 0 <= ny < self.size and dist[ny, nx] < 0 and not self.no_fly[ny, nx]:
                    dist[ny, nx] = dist[y, x] + 1
                    queue.append((nx, ny))
        return dist

    @cached_property
    def all_moves(self) -> np.ndarray:
        """Fewest moves between every pair of cells over flyable cells: ``[source y * Y + x, y, x]``
        (-1 = unreachable), the same numbers as :meth:`bfs_distances` from each source, computed for
        all sources at once (one breadth-first wave per move, on arrays)."""
        size = self.size
        flyable = ~self.no_fly
        dist = np.full((size * size, size, size), -1, dtype=np.int64)
        src = np.arange(size * size)
        sy, sx = np.divmod(src, size)
        ok = flyable[sy, sx]
        dist[src[ok], sy[ok], sx[ok]] = 0
        frontier = dist == 0
        step = 0
        while frontier.any():
            step += 1
            grow = np.zeros_like(frontier)
            grow[:, 1:, :] |= frontier[:, :-1, :]
            grow[:, :-1, :] |= frontier[:, 1:, :]
            grow[:, :, 1:] |= frontier[:, :, :-1]
            grow[:, :, :-1] |= frontier[:, :, 1:]
            grow &= flyable[None] & (dist < 0)
            dist[grow] = step
            frontier = grow
        dist.flags.writeable = False
        return dist

    @cached_property
    def moves_to_landing(self) -> np.ndarray:
        """Fewest moves from each cell to any L cell over flyable cells ([y, x]; -1 = unreachable)."""
        best = np.full((self.size, self.size), -1, dtype=np.int64)
        for cell in self.landing_cells:
            d = self.bfs_distances(cell)  # moves are symmetric on a 4-connected grid
            better = (d >= 0) & ((best < 0) | (d < best))
            best[better] = d[better]
        return best
