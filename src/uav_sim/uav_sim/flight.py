"""UAV kinematics on the grid: the six options, cancelled moves, landing, energy (MODEL.md 6)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from hdrl_interfaces.energy import move_cost
from hdrl_interfaces.params import UavParams
from hdrl_interfaces.world import Cell, GridMap


class Option(IntEnum):
    """Flight options o_f of section 3.2 (the order is the actors' output order)."""

    NORTH = 0  # +y
    EAST = 1  # +x
    SOUTH = 2  # -y
    WEST = 3  # -x
    HOVER = 4
    LAND = 5


NUM_OPTIONS = len(Option)
MOVES: dict[Option, Cell] = {Option.NORTH: (0, 1), Option.EAST: (1, 0), Option.SOUTH: (0, -1), Option.WEST: (-1, 0)}


@dataclass(frozen=True)
class FlightResult:
    """Outcome of one flight action."""

    cell: Cell
    energy: float  # remaining normalised energy, never below 0
    collided: bool
    landed: bool
    energy_used: float


def flight_outcome(world: GridMap, cell: Cell, option: Option | int) -> tuple[Cell, bool, bool]:
    """(cell after the flight action, collided, landed) from ``cell`` (MODEL.md 6): a move into a
    no-fly cell or off the map is cancelled (the UAV stays, collided); LAND on an L cell lands;
    hover and LAND elsewhere stay.  Energy plays no part, so a client can know where a flight ends
    before the UAV answers (the ROS lockstep asks the field for that cell's channel meanwhile)."""
    option = Option(option)
    if option in MOVES:
        dx, dy = MOVES[option]
        target = (cell[0] + dx, cell[1] + dy)
        if not world.inside(target) or world.no_fly[target[1], target[0]]:
            return cell, True, False
        return target, False, False
    return cell, False, bool(option is Option.LAND and world.landing_distance_cells[cell[1], cell[0]] == 0.0)


class UavSim:
    """State of one UAV: cell and remaining energy.  No ROS, no randomness."""

    def __init__(self, world: GridMap, params: UavParams = UavParams()) -> None:
        self.world = world
        self.params = params
        self.move_cost = move_cost(params.speed_mps, params.rotorcraft)  # 1.0583 with Table 2
        self.hover_cost = 1.0
        self.cell: Cell = world.default_start()
        self.energy = params.energy_max
        self.landed = False

    def reset(self, start: Cell) -> None:
        self.cell = start
        self.energy = self.params.energy_max
        self.landed = False

    def fly(self, option: Option | int) -> FlightResult:
        """Execute one flight action (MODEL.md 6): moves, cancelled moves, hover, land."""
        option = Option(option)
        self.cell, collided, landed = flight_outcome(self.world, self.cell, option)
        cost = self.move_cost if option in MOVES else self.hover_cost  # a cancelled move pays the move, r_csn applies
        used = min(cost, self.energy)
        self.energy = max(0.0, self.energy - cost)
        self.landed = landed
        return FlightResult(self.cell, self.energy, collided, landed, used)
