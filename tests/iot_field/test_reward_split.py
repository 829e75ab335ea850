"""The reward-aware bandwidth split (iot_field.reward_split): r_lo of eq. 12 instead of the data alone."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from iot_field.bandwidth import optimal_split, slot_data_mb
from iot_field.reward_split import reward_aware_split, slot_reward

N0 = 1e-17  # S_N, W/Hz
B = 5e5  # Hz
XI = 0.001  # eq. 8 threshold, Mb
CF = 1.5  # collection_factor
GROWTH, STORAGE = 0.2, 65.0


def _reward(b, s, interference, d):
    return slot_reward(b, s, interference, d, N0, 1.0, 0.25, GROWTH, STORAGE, XI, CF, -1.0)


# ---- (1) a case by hand ---------------------------------------------------------------------------
def test_saving_a_weak_node_at_the_cap_by_hand():
    # Bands in MHz, so with slot 0.25 s: q = 0.25 * b * log2(1 + s' / b) Mb, s' = s / (S_N * 1 MHz)
    # (I = 0).  Weak node 1: s1 = 4e-12 W -> s1' = 0.4, D_1 = 64.9 (at risk: need = 64.9 + 0.2 - 65
    # = 0.1 Mb).  Strong node 2: s2 = 1.4e-11 W -> s2' = 1.4, D_2 = 30 (plenty).  B = 0.6 MHz.
    # Throughput-optimal (I = 0, no cap binding): b_i proportional to s_i, common SNR x = (0.4 + 1.4)
    # / 0.6 = 3, log2(4) = 2: b = (0.4/3, 1.4/3), q = 0.5 b = (0.0667, 0.2333), total 0.25 * 0.6 * 2
    # = 0.3 Mb.  Node 1 delivers 0.0667 < 0.1: 64.9 - 0.0667 + 0.2 >= 65, at the cap.
    #   r_lo(optimal) = 1.5 * 0.3 - 1 = -0.55.
    # Saving node 1: the smallest band with q_1 = 0.1 is b_1 = 0.4 (SNR 1: 0.25 * 0.4 * log2 2 = 0.1);
    # more would only take band from node 2, whose marginal is higher (the unconstrained optimum
    # gives node 1 less).  Node 2 gets 0.2 MHz, SNR 1.4 / 0.2 = 7: q_2 = 0.25 * 0.2 * log2 8 = 0.15.
    #   r_lo(reward-aware) = 1.5 * (0.1 + 0.15) - 0 = 0.375,  gain 0.925.
    # Tolerance: node 1 delivers 0.1 + 1e-9 Mb (the margin below the cap), which costs node 2
    # ~1e-9 / q_1'(0.4) * q_2'(0.2) = 1e-9 / 0.0697 * 0.434 ~ 6e-9 Mb: r_lo is ~1e-8 below 0.375.
    s = np.array([4e-12, 1.4e-11])
    d = np.array([64.9, 30.0])
    total = 6e5
    b_opt = optimal_split(s, 0.0, d, total, N0)
    b_ra = reward_aware_split(s, 0.0, d, total, N0)
    assert b_opt == pytest.approx([0.4e6 / 3, 1.4e6 / 3], rel=1e-12)
    assert b_ra == pytest.approx([4e5, 2e5], rel=1e-6)
    assert b_ra.sum() == pytest.approx(total, rel=1e-12)
    q_ra = slot_data_mb(b_ra, s, 0.0, N0)
    need = 64.9 + GROWTH - STORAGE
    assert q_ra[0] > need and (d[0] - q_ra[0]) + GROWTH < STORAGE  # node 1 below the cap after growth
    r_opt, r_ra = _reward(b_opt, s, 0.0, d), _reward(b_ra, s, 0.0, d)
    assert r_opt == pytest.approx(-0.55, abs=1e-12)
    assert r_ra == pytest.approx(0.375, abs=1e-7)
    assert r_ra - r_opt == pytest.approx(0.925, abs=1e-7)


# ---- (2) no node at risk: the throughput-optimal split, unchanged -----------------------------------
@pytest.mark.parametrize("interference", [0.0, 3e-12])
def test_no_node_at_risk_is_optimal_split(interference):
    s = np.array([2e-8, 3e-10, 5e-12, 1e-7])
    d = np.array([64.79, 10.0, 0.0, 40.0])  # 64.79 + 0.2 < 65
    expected = optimal_split(s, interference, d, B, N0)
    assert np.array_equal(reward_aware_split(s, interference, d, B, N0), expected)


def test_slot_reward_is_the_field_and_the_reward():
    from hdrl_planner.config import RewardParams
    from hdrl_planner.rewards import lower_reward
    from iot_field.channel import SlotChannel
    from iot_field.field import IoTFieldSim
    from uav_sim.world import GridMap

    d = [64.9, 65.0, 3.0]
    s = np.array([4e-12, 2e-9, 1e-8])
    b = np.array([1e5, 1e5, 3e5])
    field = IoTFieldSim(GridMap(tuple("...." for _ in range(4))), [(0, 0), (3, 3), (0, 3)], d, [(3, 0)], 30.0)
    field.slot_channel = SlotChannel(s, 1e-12, 1.0)
    out = field.apply_split(b)
    expected = lower_reward(float(out.collected_mb.sum()), out.nodes_at_capacity, RewardParams())
    assert out.nodes_at_capacity >= 1
    assert slot_reward(b, s, 1e-12, d, N0, 1.0, 0.25, GROWTH, STORAGE, XI, CF, -1.0) == expected


def test_many_nodes_at_risk_use_prefixes():
    # 6 nodes at risk (more than 4: ordered by the band they need, prefixes tried)
    s = np.array([3e-12, 5e-12, 8e-12, 2e-11, 1e-10, 1e-9, 1e-7])
    d = np.array([64.95, 64.9, 64.85, 65.0, 64.9, 65.0, 50.0])
    b = reward_aware_split(s, 1e-13, d, B, N0)
    b_opt = optimal_split(s, 1e-13, d, B, N0)
    assert np.all(b >= 0.0) and b.sum() == pytest.approx(B, rel=1e-9)
    assert _reward(b, s, 1e-13, d) > _reward(b_opt, s, 1e-13, d)


# ---- (3) random slots: valid, never worse than optimal_split, as good as a grid search -----------------
def _log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: 10.0 ** e)


# the brief's range 1e-16..1e-9 W plus realistic links (P_i = 0.1 W, gain 1e-7..1e-5: a few Mb per slot)
_signal = st.one_of(_log_uniform(1e-16, 1e-9), _log_uniform(1e-8, 1e-6))
_interference = st.one_of(st.just(0.0), _log_uniform(1e-16, 1e-10))
_data = st.one_of(st.floats(0.0, 65.0), st.floats(64.8, 65.0), st.sampled_from([65.0, 64.9, 64.8]))


def _grid_best(s, interference, d, steps):
    """The best r_lo over all splits on a 1/steps grid of B."""
    n = s.size
    best = -math.inf
    for cut in itertools.combinations(range(steps + n - 1), n - 1):  # stars and bars
        parts = np.diff(np.concatenate(([-1], cut, [steps + n - 1]))) - 1
        best = max(best, _reward(B * parts / steps, s, interference, d))
    return best


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 3), data=st.data(), interference=_interference)
def test_reward_aware_split_random(n, data, interference):
    s = np.array(data.draw(st.lists(_signal, min_size=n, max_size=n)))
    d = np.array(data.draw(st.lists(_data, min_size=n, max_size=n)))
    b = reward_aware_split(s, interference, d, B, N0)
    assert np.all(np.isfinite(b)) and np.all(b >= 0.0)
    assert b.sum() == pytest.approx(B, rel=1e-9)
    r = _reward(b, s, interference, d)
    assert r >= _reward(optimal_split(s, interference, d, B, N0), s, interference, d) - 1e-9
    # Every at-risk node set is tried (<= 4), each with its exact constrained optimum, so r_lo is
    # the best over all splits up to eq. 8's threshold, which the split ignores: a node given
    # 0 < q < xi collects nothing, at most CF * XI per node (module docstring); 1e-6 covers rounding.
    grid = _grid_best(s, interference, d, 200 if n == 2 else 20)
    assert r >= grid - (CF * XI * n + 1e-6)


def test_a_reservation_that_falls_an_ulp_short_is_raised():
    # found by hypothesis: node 2 (s = 2.99e-14 W, D = 64.80078125 Mb, I = 1.38e-16 W) is saved by
    # delivering xi = 0.001 Mb; the band whose q(b (1 - 1e-15)) reaches 0.001 had q(b) =
    # 0.0009999999999999998 (log2 rounding), so eq. 8 collected nothing and the split paid r_ls = -1.
    # Saving it is worth it (grid best 1.389 against 0.435), so the split must now deliver >= xi.
    s = np.array([1e-9, 2.987019850245958e-14])
    d = np.array([1.0, 64.80078125])
    interference = 1.3823722273578997e-16
    b = reward_aware_split(s, interference, d, B, N0)
    q = slot_data_mb(b, s, interference, N0, 1.0, 0.25)
    assert q[1] >= XI
    assert _reward(b, s, interference, d) >= _grid_best(s, interference, d, 200) - (CF * XI * 2 + 1e-6)


# ---- (6) a training label's margin below the cap ----------------------------------------------------
def test_a_save_margin_leaves_the_node_that_far_below_the_cap_by_hand():
    # As in (1), bands in MHz, q = 0.25 b log2(1 + s' / b) Mb.  Weak node 1: s1' = 0.4, D_1 = 64.85
    # (need = 64.85 + 0.2 - 65 = 0.05 Mb).  Strong node 2: s2' = 3.0, D_2 = 30.  B = 0.6 MHz.
    # Throughput-optimal: b proportional to s, b_1 = 0.6 * 0.4 / 3.4 = 0.0706, SNR 3.4 / 0.6 = 5.667,
    # q_1 = 0.25 * 0.0706 * log2(6.667) = 0.0483 < 0.05: node 1 ends at the cap.
    # With a margin of 0.05 Mb node 1 must deliver 0.1 Mb: b_1 = 0.4 (SNR 1, 0.25 * 0.4 * 1 = 0.1),
    # node 2 gets 0.2 MHz at SNR 15: q_2 = 0.25 * 0.2 * log2 16 = 0.2.  r_lo = 1.5 * (0.1 + 0.2) = 0.45,
    # and node 1 ends at 64.85 - 0.1 + 0.2 = 64.95, the margin below D_max.  The exact save (no margin)
    # delivers only 0.05 from node 1 and leaves node 2 more band, so its r_lo is higher.
    s = np.array([4e-12, 3e-11])
    d = np.array([64.85, 30.0])
    total = 6e5
    b_exact = reward_aware_split(s, 0.0, d, total, N0)
    b_margin = reward_aware_split(s, 0.0, d, total, N0, save_margin_mb=0.05)
    assert b_margin == pytest.approx([4e5, 2e5], rel=1e-6) and b_margin.sum() == pytest.approx(total, rel=1e-12)
    q_exact, q_margin = slot_data_mb(b_exact, s, 0.0, N0), slot_data_mb(b_margin, s, 0.0, N0)
    assert q_margin == pytest.approx([0.1, 0.2], abs=1e-7)
    assert q_exact[0] == pytest.approx(0.05, abs=1e-8)
    assert _reward(b_margin, s, 0.0, d) == pytest.approx(0.45, abs=1e-6)
    assert _reward(b_margin, s, 0.0, d) < _reward(b_exact, s, 0.0, d)


def test_a_margin_the_whole_band_cannot_deliver_falls_back_to_the_exact_save():
    # The case of (1): node 1 needs 0.1 Mb; with a margin of 0.1 it would need 0.2 Mb, more than the
    # whole band gives it (q_1 < 0.25 * 0.4 / ln 2 = 0.144 Mb for any b), so it is saved by a hair.
    s = np.array([4e-12, 1.4e-11])
    d = np.array([64.9, 30.0])
    exact = reward_aware_split(s, 0.0, d, 6e5, N0)
    np.testing.assert_array_equal(reward_aware_split(s, 0.0, d, 6e5, N0, save_margin_mb=0.1), exact)


# ---- (7) the steady save decision (a training label) ------------------------------------------------
def test_the_steady_decision_saves_at_the_cap_the_node_it_saves_just_below_by_hand():
    # Bands in MHz, q = 0.25 b log2(1 + s' / b) Mb (I = 0).  Weak node 1: s1' = 3; strong node 2:
    # s2' = 1e4, D_2 = 60 (plenty).  B = 0.5 MHz, margin m = 0.1, d_inc = 0.2.
    # D_1 = 64.9: need 0.1, with the margin 0.2 Mb: b_1 = 0.2 (0.25 * 0.2 * log2(1 + 15) = 0.2); node 2
    #   gets 0.3: q_2 = 0.075 log2(1 + 1e4 / 0.3) = 1.1269.  r_lo = 1.5 (0.2 + 1.1269) = 1.990.
    #   Giving node 1 up: b proportional to s, q = 0.125 log2(1 + 10003 / 0.5) = 1.7860 Mb, of which
    #   node 1's share 3 / 10003 (5.4e-4 Mb) is below xi (eq. 8: not collected), so
    #   r_lo = 1.5 * 1.7860 * 10000 / 10003 - 1 = 1.678.  So both decisions save it (and agree).
    # D_1 = 65.0: need 0.2, with the margin 0.3 Mb: b_1 solves b log2(1 + 3 / b) = 1.2, 0.381 MHz,
    #   and node 2's 0.119 MHz gives 0.4867: r_lo = 1.5 (0.3 + 0.4867) = 1.180 < 1.678, so the slot
    #   decision gives node 1 up.  The steady one decides as at 64.9 (its level once saved) and
    #   reserves the actual need + m: node 1 delivers 0.3 Mb and ends at 64.9.
    s = np.array([3e-11, 1e-7])
    kw = dict(save_margin_mb=0.1)
    below = np.array([64.9, 60.0])
    for decision in ("slot", "steady"):
        b = reward_aware_split(s, 0.0, below, B, N0, save_decision=decision, **kw)
        assert b == pytest.approx([2e5, 3e5], rel=1e-6)
        assert _reward(b, s, 0.0, below) == pytest.approx(1.5 * (0.2 + 0.075 * math.log2(1 + 1e4 / 0.3)), abs=1e-6)
    at_cap = np.array([65.0, 60.0])
    slot = reward_aware_split(s, 0.0, at_cap, B, N0, **kw)
    steady = reward_aware_split(s, 0.0, at_cap, B, N0, save_decision="steady", **kw)
    q_slot, q_steady = slot_data_mb(slot, s, 0.0, N0), slot_data_mb(steady, s, 0.0, N0)
    assert 65.0 - q_slot[0] + GROWTH >= STORAGE  # given up: at the cap
    assert q_steady[0] == pytest.approx(0.3, abs=1e-7) and steady.sum() == pytest.approx(B, rel=1e-12)
    assert steady[0] / 1e6 * math.log2(1 + 3 / (steady[0] / 1e6)) == pytest.approx(1.2, abs=1e-6)
    assert _reward(slot, s, 0.0, at_cap) == pytest.approx(1.5 * 0.125 * math.log2(1 + 10003 / 0.5) * 1e4 / 10003 - 1,
                                                          abs=1e-6)
    assert _reward(steady, s, 0.0, at_cap) == pytest.approx(1.180, abs=1e-3)
    with pytest.raises(ValueError, match="save_decision"):
        reward_aware_split(s, 0.0, at_cap, B, N0, save_decision="always")


def test_the_steady_decision_saves_what_the_band_can_hold_of_its_set_by_hand():
    # Two weak nodes (s' = 3, as above) at the cap, D = 65, and the strong node 2 (s' = 1e4, D = 60);
    # m = 0.1.  Decided as at 64.9 (need 0.1 + m = 0.2 Mb: b = 0.2 MHz each), saving both is best:
    #   both: node 2 gets 0.2 MHz, q_2 = 0.05 log2(1 + 1e4 / 0.2) = 0.780, r = 1.5 (0.4 + 0.780) = 1.77;
    #   one: q_2 = 0.1 log2(1 + 1e4 / 0.4) = 1.461, r = 1.5 (0.2 + 1.461) - 1 = 1.49;
    #   none: r = 1.5 * 0.15 log2(1 + 10006 / 0.6) * 1e4 / 10006 - 2 = 1.15 (the weak shares are below xi).
    # At the actual need (0.2 + m = 0.3 Mb) each weak node needs 0.381 MHz (above): with B = 0.6 MHz
    # the band holds one of them, not both.  The label saves the cheaper (the first, a tie): node 0
    # delivers 0.3 Mb and ends at 64.9, node 1 stays at the cap; node 2 gets the 0.219 MHz left
    # (node 1 a sliver), q_2 = 0.25 * 0.219 log2(1 + 1e4 / 0.219) = 0.847, r = 1.5 (0.3 + 0.847) - 1
    # = 0.721.  (Until 2026-12-25 the label then saved neither: the optimal split, both at the cap.)
    s = np.array([3e-11, 3e-11, 1e-7])
    d = np.array([65.0, 65.0, 60.0])
    b = reward_aware_split(s, 0.0, d, 6e5, N0, save_margin_mb=0.1, save_decision="steady")
    q = slot_data_mb(b, s, 0.0, N0)
    assert q[0] == pytest.approx(0.3, abs=1e-7) and 65.0 - q[1] + GROWTH >= STORAGE
    assert b[0] == pytest.approx(3.81004e5, rel=1e-5) and b.sum() == pytest.approx(6e5, rel=1e-12)
    assert q[2] == pytest.approx(0.25 * 0.21893 * math.log2(1 + 1e4 / 0.21893), rel=1e-3)
    assert _reward(b, s, 0.0, d) == pytest.approx(0.721, abs=1e-3)
    # with B = 0.9 MHz the band holds both: each delivers 0.3 Mb
    q = slot_data_mb(reward_aware_split(s, 0.0, d, 9e5, N0, save_margin_mb=0.1, save_decision="steady"), s, 0.0, N0)
    assert q[:2] == pytest.approx([0.3, 0.3], abs=1e-7)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 4), data=st.data(), interference=_interference, margin=st.sampled_from([0.0, 0.1, 0.5]))
def test_the_steady_decision_is_a_split_and_the_slot_one_where_no_node_is_at_risk(n, data, interference, margin):
    # invariants: finite, non-negative, sums to B; with every node below D_max - d_inc it is the
    # slot decision's split exactly (nothing to decide)
    s = np.array(data.draw(st.lists(_signal, min_size=n, max_size=n)))
    d = np.array(data.draw(st.lists(_data, min_size=n, max_size=n)))
    b = reward_aware_split(s, interference, d, B, N0, save_margin_mb=margin, save_decision="steady")
    assert np.all(np.isfinite(b)) and np.all(b >= 0.0)
    assert b.sum() == pytest.approx(B, rel=1e-9)
    safe = np.minimum(d, STORAGE - GROWTH - 0.01)
    np.testing.assert_array_equal(
        reward_aware_split(s, interference, safe, B, N0, save_margin_mb=margin, save_decision="steady"),
        reward_aware_split(s, interference, safe, B, N0, save_margin_mb=margin))
