"""Rewards of section 3.2: eqs. (10)-(16) with the Table 4 constants (MODEL.md 7)."""

from __future__ import annotations

from hdrl_interfaces.config import RewardParams


def lower_reward(collected_mb: float, nodes_at_capacity: int, p: RewardParams) -> float:
    """Eqs. (10)-(12): r_lo = epsilon_cen * (Mb collected in the slot) + r_ls * (nodes at D_max)."""
    return p.collection_factor * collected_mb + p.loss_penalty * nodes_at_capacity


def collision_reward(collided: bool, p: RewardParams) -> float:
    """Eq. (14): r_csn when the move was cancelled by the map edge or an F/B cell."""
    return p.collision_penalty if collided else 0.0


def return_reward(energy: float, landing_distance_cells: float, p: RewardParams) -> float:
    """Eq. (15), as a penalty: -d_re * (epsilon_re - E) when E <= E_tsd (MODEL.md 7)."""
    if energy <= p.return_threshold:
        return -landing_distance_cells * (p.return_factor - energy)
    return 0.0


def crash_reward(landing_distance_cells: float, p: RewardParams) -> float:
    """Eq. (16): epsilon_ld1 * d_re + epsilon_ld2 when the battery is empty and the UAV has not landed."""
    return p.crash_factor_distance * landing_distance_cells + p.crash_factor_constant
