"""The observation of section 3.1 / MODEL.md 8: five layers centred on the UAV, plus battery.

Layers (channels first, ``[5, 2Y-1, 2Y-1]``, index ``[c, dy, dx]`` with the UAV at ``[Y-1, Y-1]``):
0 no-fly (F, B), 1 communication obstacle (C, B), 2 take-off/landing, 3 IoT remaining data
D_rem / D_max at each node's cell, 4 jammer INR (dB, normalised).  Outside the map reads no-fly = 1
and communication obstacle = 1.  The centred map is a slice of a padded array, never a loop.

:data:`LAYERS` is the one table of the layers: the encoder (``learning/encoder.py``) and the
Gymnasium spaces (``envs.py``) read :data:`NUM_LAYERS` and :data:`OUTSIDE_VALUE` from here.
"""

from __future__ import annotations

import numpy as np

from hdrl_interfaces.world import Cell, GridMap

#: The observation layers in channel order: (name, value outside the map).
LAYERS: tuple[tuple[str, float], ...] = (
    ("no_fly", 1.0),  # F and B cells
    ("comm_obstacle", 1.0),  # C and B cells
    ("takeoff_landing", 0.0),  # L cells
    ("iot_remaining", 0.0),  # D_rem / D_max at each node's cell
    ("jammer_inr", 0.0),  # jammer INR in dB / channel.jammer_layer_inr_db_max, clipped to [0, 1]
)
NUM_LAYERS = len(LAYERS)
NO_FLY, COMM, TAKEOFF_LANDING, IOT, JAMMER = range(NUM_LAYERS)
#: Each layer's value outside the map (the padding of the centred map and of the encoder's global view).
OUTSIDE_VALUE: tuple[float, ...] = tuple(value for _, value in LAYERS)


class ObservationBuilder:
    def __init__(self, world: GridMap, node_cells: list[Cell], storage_mb: float) -> None:
        y = world.size
        self.size = y
        self.centred = 2 * y - 1
        self.storage_mb = storage_mb
        pad = np.empty((NUM_LAYERS, 3 * y - 2, 3 * y - 2), dtype=np.float32)
        pad[:] = np.asarray(OUTSIDE_VALUE, dtype=np.float32)[:, None, None]
        inner = (slice(None), slice(y - 1, 2 * y - 1), slice(y - 1, 2 * y - 1))
        pad[(NO_FLY,) + inner[1:]] = world.no_fly
        pad[(COMM,) + inner[1:]] = world.comm_obstacle
        pad[(TAKEOFF_LANDING,) + inner[1:]] = world.takeoff_landing
        self._pad = pad
        self._node_rows = np.array([c[1] for c in node_cells], dtype=np.intp) + (y - 1)
        self._node_cols = np.array([c[0] for c in node_cells], dtype=np.intp) + (y - 1)
        # flat indices of the nodes' IoT-layer pixels in the padded array (set_remaining runs every slot;
        # np.put on flat indices is the cheapest write, and survives copies of the builder)
        self._node_flat = np.ravel_multi_index((np.full_like(self._node_rows, IOT), self._node_rows, self._node_cols),
                                               pad.shape)

    def set_jammer_layer(self, layer_yx: np.ndarray) -> None:
        """Per episode: the jammer layer [y, x] in [0, 1]."""
        y = self.size
        self._pad[JAMMER, y - 1 : 2 * y - 1, y - 1 : 2 * y - 1] = layer_yx

    def set_remaining(self, remaining_mb: np.ndarray) -> None:
        np.put(self._pad, self._node_flat, np.asarray(remaining_mb) / self.storage_mb)

    def jammer_at(self, cell: Cell) -> float:
        """The jammer layer's value at ``cell``."""
        x, y = cell
        return float(self._pad[JAMMER, y + self.size - 1, x + self.size - 1])

    def maps(self, cell: Cell) -> np.ndarray:
        """The centred map [5, 2Y-1, 2Y-1] (a copy)."""
        x, y = cell
        return self._pad[:, y : y + self.centred, x : x + self.centred].copy()

    def global_maps(self) -> np.ndarray:
        """The uncentred [5, Y, Y] layers (for plots and ROS map topics)."""
        y = self.size
        return self._pad[:, y - 1 : 2 * y - 1, y - 1 : 2 * y - 1].copy()
