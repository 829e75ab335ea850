"""UAV propulsion power, eq. (7), and the normalised energy costs of MODEL.md section 6.

Part of the shared contract: the config's energy unit (E_max in hover periods), its episode-length cap
and the scenario's landing-reachability check are all in these units (uav_sim.energy re-exports it)."""

from __future__ import annotations

import math

from .params import RotorcraftParams


def propulsion_power_w(speed_mps: float, p: RotorcraftParams = RotorcraftParams()) -> float:
    """P_UAV(v) of eq. (7) in W.  P_UAV(0) = P0 + P1 (hover)."""
    v = speed_mps
    blade = p.blade_profile_power_w * (1.0 + 3.0 * v**2 / p.rotor_tip_speed_mps**2)
    v0 = p.mean_induced_speed_mps
    induced = p.induced_power_w * math.sqrt(math.sqrt(1.0 + v**4 / (4.0 * v0**4)) - v**2 / (2.0 * v0**2))
    parasite = 0.5 * p.fuselage_drag_ratio * p.air_density_kgpm3 * p.rotor_solidity * p.rotor_disk_area_m2 * v**3
    return blade + induced + parasite


def move_cost(speed_mps: float, p: RotorcraftParams = RotorcraftParams()) -> float:
    """Normalised energy of one move period, P(v) / P(0) (one hover period costs 1; MODEL.md 6)."""
    return propulsion_power_w(speed_mps, p) / propulsion_power_w(0.0, p)
