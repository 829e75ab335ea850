"""The parameter dataclasses of the simulator cores (Table 2): the config tree's ``uav``, ``channel`` and
``field`` sections are these classes (one dataclass each), and the nodes get them from it."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class RotorcraftParams:
    """Table 2 rotorcraft parameters (from Zeng et al. 2019, cited by the paper)."""

    blade_profile_power_w: float = 79.85  # P0
    induced_power_w: float = 88.62  # P1
    rotor_tip_speed_mps: float = 120.0  # u_tip
    mean_induced_speed_mps: float = 4.03  # v0
    fuselage_drag_ratio: float = 0.6  # d0
    air_density_kgpm3: float = 1.225  # rho
    rotor_solidity: float = 0.05  # s0
    rotor_disk_area_m2: float = 0.503  # A_r


@dataclass(frozen=True)
class UavParams:
    """UAV parameters of Table 2 and MODEL.md 1 and 6."""

    altitude_m: float = 30.0  # H
    speed_mps: float = 20.0  # v
    energy_max: float = 90.0  # E_max, in hover periods
    rotorcraft: RotorcraftParams = field(default_factory=RotorcraftParams)


@dataclass(frozen=True)
class ChannelParams:
    """Table 2 radio parameters (bandwidth in Hz, powers in W) and MODEL.md 4 choices."""

    node_tx_power_w: float = 0.1  # P_i
    noise_psd_w_per_hz: float = 1e-17  # S_N
    bandwidth_hz: float = 0.5e6  # B
    alpha_los: float = 2.27
    alpha_nlos: float = 3.64
    shadowing_var_los_db2: float = 2.0  # sigma^2_LoS
    shadowing_var_nlos_db2: float = 5.0  # sigma^2_NLoS
    path_loss_factor: float = 10.0  # L = factor * alpha * log10(d); the paper's eq. (1) omits it (MODEL.md 4)
    isotropic_gain: float = 1.0  # G_s
    jammer_power_dbm_choices: tuple[float, ...] = (10.0, 20.0, 30.0, 40.0, 50.0)
    jammer_beamwidth_deg_choices: tuple[float, ...] = (30.0, 60.0, 90.0)
    jammer_layer_inr_db_max: float = 150.0  # observation: INR in dB / this, clipped to [0, 1]
    # Robustness variant (paper 4.2.8): 0 disables each part.
    delta_csi_db: float = 0.0
    delta_inf: float = 0.0


@dataclass(frozen=True)
class FieldParams:
    """Table 2 data parameters (the config's ``field`` section) and the slot length.

    ``slot_s`` is not a setting: delta_{n,m} = d_cell / v / M (MODEL.md 1) follows from the episode
    and the UAV, so ``Config`` fills it in and a config file cannot set it (``derived``)."""

    slot_s: float = field(default=0.25, metadata={"derived": True})  # delta_{n,m} in s
    growth_mb: float = 0.2  # d_inc per slot
    storage_mb: float = 65.0  # D_max
    threshold_mb: float = 0.001  # xi
