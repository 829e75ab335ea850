"""Eq. (7) and the normalised move cost: re-exported from :mod:`hdrl_interfaces.energy` (its one home)."""

from hdrl_interfaces.energy import move_cost, propulsion_power_w
from hdrl_interfaces.params import RotorcraftParams

__all__ = ["RotorcraftParams", "move_cost", "propulsion_power_w"]
