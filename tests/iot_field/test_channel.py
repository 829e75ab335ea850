"""Channel model: eqs. (1)-(5), the LoS rule and the robustness variant (MODEL.md 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iot_field.channel import (
    ChannelModel,
    ChannelParams,
    SlotChannel,
    beam_radius_m,
    dbm_to_w,
    gain_from_loss_db,
    is_los,
    jammer_gain,
    los_table,
    path_loss_db,
    rate_bps,
    segment_cells,
    sinr,
)
from uav_sim.world import GridMap


# ---- eq. (1) path loss and gain ----------------------------------------------------------------
def test_path_loss_los_30m():
    # 10 * 2.27 * log10(30) = 22.7 * 1.4771213 = 33.5307 dB
    assert float(path_loss_db(30.0, True)) == pytest.approx(33.5307, abs=1e-4)


def test_path_loss_nlos_100m():
    # 10 * 3.64 * log10(100) = 36.4 * 2 = 72.8 dB
    assert float(path_loss_db(100.0, False)) == pytest.approx(72.8, abs=1e-12)


def test_path_loss_adds_shadowing_and_vectorises():
    # d = 10 m: log10 = 1 -> LoS 22.7 dB, NLoS 36.4 dB; plus eta = 1.5 / -2 dB
    out = path_loss_db(np.array([10.0, 10.0]), np.array([True, False]), shadowing_db=np.array([1.5, -2.0]))
    assert out == pytest.approx([24.2, 34.4], abs=1e-12)


def test_gain_from_loss():
    # h = 10^(-L/10): 30 dB -> 1e-3 ; 72.8 dB -> 10^-7.28 = 5.2481e-8 ; 0 dB -> 1
    assert float(gain_from_loss_db(30.0)) == pytest.approx(1e-3, rel=1e-12)
    assert float(gain_from_loss_db(72.8)) == pytest.approx(5.2481e-8, rel=1e-4)
    assert float(gain_from_loss_db(0.0)) == 1.0


def test_dbm_to_w():
    # P[W] = 10^((dBm - 30) / 10): 30 dBm = 1 W, 10 dBm = 0.01 W, 50 dBm = 100 W
    assert dbm_to_w([10.0, 30.0, 50.0]) == pytest.approx([0.01, 1.0, 100.0], rel=1e-12)


# ---- eqs. (2)-(3) jammer ------------------------------------------------------------------------
@pytest.mark.parametrize("deg,radius,gain", [
    (30.0, 8.0385, 55.7128),   # 30 tan(15 deg) = 30 * 0.267949 ; 4 / 0.267949^2 = 4 / 0.0717968
    (60.0, 17.3205, 12.0),     # 30 tan(30 deg) = 30 / sqrt(3) ; 4 / tan^2(30 deg) = 4 / (1/3) = 12
    (90.0, 30.0, 4.0),         # 30 tan(45 deg) = 30 ; 4 / 1 = 4
])
def test_jammer_beam_radius_and_gain(deg, radius, gain):
    theta = math.radians(deg)
    assert float(beam_radius_m(theta, 30.0)) == pytest.approx(radius, abs=1e-4)
    assert float(jammer_gain(theta, 0.0, 30.0)) == pytest.approx(gain, abs=1e-4)
    assert float(jammer_gain(theta, radius - 1e-3, 30.0)) == pytest.approx(gain, abs=1e-4)  # inside the lobe
    assert float(jammer_gain(theta, radius + 1e-3, 30.0)) == 0.0  # just outside: 0
    # G_s scales the gain linearly: 4 G_s / tan^2
    assert float(jammer_gain(theta, 0.0, 30.0, isotropic_gain=2.0)) == pytest.approx(2 * gain, abs=1e-3)


def test_jammer_gain_at_exact_radius_is_inside():
    # Eq. (3) uses d_m <= H tan(theta/2): the boundary belongs to the main lobe.
    assert float(jammer_gain(math.radians(90.0), 30.0, 30.0)) == pytest.approx(4.0)


# ---- eqs. (4)-(5) SINR and rate -----------------------------------------------------------------
def test_sinr_and_rate_small_numbers():
    # b = 1e5 Hz, S_N = 1e-17 W/Hz -> noise b S_N = 1e-12 W
    # signal 7e-12 W, no jammer: SINR = 7e-12 / 1e-12 = 7 ; C = 1e5 log2(8) = 3e5 bit/s
    assert float(sinr(7e-12, 1e5, 0.0, 1e-17)) == pytest.approx(7.0, rel=1e-12)
    assert float(rate_bps(7e-12, 1e5, 0.0, 1e-17)) == pytest.approx(3e5, rel=1e-12)
    # add interference 6e-12 W: SINR = 7e-12 / 7e-12 = 1 ; C = 1e5 log2(2) = 1e5
    assert float(sinr(7e-12, 1e5, 6e-12, 1e-17)) == pytest.approx(1.0, rel=1e-12)
    assert float(rate_bps(7e-12, 1e5, 6e-12, 1e-17)) == pytest.approx(1e5, rel=1e-12)
    # residual-interference form: (1 + a) b S_N with 1 + a = 2: 2e-12 + 5e-12 = 7e-12 -> SINR 1
    assert float(rate_bps(7e-12, 1e5, 5e-12, 1e-17, noise_factor=2.0)) == pytest.approx(1e5, rel=1e-12)


def test_rate_vector_over_nodes():
    # Two nodes, b = [2e5, 3e5] Hz -> noise [2e-12, 3e-12] W; signals [6e-12, 45e-12] W, no jammer:
    # SINR = [3, 15] -> C = [2e5 * 2, 3e5 * 4] = [4e5, 1.2e6] bit/s
    r = rate_bps(np.array([6e-12, 45e-12]), np.array([2e5, 3e5]), 0.0, 1e-17)
    assert r == pytest.approx([4e5, 1.2e6], rel=1e-12)


@pytest.mark.parametrize("interference", [0.0, 1e-12])
def test_rate_zero_for_zero_bandwidth(interference):
    r = rate_bps(np.array([1e-9, 1e-9]), np.array([0.0, 1e5]), interference, 1e-17)
    assert r[0] == 0.0
    assert np.all(np.isfinite(r)) and r[1] > 0.0


# ---- line of sight --------------------------------------------------------------------------------
def _mask_cells(mask):
    ys, xs = np.nonzero(mask)
    return {(int(x), int(y)) for x, y in zip(xs, ys)}


def test_segment_cells_diagonal_skips_corner_neighbours():
    # (0,0) -> (2,2): centres (0.5,0.5) -> (2.5,2.5) pass exactly through the corners (1,1) and (2,2);
    # (1,0), (0,1), (2,1), (1,2) are only grazed at a corner, so they are not touched.
    assert _mask_cells(segment_cells((0, 0), (2, 2), 3)) == {(0, 0), (1, 1), (2, 2)}


def test_segment_cells_shallow_slope_through_a_corner():
    # (0,0) -> (3,1): y = 0.5 + (x - 0.5) / 3.  x in [1,2]: y in [0.667, 1] -> cell (1,0);
    # at x = 2, y = 1 exactly (the corner shared by (1,0), (2,0), (1,1), (2,1)); x in [2,3]: y in [1, 1.333]
    # -> cell (2,1).  (2,0) and (1,1) are only grazed at that corner.
    assert _mask_cells(segment_cells((0, 0), (3, 1), 4)) == {(0, 0), (1, 0), (2, 1), (3, 1)}


def test_segment_cells_along_a_row_and_zero_length():
    # y = 2.5 stays inside row 2: cells x = 0..4 of that row, nothing above or below.
    assert _mask_cells(segment_cells((0, 2), (4, 2), 5)) == {(x, 2) for x in range(5)}
    # zero-length segment: the own cell only
    assert _mask_cells(segment_cells((3, 1), (3, 1), 5)) == {(3, 1)}


# 5x5 map with one C cell at (2,2) (rows north to south).
C_MAP = GridMap((".....", ".....", "..C..", ".....", "....."))


def test_los_table_one_obstacle_by_hand():
    # Ground cell (4,2), C at (2,2) = square [2,3] x [2,3].  UAV cells whose segment (from the cell centre
    # to (4.5, 2.5)) crosses that square's interior:
    #   (0,2), (1,2): along y = 2.5 -> through (2,2)
    #   (0,1): slope 1/4, y(2.5) = 2.0, y(3) = 2.125 -> enters the square
    #   (0,3): mirror image of (0,1)
    #   (2,2): the UAV's own cell is included
    # Not crossing: (1,1): slope 1/3, y(3) = 2.0 exactly -> grazes the corner (3,2) only; (1,3) likewise;
    #   (0,0): y(3) = 1.75; (2,1): y stays in [1.5, 1.75]; every cell with x >= 3 stays at x >= 3.
    table = los_table(C_MAP, [(4, 2)])
    nlos = {(i % 5, i // 5) for i in range(25) if not table[i, 0]}
    assert nlos == {(0, 1), (0, 2), (0, 3), (1, 2), (2, 2)}


def test_los_ground_cell_excluded_uav_cell_included():
    # Ground point on the C cell itself: its own cell does not block -> (0,0) -> (2,2) is LoS
    # (the segment touches only (0,0), (1,1), (2,2), and (2,2) is excluded).
    assert is_los(C_MAP, (0, 0), (2, 2))
    # The UAV over the C cell: its own cell is included -> NLoS to anything, even a neighbour.
    assert not is_los(C_MAP, (2, 2), (3, 2))
    assert not is_los(C_MAP, (2, 2), (0, 0))


def test_los_corner_graze_rule():
    # C at (1,0) only: the diagonal (0,0) -> (2,2) touches (1,0) only at its corner (1,1) -> LoS;
    # the shallow segment (0,0) -> (3,1) crosses the interior of (1,0) -> NLoS.
    world = GridMap(("....", "....", "....", ".C.."))
    assert is_los(world, (0, 0), (2, 2))
    assert not is_los(world, (0, 0), (3, 1))
    # C at (2,0): (0,0) -> (3,1) only grazes its corner (2,1) -> LoS
    world = GridMap(("....", "....", "....", "..C."))
    assert is_los(world, (0, 0), (3, 1))


def test_f_cells_do_not_block_b_cells_do():
    # F is a flight obstacle only (does not block radio); B blocks.
    assert is_los(GridMap(("...", ".F.", "...")), (0, 1), (2, 1))
    assert not is_los(GridMap(("...", ".B.", "...")), (0, 1), (2, 1))


# ---- the precomputed model --------------------------------------------------------------------------
def _model(params=ChannelParams(), nodes=((2, 2),), jammers=((4, 0),)):
    # 5x5 free map, d_cell 20 m, H 30 m
    world = GridMap(tuple("....." for _ in range(5)))
    return ChannelModel(world, list(nodes), list(jammers), 30.0, params)


def test_model_distances_and_mean_loss():
    m = _model()
    c = m.cell_index((2, 2))  # over the node: d = H = 30 m
    assert c == 2 * 5 + 2
    assert m.distance_m[c, 0] == pytest.approx(30.0)
    assert m.mean_loss_db[c, 0] == pytest.approx(33.5307, abs=1e-4)  # 22.7 log10(30)
    c = m.cell_index((3, 2))  # one cell east: sqrt(20^2 + 30^2) = 36.0555 m; 22.7 * 1.556972 = 35.3433 dB
    assert m.distance_m[c, 0] == pytest.approx(36.0555, abs=1e-4)
    assert m.mean_loss_db[c, 0] == pytest.approx(35.3433, abs=1e-4)
    assert m.shadowing_std_db[c, 0] == pytest.approx(math.sqrt(2.0))
    assert m.noise_w == pytest.approx(0.5e6 * 1e-17)  # B S_N = 5e-12 W


def test_model_jammer_gain_footprint():
    # Jammer at (4,0) with 90 deg beam (radius 30 m), P = 1 W: G = 4 where the horizontal distance <= 30 m:
    # (4,0): 0 m ; (3,0), (4,1): 20 m ; (3,1): 28.28 m -> inside ; (2,0): 40 m, (2,1): 44.7 m -> outside
    m = _model()
    m.set_jammers(np.array([1.0]), np.array([math.radians(90.0)]))
    inside = {(4, 0), (3, 0), (4, 1), (3, 1)}
    for y in range(5):
        for x in range(5):
            expected = 4.0 if (x, y) in inside else 0.0
            assert m.jammer_eirp_w[m.cell_index((x, y)), 0] == pytest.approx(expected)
    # mean interference over the jammer: P G h = 1 * 4 * 10^(-33.5307/10) = 4 * 10^-3.35307
    #   = 4 * 4.43542e-4 = 1.77417e-3 W
    assert m.mean_interference_w()[m.cell_index((4, 0))] == pytest.approx(1.77417e-3, rel=1e-4)
    assert m.mean_interference_w()[m.cell_index((0, 4))] == 0.0


def test_model_shadowing_statistics():
    # Over the node (LoS, d = 30 m): L = 33.5307 + eta, eta ~ N(0, 2) -> std sqrt(2) = 1.4142 dB.
    m = _model()
    rng = np.random.default_rng(5)
    losses = []
    for _ in range(4000):
        ch = m.draw_slot((2, 2), rng)
        losses.append(-10.0 * math.log10(ch.signal_w[0] / 0.1))  # signal = P_i h with P_i = 0.1 W
    losses = np.array(losses)
    # standard errors: mean 1.414 / 63 = 0.022 ; std about 0.016
    assert losses.mean() == pytest.approx(33.5307, abs=0.1)
    assert losses.std() == pytest.approx(math.sqrt(2.0), abs=0.08)


def test_nlos_shadowing_std():
    # Node at (4,2) behind C (2,2) from (0,2): NLoS, sigma^2 = 5 -> std 2.2361 dB
    world = GridMap((".....", ".....", "..C..", ".....", "....."))
    m = ChannelModel(world, [(4, 2)], [], 30.0)
    c = m.cell_index((0, 2))
    assert not m.los[c, 0]
    assert m.shadowing_std_db[c, 0] == pytest.approx(math.sqrt(5.0))
    # d = sqrt(80^2 + 30^2) = 85.44 m ; 36.4 * log10(85.44) = 36.4 * 1.931662 = 70.3125 dB
    assert m.mean_loss_db[c, 0] == pytest.approx(70.3125, abs=1e-3)


def _paired_draws(params, cell=(4, 0), n=300):
    """Same seed, with and without the robustness variant: the standard normals come first in both."""
    base = _model()
    rob = _model(params)
    for m in (base, rob):
        m.set_jammers(np.array([1.0]), np.array([math.radians(90.0)]))
    out = []
    for seed in range(n):
        a = base.draw_slot(cell, np.random.default_rng(seed))
        b = rob.draw_slot(cell, np.random.default_rng(seed))
        out.append((a, b))
    return out


def test_robust_csi_only_lowers_signal_and_raises_interference():
    # eps ~ U(0, 3 dB): h_i * 10^(-eps/10) in [0.5012, 1] h_i ; h_j * 10^(+eps/10) in [1, 1.9953] h_j
    for a, b in _paired_draws(ChannelParams(delta_csi_db=3.0)):
        ratio_s = b.signal_w[0] / a.signal_w[0]
        ratio_i = b.interference_w / a.interference_w
        assert 10 ** (-0.3) - 1e-12 <= ratio_s <= 1.0 + 1e-12
        assert 1.0 - 1e-12 <= ratio_i <= 10 ** 0.3 + 1e-12
        assert b.noise_factor == 1.0


def test_robust_residual_interference_noise_factor():
    # a ~ Exponential(mean 0.5) -> 1 + a >= 1 and mean(a) = 0.5 (std 0.5 ; 2000 draws -> s.e. 0.011)
    m = _model(ChannelParams(delta_inf=0.5))
    rng = np.random.default_rng(11)
    factors = np.array([m.draw_slot((2, 2), rng).noise_factor for _ in range(2000)])
    assert np.all(factors >= 1.0)
    assert (factors - 1.0).mean() == pytest.approx(0.5, abs=0.05)


def test_robustness_off_by_default():
    m = _model()
    ch = m.draw_slot((2, 2), np.random.default_rng(0))
    assert ch.noise_factor == 1.0


def test_rates_use_noise_factor():
    # One node, b = B = 5e5 Hz -> noise 5e-12 W. signal 1.5e-11, no jammer, 1 + a = 1: SINR 3 -> 5e5 * 2 = 1e6;
    # 1 + a = 3: SINR = 1.5e-11 / 1.5e-11 = 1 -> 5e5 bit/s.
    m = _model()
    ch = SlotChannel(np.array([1.5e-11]), 0.0, 1.0)
    assert m.rates_bps(ch, np.array([5e5])) == pytest.approx([1e6])
    ch = SlotChannel(np.array([1.5e-11]), 0.0, 3.0)
    assert m.rates_bps(ch, np.array([5e5])) == pytest.approx([5e5])


def test_vectorised_los_table_equals_the_pairwise_rule():
    from hdrl_planner.layouts import random_scenario_dict
    from hdrl_planner.scenario import load_scenario, scenario_from_dict
    from iot_field.channel import los_table, los_table_reference

    scenarios = [load_scenario(k) for k in "123"]
    scenarios += [scenario_from_dict(random_scenario_dict(s), f"r{s}") for s in range(6)]
    for sc in scenarios:
        # nodes and jammers, plus a corner, a C/B cell and a free cell as ground points
        blocked = [(int(x), int(y)) for y, x in zip(*np.nonzero(sc.world.comm_obstacle))][:1]
        ground = list(sc.node_cells) + list(sc.jammer_cells) + [(0, 0), (15, 15)] + blocked
        table = los_table(sc.world, ground)
        assert np.array_equal(table, los_table_reference(sc.world, ground)), sc.name
        assert 0 < table.sum() < table.size  # neither all LoS nor all NLoS on these maps
