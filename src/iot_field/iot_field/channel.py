"""LoS/NLoS channel, jammers, SINR and rate: eqs. (1)-(5) and the robustness variant (MODEL.md 4).

Everything that depends only on the scenario (distances, LoS table, mean path loss) is computed
once in :class:`ChannelModel`; per episode only the jammer draw changes, per slot only the shadowing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hdrl_interfaces.params import ChannelParams
from hdrl_interfaces.world import Cell, GridMap


# ---- single equations (one implementation each, used everywhere) -----------------------------
def path_loss_db(distance_m, los, params: ChannelParams = ChannelParams(), shadowing_db=0.0):
    """Eq. (1): L = 10 * alpha * log10(d) + eta, alpha by LoS/NLoS."""
    alpha = np.where(los, params.alpha_los, params.alpha_nlos)
    return params.path_loss_factor * alpha * np.log10(distance_m) + shadowing_db


def gain_from_loss_db(loss_db):
    """h = 10^(-L/10)."""
    return np.power(10.0, -np.asarray(loss_db, dtype=float) / 10.0)


def beam_radius_m(beamwidth_rad, altitude_m):
    """Radius of the jammer main lobe at altitude H: H tan(theta/2) (eq. 3 condition)."""
    return altitude_m * np.tan(np.asarray(beamwidth_rad) / 2.0)


def jammer_gain(beamwidth_rad, horizontal_distance_m, altitude_m, isotropic_gain=1.0):
    """Eqs. (2)-(3): G_j = 4 G_s / tan^2(theta/2) inside the main lobe, else 0."""
    beamwidth_rad = np.asarray(beamwidth_rad, dtype=float)
    inside = np.asarray(horizontal_distance_m) <= beam_radius_m(beamwidth_rad, altitude_m) + 1e-9
    return np.where(inside, 4.0 * isotropic_gain / np.tan(beamwidth_rad / 2.0) ** 2, 0.0)


def sinr(signal_w, bandwidth_hz, interference_w, noise_psd_w_per_hz, noise_factor=1.0):
    """Eq. (4) (and its robustness form): P_i h_i / ((1 + a) b_i S_N + sum_j P_j G_j h_j)."""
    denom = noise_factor * np.asarray(bandwidth_hz, dtype=float) * noise_psd_w_per_hz + interference_w
    with np.errstate(divide="ignore", over="ignore"):  # a vanishing noise and interference: an infinite SINR
        return np.divide(signal_w, denom)


def rate_bps(signal_w, bandwidth_hz, interference_w, noise_psd_w_per_hz, noise_factor=1.0):
    """Eq. (5): C_i = b_i log2(1 + SINR_i); a node with no bandwidth gets rate 0."""
    b = np.asarray(bandwidth_hz, dtype=float)
    s = sinr(signal_w, b, interference_w, noise_psd_w_per_hz, noise_factor)
    with np.errstate(invalid="ignore"):
        r = b * np.log2(1.0 + s)
    return np.where(b > 0.0, r, 0.0)


def dbm_to_w(dbm):
    return np.power(10.0, (np.asarray(dbm, dtype=float) - 30.0) / 10.0)


# ---- line of sight ---------------------------------------------------------------------------
def segment_cells(a: Cell, b: Cell, size: int) -> np.ndarray:
    """Boolean [y, x] mask of cells whose interior the segment between the centres of a and b crosses.

    Exact (Liang-Barsky clipping against each open cell square).  A segment that only grazes a
    cell's corner or edge does not touch it.
    """
    p0 = np.array([a[0] + 0.5, a[1] + 0.5])
    d = np.array([b[0] - a[0], b[1] - a[1]], dtype=float)
    ys, xs = np.mgrid[0:size, 0:size]
    lo = np.stack([xs, ys], axis=-1).astype(float)  # [y, x, 2]
    hi = lo + 1.0
    t_enter = np.zeros((size, size))
    t_exit = np.ones((size, size))
    ok = np.ones((size, size), dtype=bool)
    for k in range(2):
        if d[k] == 0.0:
            ok &= (lo[..., k] < p0[k]) & (p0[k] < hi[..., k])
        else:
            t1 = (lo[..., k] - p0[k]) / d[k]
            t2 = (hi[..., k] - p0[k]) / d[k]
            t_enter = np.maximum(t_enter, np.minimum(t1, t2))
            t_exit = np.minimum(t_exit, np.maximum(t1, t2))
    mask = ok & (t_exit - t_enter > 1e-9)
    mask[a[1], a[0]] = True  # the UAV's own cell is included even for a zero-length segment
    return mask


def is_los(world: GridMap, uav_cell: Cell, ground_cell: Cell) -> bool:
    """LoS rule of MODEL.md 4: NLoS if any touched C/B cell, the UAV's own cell included, the ground
    point's own cell excluded."""
    mask = segment_cells(uav_cell, ground_cell, world.size)
    mask[ground_cell[1], ground_cell[0]] = False
    return not bool(np.any(mask & world.comm_obstacle))


def los_table(world: GridMap, ground_cells: list[Cell]) -> np.ndarray:
    """Boolean [Y*Y, K] table: LoS from UAV cell (index y * Y + x) to each ground point.

    :func:`is_los` for every pair, vectorised over the UAV cells and the C/B cells with the same
    arithmetic (Liang-Barsky against each open cell square, the same 1e-9 tolerance), so the two
    agree exactly (tests/iot_field/test_channel.py).  NLoS when the UAV's own cell is a C/B cell (unless it is
    the ground point's cell) or the segment crosses the interior of any other C/B cell but the
    ground point's."""
    size = world.size
    ys, xs = np.divmod(np.arange(size * size), size)  # UAV cells, index y * Y + x
    cy, cx = np.nonzero(world.comm_obstacle)  # only C/B cells can block
    own_blocks = world.comm_obstacle[ys, xs]
    table = np.ones((size * size, len(ground_cells)), dtype=bool)
    if cx.size == 0:
        return table
    lo = (cx[None, :].astype(float), cy[None, :].astype(float))
    for k, (gx, gy) in enumerate(ground_cells):
        p0 = (xs[:, None] + 0.5, ys[:, None] + 0.5)
        d = ((gx - xs)[:, None].astype(float), (gy - ys)[:, None].astype(float))
        t_enter = np.zeros((xs.size, cx.size))
        t_exit = np.ones((xs.size, cx.size))
        ok = np.ones((xs.size, cx.size), dtype=bool)
        with np.errstate(divide="ignore", invalid="ignore"):
            for axis in range(2):
                zero = d[axis] == 0.0
                inside = (lo[axis] < p0[axis]) & (p0[axis] < lo[axis] + 1.0)
                t1 = (lo[axis] - p0[axis]) / d[axis]
                t2 = (lo[axis] + 1.0 - p0[axis]) / d[axis]
                t_enter = np.where(zero, t_enter, np.maximum(t_enter, np.minimum(t1, t2)))
                t_exit = np.where(zero, t_exit, np.minimum(t_exit, np.maximum(t1, t2)))
                ok &= np.where(zero, inside, True)
        crosses = ok & (t_exit - t_enter > 1e-9)
        crosses &= ~((cx[None, :] == gx) & (cy[None, :] == gy))  # the ground point's own cell is excluded
        is_ground = (xs == gx) & (ys == gy)
        table[:, k] = ~(crosses.any(axis=1) | (own_blocks & ~is_ground))
    return table


def los_table_reference(world: GridMap, ground_cells: list[Cell]) -> np.ndarray:
    """:func:`los_table` pair by pair with :func:`is_los` (slow; the definition the tests compare to)."""
    size = world.size
    table = np.zeros((size * size, len(ground_cells)), dtype=bool)
    for y in range(size):
        for x in range(size):
            for k, g in enumerate(ground_cells):
                table[y * size + x, k] = is_los(world, (x, y), g)
    return table


# ---- the precomputed model -------------------------------------------------------------------
@dataclass
class SlotChannel:
    """One slot's channel realisation at the UAV's cell."""

    signal_w: np.ndarray  # P_i h_i per node, W
    interference_w: float  # sum_j P_j G_j h_j, W
    noise_factor: float  # 1 + a (1 without residual interference)


class ChannelModel:
    """Per-scenario tables of eqs. (1)-(5): one row per UAV cell (index y * Y + x)."""

    def __init__(self, world: GridMap, node_cells: list[Cell], jammer_cells: list[Cell],
                 altitude_m: float, params: ChannelParams = ChannelParams()) -> None:
        self.world = world
        self.params = params
        self.altitude_m = altitude_m
        self.num_nodes = len(node_cells)
        self.num_jammers = len(jammer_cells)
        ground = list(node_cells) + list(jammer_cells)
        size = world.size
        ys, xs = np.divmod(np.arange(size * size), size)
        ux = (xs + 0.5) * world.d_cell_m
        uy = (ys + 0.5) * world.d_cell_m
        gx = np.array([(c[0] + 0.5) * world.d_cell_m for c in ground])
        gy = np.array([(c[1] + 0.5) * world.d_cell_m for c in ground])
        self.horizontal_m = np.hypot(ux[:, None] - gx, uy[:, None] - gy)  # [cells, K]
        self.distance_m = np.sqrt(self.horizontal_m**2 + altitude_m**2)  # 3-D, MODEL.md 1
        self.los = los_table(world, ground)  # [cells, K]
        self.mean_loss_db = path_loss_db(self.distance_m, self.los, params)
        self.shadowing_std_db = np.where(
            self.los, math.sqrt(params.shadowing_var_los_db2), math.sqrt(params.shadowing_var_nlos_db2))
        self.noise_w = params.bandwidth_hz * params.noise_psd_w_per_hz  # over the whole band
        self.jammer_eirp_w = np.zeros((size * size, self.num_jammers))  # P_j G_j per UAV cell (episode)

    def cell_index(self, cell: Cell) -> int:
        return cell[1] * self.world.size + cell[0]

    def set_jammers(self, power_w: np.ndarray, beamwidth_rad: np.ndarray) -> None:
        """Apply one episode's jammer draw: P_j G_j(d_m,j) for every UAV cell (eqs. 2-3)."""
        g = jammer_gain(beamwidth_rad[None, :], self.horizontal_m[:, self.num_nodes:], self.altitude_m,
                        self.params.isotropic_gain)
        self.jammer_eirp_w = power_w[None, :] * g

    def mean_interference_w(self) -> np.ndarray:
        """Interference without shadowing at every UAV cell, [cells]."""
        h_j = gain_from_loss_db(self.mean_loss_db[:, self.num_nodes:])
        return np.sum(self.jammer_eirp_w * h_j, axis=1)

    def jammer_layer(self) -> np.ndarray:
        """Observation layer 5: interference-to-noise ratio in dB / inr_db_max, in [0, 1], [y, x]."""
        inr = self.mean_interference_w() / self.noise_w
        with np.errstate(divide="ignore"):
            inr_db = np.where(inr > 0.0, 10.0 * np.log10(np.where(inr > 0.0, inr, 1.0)), 0.0)
        layer = np.clip(inr_db / self.params.jammer_layer_inr_db_max, 0.0, 1.0)
        return layer.reshape(self.world.size, self.world.size)

    def draw_slot(self, cell: Cell, rng: np.random.Generator) -> SlotChannel:
        """Shadowing eta per link for this slot (and the robustness perturbations if enabled)."""
        c = self.cell_index(cell)
        p = self.params
        loss_db = self.mean_loss_db[c] + self.shadowing_std_db[c] * rng.standard_normal(self.mean_loss_db.shape[1])
        noise_factor = 1.0
        if p.delta_csi_db > 0.0:
            eps = rng.uniform(0.0, p.delta_csi_db, size=loss_db.shape)
            loss_db = loss_db + np.where(np.arange(loss_db.size) < self.num_nodes, eps, -eps)  # h_i down, h_j up
        if p.delta_inf > 0.0:
            noise_factor = 1.0 + float(rng.exponential(p.delta_inf))
        h = gain_from_loss_db(loss_db)
        signal_w = p.node_tx_power_w * h[: self.num_nodes]
        interference_w = float(np.dot(self.jammer_eirp_w[c], h[self.num_nodes:]))
        return SlotChannel(signal_w, interference_w, noise_factor)

    def rates_bps(self, channel: SlotChannel, bandwidth_hz: np.ndarray) -> np.ndarray:
        """Eqs. (4)-(5) for this slot: :func:`rate_bps`, bit for bit.  When every node has band (the
        usual case) nothing can divide by zero or need masking, so the same arithmetic runs without
        the warning guards and the final mask (this runs every slot)."""
        b = np.asarray(bandwidth_hz, dtype=float)
        if b.size and b.min() > 0.0:
            denom = channel.noise_factor * b * self.params.noise_psd_w_per_hz + channel.interference_w
            return b * np.log2(1.0 + channel.signal_w / denom)
        return rate_bps(channel.signal_w, b, channel.interference_w, self.params.noise_psd_w_per_hz,
                        channel.noise_factor)
