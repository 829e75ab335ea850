"""ROS-free UAV simulator core: world map, kinematics, energy (eq. 7)."""

from .energy import RotorcraftParams, move_cost, propulsion_power_w
from .flight import MOVES, NUM_OPTIONS, FlightResult, Option, UavParams, UavSim
from .world import CELL_CODES, Cell, GridMap

__all__ = [
    "CELL_CODES", "Cell", "FlightResult", "GridMap", "MOVES", "NUM_OPTIONS", "Option", "RotorcraftParams",
    "UavParams", "UavSim", "move_cost", "propulsion_power_w",
]
