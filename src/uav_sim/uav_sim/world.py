"""The world map and cell codes: re-exported from :mod:`hdrl_interfaces.world` (their one home)."""

from hdrl_interfaces.world import (BOTH_OBSTACLE, CELL_CODES, COMM_OBSTACLE, FLIGHT_OBSTACLE, FREE, LANDING,
                                   TAKEOFF, Cell, GridMap)

__all__ = ["BOTH_OBSTACLE", "CELL_CODES", "COMM_OBSTACLE", "FLIGHT_OBSTACLE", "FREE", "LANDING", "TAKEOFF",
           "Cell", "GridMap"]
