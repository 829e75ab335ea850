"""The per-slot optimal bandwidth split (iot_field.bandwidth): concavity, optimality against brute
force and against simple splits, exact sums, and hand-computable cases."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from iot_field.bandwidth import band_to_send_hz, optimal_split, slot_data_mb

B = 5e5  # Hz
SN = 1e-17  # W/Hz
TAU = 0.25  # s
KAPPA = TAU / 1e6  # Mb per (Hz * bit/s/Hz)


def objective(b, s, interference, d, noise_factor=1.0):
    """sum_i min(q_i(b_i), D_i) with the simulator's q (slot_data_mb).  b may be [..., n]."""
    q = slot_data_mb(np.asarray(b, dtype=float), s, interference, SN, noise_factor, TAU)
    return np.minimum(q, d).sum(axis=-1)


def split(s, interference, d, noise_factor=1.0):
    return optimal_split(np.asarray(s, float), interference, np.asarray(d, float), B, SN, noise_factor, TAU)


def assert_valid(b, n):
    assert b.shape == (n,)
    assert np.all(np.isfinite(b)) and np.all(b >= 0.0)
    assert abs(b.sum() - B) <= 1e-12 * B


def tol(value):
    """What the solver may lose against a brute-force optimum: rounding only.  (When I >> n0 B the
    marginals differ by ~1e-12 relative across the band, so b is defined to ~1e-6 there, but the
    objective only to second order: 1e-10 relative is still far below any grid's resolution.)"""
    return 1e-10 * abs(value) + 1e-13


# ---- concavity (the premise of the KKT solution) ----------------------------------------------
@pytest.mark.parametrize("interference", [0.0, 1e-16, 1e-13, 1e-11, 1e-8, 1e-3])
@pytest.mark.parametrize("signal", [1e-13, 1e-10, 1e-7, 1e-4])
def test_q_is_concave_and_increasing_in_b(signal, interference):
    # q(b) = tau * b * ln(1 + s / (n0 b + I)) / ln 2 in full precision (log1p), on a uniform grid
    # over [0, B] and on a log grid near 0, where the curvature is largest when I = 0.
    for b in (np.linspace(0.0, B, 4001), np.concatenate(([0.0], np.logspace(-6, math.log10(B), 4000)))):
        with np.errstate(divide="ignore", invalid="ignore"):
            q = np.where(b > 0, KAPPA * b * np.log1p(signal / (SN * b + interference)) / math.log(2), 0.0)
        assert np.all(np.diff(q) > 0.0)
        slopes = np.diff(q) / np.diff(b)
        assert np.all(np.diff(slopes) <= 1e-12 * slopes[:-1])  # non-increasing slopes (rounding aside)


def test_q_second_derivative_sign_formula():
    # f(b) = b ln(w/u), u = n0 b + I, w = u + s:  f'' = n0 (1/u - 1/w) (b n0 (1/u + 1/w) - 2).
    # The last factor is < 0 because b n0 / u <= 1 and b n0 / w < 1; check it and f'' against
    # a central finite difference.
    rng = np.random.default_rng(3)
    for _ in range(200):
        s = 10 ** rng.uniform(-13, -4)
        i = 0.0 if rng.random() < 0.3 else 10 ** rng.uniform(-18, -2)
        b = 10 ** rng.uniform(0, math.log10(B))
        u, w = SN * b + i, SN * b + i + s
        factor = b * SN * (1 / u + 1 / w) - 2.0
        assert factor < 0.0
        f2 = SN * (1 / u - 1 / w) * factor

        def f(x):
            return x * math.log1p(s / (SN * x + i))

        h = 1e-3 * b
        fd = (f(b + h) - 2 * f(b) + f(b - h)) / h**2
        assert fd == pytest.approx(f2, rel=1e-3, abs=1e-6 * abs(f(b)) / b**2)


# ---- brute force on small cases ------------------------------------------------------------------
CASES_2 = [
    # (signals W, interference W, remaining Mb)
    ([1e-6, 1e-8], 0.0, [65.0, 65.0]),  # nobody can be emptied: proportional to s
    ([1e-6, 1e-8], 0.0, [0.5, 65.0]),  # node 1 emptied with part of the band
    ([1e-5, 1e-5], 0.0, [0.3, 0.4]),  # both emptied, band left over
    ([2e-6, 1e-9], 1e-12, [65.0, 65.0]),  # interference ~ n0 B: a real trade-off
    ([1e-4, 3e-5], 1e-3, [65.0, 65.0]),  # jammed: q nearly linear, all to the best node
    ([1e-4, 3e-5], 1e-3, [0.001, 65.0]),  # jammed, best node emptied with a little band
    ([1e-12, 1e-13], 1e-16, [0.01, 0.02]),  # very weak signals
    ([1e-6, 1e-6], 0.0, [0.0, 65.0]),  # a node without data
]


@pytest.mark.parametrize("s, interference, d", CASES_2)
def test_two_nodes_not_worse_than_a_dense_grid(s, interference, d):
    b = split(s, interference, d)
    assert_valid(b, 2)
    b1 = np.linspace(0.0, B, 2001)
    grid = np.stack([b1, B - b1], axis=1)
    best = float(objective(grid, s, interference, d).max())
    got = float(objective(b, s, interference, d))
    assert got >= best - tol(best)


def _three_node_brute_force(s, interference, d):
    """Max over a 301 x 301 grid of the simplex, then three rounds of local refinement around the best
    point (41 x 41 points over +-1 previous step)."""
    k = np.arange(301)
    i, j = np.meshgrid(k, k, indexing="ij")
    keep = i + j <= 300
    b1, b2 = B * i[keep] / 300, B * j[keep] / 300
    pts = np.stack([b1, b2, np.maximum(B - b1 - b2, 0.0)], axis=1)
    vals = objective(pts, s, interference, d)
    best_pt, best = pts[int(np.argmax(vals))], float(vals.max())
    step = B / 300
    for _ in range(3):
        off = np.linspace(-step, step, 41)
        o1, o2 = np.meshgrid(off, off, indexing="ij")
        c1 = np.clip(best_pt[0] + o1.ravel(), 0.0, B)
        c2 = np.clip(best_pt[1] + o2.ravel(), 0.0, B)
        ok = c1 + c2 <= B
        pts = np.stack([c1[ok], c2[ok], np.maximum(B - c1[ok] - c2[ok], 0.0)], axis=1)
        vals = objective(pts, s, interference, d)
        if vals.max() > best:
            best_pt, best = pts[int(np.argmax(vals))], float(vals.max())
        step /= 20
    return best


CASES_3 = [
    ([1e-6, 1e-7, 1e-8], 0.0, [65.0, 65.0, 65.0]),
    ([1e-6, 1e-7, 1e-8], 0.0, [1.0, 0.2, 65.0]),
    ([3e-6, 2e-6, 1e-6], 2e-12, [0.5, 65.0, 65.0]),
    ([1e-4, 5e-5, 1e-6], 1e-3, [0.002, 65.0, 65.0]),
    ([1e-9, 1e-10, 1e-12], 1e-15, [65.0, 0.0, 65.0]),
    ([1e-5, 1e-5, 1e-5], 0.0, [0.2, 0.3, 0.4]),
]


@pytest.mark.parametrize("s, interference, d", CASES_3)
def test_three_nodes_not_worse_than_grid_plus_refinement(s, interference, d):
    b = split(s, interference, d)
    assert_valid(b, 3)
    best = _three_node_brute_force(s, interference, d)
    got = float(objective(b, s, interference, d))
    assert got >= best - tol(best)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_random_small_cases_against_brute_force(data):
    n = data.draw(st.sampled_from([2, 3]))
    s = [10 ** data.draw(st.floats(-13, -4)) for _ in range(n)]
    interference = data.draw(st.one_of(st.just(0.0), st.floats(-18, -2).map(lambda e: 10**e)))
    d = [data.draw(st.one_of(st.just(0.0), st.floats(0.0, 65.0), st.floats(-4, 1).map(lambda e: 10**e)))
         for _ in range(n)]
    b = split(s, interference, d)
    assert_valid(b, n)
    if n == 2:
        b1 = np.linspace(0.0, B, 2001)
        best = float(objective(np.stack([b1, B - b1], axis=1), s, interference, d).max())
    else:
        best = _three_node_brute_force(s, interference, d)
    assert float(objective(b, s, interference, d)) >= best - tol(best)


# ---- random cases: never worse than simple splits ---------------------------------------------
@st.composite
def slot_inputs(draw):
    n = draw(st.integers(1, 8))
    s = np.array([10 ** draw(st.floats(-13, -4)) for _ in range(n)])
    interference = draw(st.one_of(st.just(0.0), st.floats(-18, -1).map(lambda e: 10**e)))
    d = np.array([draw(st.one_of(st.just(0.0), st.floats(0.0, 65.0), st.floats(-5, 1).map(lambda e: 10**e)))
                  for _ in range(n)])
    noise_factor = draw(st.one_of(st.just(1.0), st.floats(1.0, 5.0)))
    seed = draw(st.integers(0, 2**31 - 1))
    return s, interference, d, noise_factor, seed


@settings(max_examples=300, deadline=None)
@given(slot_inputs())
# found by hypothesis: the only band besides the tiny node's goes to a node the whole band cannot
# empty; the rounding of the sum to B must go there, not into the tiny node's exact cap
@example((np.array([1e-4] * 5 + [1e-5, 1e-4]), 1e-4, np.array([0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1e-14]), 1.0, 0))
def test_optimal_split_beats_equal_best_node_and_random_splits(inputs):
    s, interference, d, noise_factor, seed = inputs
    n = s.size
    b = split(s, interference, d, noise_factor)
    assert_valid(b, n)
    got = float(objective(b, s, interference, d, noise_factor))
    others = [np.full(n, B / n)] + [B * np.eye(n)[k] for k in range(n)]  # equal; all to each node
    others += list(B * np.random.default_rng(seed).dirichlet(np.ones(n), size=20))
    for o in others:
        ref = float(objective(o, s, interference, d, noise_factor))
        assert got >= ref - tol(ref)
    # a node the split empties is emptied exactly by the simulator's q, not up to rounding
    q = slot_data_mb(b, s, interference, SN, noise_factor, TAU)
    nearly = (d > 0) & (q >= d * (1 - 1e-12))
    assert np.all(q[nearly] >= d[nearly])


@settings(max_examples=50, deadline=None)
@given(slot_inputs())
def test_noise_factor_scales_the_noise_psd(inputs):
    s, interference, d, noise_factor, _ = inputs
    a = optimal_split(s, interference, d, B, SN, noise_factor, TAU)
    b = optimal_split(s, interference, d, B, SN * noise_factor, 1.0, TAU)
    assert np.allclose(a, b, rtol=1e-9, atol=1e-9 * B)


# ---- hand-computable cases ---------------------------------------------------------------------
def test_every_node_emptied_with_part_of_the_band():
    # s = 1e-6 W, I = 0, D = 1 Mb for both nodes.  With half the band each:
    #   SNR = 1e-6 / (1e-17 * 2.5e5) = 4e5,  q = 0.25 s * 2.5e5 Hz * log2(1 + 4e5) = 62500 * 18.6096 bit
    #   = 1.163 Mb >= 1 Mb,
    # so both caps are below B/2: every node is emptied, and by symmetry each gets cap + (B - 2 cap)/2
    # = B/2.  Collected = D exactly (min(q, D) with q >= D).
    s, d = np.array([1e-6, 1e-6]), np.array([1.0, 1.0])
    b = split(s, 0.0, d)
    assert_valid(b, 2)
    assert b == pytest.approx([B / 2, B / 2], rel=1e-12)
    q = slot_data_mb(b, s, 0.0, SN, 1.0, TAU)
    assert q == pytest.approx([1.1631, 1.1631], rel=1e-4)
    assert np.all(np.minimum(q, d) == d)


def test_every_node_emptied_unequal_caps():
    # Three nodes with D small enough that all fit: collected = D exactly for each, and each node
    # gets its cap plus an equal share of the rest, so b_i - b_j = cap_i - cap_j > 0 where node i needs
    # more band.  Node 3 (10x weaker signal, same D) needs the most.
    s, d = np.array([1e-6, 1e-6, 1e-7]), np.array([0.5, 0.2, 0.5])
    b = split(s, 0.0, d)
    assert_valid(b, 3)
    q = slot_data_mb(b, s, 0.0, SN, 1.0, TAU)
    assert np.all(np.minimum(q, d) == d)
    assert b[2] > b[0] > b[1]


def test_proportional_split_without_interference():
    # I = 0 and nobody can be emptied (q_2(B) = 0.25 * 5e5 * log2(1 + 3e-6 / 5e-12) / 1e6
    # = 125000 * 19.19 / 1e6 = 2.40 Mb < 65 Mb).  q_i'(b) depends on b only through s_i / (n0 b_i),
    # so equal marginals mean equal SNRs: b_i proportional to s_i -> b = B * [1, 3] / 4.
    b = split([1e-6, 3e-6], 0.0, [65.0, 65.0])
    assert b == pytest.approx([125000.0, 375000.0], rel=1e-12)


def test_one_node_gets_everything():
    for s, i, d in [(1e-6, 0.0, 65.0), (1e-6, 0.0, 0.01), (1e-12, 1e-3, 65.0), (1e-6, 0.0, 0.0), (1e-9, 1e-12, 1.0)]:
        b = split([s], i, [d])
        assert b.tolist() == [B]


def test_node_without_data_gets_no_band_when_band_is_scarce():
    # Two nodes with data that cannot be emptied and one with D = 0: the band is scarce (lambda > 0),
    # so node 3 gets nothing; by symmetry nodes 1 and 2 get B/2 each.  Node 3 collects 0.
    s, d = np.array([1e-6, 1e-6, 1e-6]), np.array([65.0, 65.0, 0.0])
    b = split(s, 0.0, d)
    assert b[2] == 0.0
    assert b[:2] == pytest.approx([B / 2, B / 2], rel=1e-12)
    assert np.minimum(slot_data_mb(b, s, 0.0, SN, 1.0, TAU), d)[2] == 0.0


def test_node_without_data_gets_only_leftover_band():
    # Node 1 (D = 0.5 Mb) can be emptied with part of the band; node 2 has no data.  Node 1 gets its
    # cap plus half the rest, node 2 the other half of the rest (leftover only), and collects 0.
    s, d = np.array([1e-6, 1e-6]), np.array([0.5, 0.0])
    b = split(s, 0.0, d)
    q = slot_data_mb(b, s, 0.0, SN, 1.0, TAU)
    assert q[0] >= 0.5 and np.minimum(q, d)[1] == 0.0
    cap = b[0] - b[1]  # = cap_1 (both got (B - cap_1) / 2 on top of their caps 0 and cap_1)
    assert slot_data_mb(np.array([cap * (1 + 1e-9)]), s[:1], 0.0, SN, 1.0, TAU)[0] >= 0.5
    assert slot_data_mb(np.array([cap * (1 - 1e-9)]), s[:1], 0.0, SN, 1.0, TAU)[0] < 0.5


def test_jammed_slot_gives_the_band_to_the_best_node():
    # I = 1e-3 W >> n0 B = 5e-12 W: q is linear in b to ~1e-8, q_i'(b) ~ tau ln(1 + s_i / I) / ln 2.
    # Node 1 (s/I = 0.1) beats node 2 (s/I = 0.01) everywhere on [0, B], neither can be emptied
    # (q_1(B) = 125000 * log2(1.1) / 1e6 = 0.0172 Mb < 65), so b = [B, 0].
    b = split([1e-4, 1e-5], 1e-3, [65.0, 65.0])
    assert b[1] == pytest.approx(0.0, abs=1e-9 * B)
    assert b[0] == pytest.approx(B, rel=1e-12)


def test_symmetric_nodes_share_equally_under_interference():
    # Identical nodes, I ~ n0 B, nobody emptied: the optimum is unique (strict concavity) and symmetric.
    b = split([1e-8] * 4, 3e-12, [65.0] * 4)
    assert b == pytest.approx([B / 4] * 4, rel=1e-9)


def test_weak_node_still_gets_band_without_interference():
    # With I = 0, q_i'(0) is infinite: every node with data gets some band (b_i = B s_i / sum s here,
    # as nobody is emptied: 1e-13 / (1e-4 + 1e-13) * B = 5e-4 Hz).
    b = split([1e-4, 1e-13], 0.0, [65.0, 65.0])
    assert b[1] == pytest.approx(B * 1e-13 / (1e-4 + 1e-13), rel=1e-9)


def test_no_useful_node_spreads_the_band_evenly():
    b = split([1e-6, 0.0, 1e-7], 0.0, [0.0, 10.0, 0.0])  # no node has both data and signal
    assert b == pytest.approx([B / 3] * 3, rel=1e-15)


@pytest.mark.parametrize("bad", [dict(interference_w=-1.0), dict(interference_w=math.nan),
                                 dict(total_bandwidth_hz=0.0), dict(remaining_mb=[1.0])])
def test_bad_input_is_refused(bad):
    args = dict(signal_w=[1e-6, 1e-7], interference_w=0.0, remaining_mb=[1.0, 2.0], total_bandwidth_hz=B,
                noise_psd_w_per_hz=SN)
    args.update(bad)
    with pytest.raises(ValueError):
        optimal_split(**args)


def test_mixed_case_satisfies_the_kkt_conditions():
    # Nodes strictly between 0 and their caps have equal marginals dq/db (central differences,
    # relative 1e-6); the node with D = 0.3 Mb is emptied; with I > 0 a node left without band has
    # q'(0) = tau log2(1 + s/I) no larger than that common marginal.
    s = np.array([2e-6, 5e-7, 1e-7, 3e-9, 1e-10])
    d = np.array([65.0, 0.3, 65.0, 65.0, 65.0])
    for interference in (0.0, 1e-14, 1e-12):
        b = split(s, interference, d)
        q = slot_data_mb(b, s, interference, SN, 1.0, TAU)
        interior = (b > 0.0) & (q < d)
        h = 1e-4 * b[interior]
        marg = (slot_data_mb(b[interior] + h, s[interior], interference, SN, 1.0, TAU)
                - slot_data_mb(b[interior] - h, s[interior], interference, SN, 1.0, TAU)) / (2 * h)
        assert interior.sum() >= (3 if interference < 1e-13 else 1)
        assert np.ptp(marg) <= 1e-6 * marg.max()
        assert q[1] >= d[1]
        if interference > 0.0:
            zero = b == 0.0
            assert np.all(KAPPA * np.log2(1 + s[zero] / interference) <= marg.max() * (1 + 1e-9))


# ---- the simulator's fast paths (performance edits) agree bit for bit ---------------------------
@settings(max_examples=300, deadline=None)
@given(slot_inputs(), st.sampled_from(["equal", "dirichlet", "with_zeros", "one_hot"]))
def test_channel_model_rates_match_rate_bps_bit_for_bit(inputs, kind):
    from iot_field.channel import ChannelModel, SlotChannel, rate_bps
    from uav_sim.world import GridMap

    s, interference, _, noise_factor, seed = inputs
    n = s.size
    rng = np.random.default_rng(seed)
    b = {"equal": np.full(n, B / n), "dirichlet": B * rng.dirichlet(np.ones(n)),
         "with_zeros": np.where(rng.random(n) < 0.5, 0.0, B / n), "one_hot": B * np.eye(n)[0]}[kind]
    model = ChannelModel(GridMap(("..", "..")), [(0, 0)] * n, [], 30.0)
    fast = model.rates_bps(SlotChannel(s, interference, noise_factor), b)
    ref = rate_bps(s, b, interference, model.params.noise_psd_w_per_hz, noise_factor)
    assert fast.tobytes() == ref.tobytes()


def test_observation_iot_layer_matches_fancy_indexing():
    # set_remaining writes through a flat view; the result must equal the 2-D fancy assignment
    from hdrl_planner.observation import IOT, ObservationBuilder
    from uav_sim.world import GridMap

    world = GridMap(tuple("." * 6 for _ in range(6)))
    cells = [(0, 0), (5, 5), (2, 3), (4, 1)]
    ob = ObservationBuilder(world, cells, 65.0)
    expected = ob._pad.copy()
    remaining = np.array([0.2, 65.0, 13.7, 1e-9])
    ob.set_remaining(remaining)
    expected[IOT, [y + 5 for _, y in cells], [x + 5 for x, _ in cells]] = remaining / 65.0
    assert ob._pad.tobytes() == expected.tobytes()
    assert ob.maps((2, 3))[IOT, 5, 5] == np.float32(13.7 / 65.0)  # the UAV's own cell is the centre
    twin = copy.deepcopy(ob)  # the test fixtures (and vector envs) copy simulators
    twin.set_remaining(remaining[::-1])
    assert twin.maps((2, 3))[IOT, 5, 5] == np.float32(1.0)  # node (2, 3) now holds 65 Mb
    assert ob.maps((2, 3))[IOT, 5, 5] == np.float32(13.7 / 65.0)


def _collected_mb_reference(q, d, xi):
    """Eq. (8) spelled out case by case (the form collected_mb had before its one-line rewrite)."""
    full = q >= np.maximum(xi, d)
    partial = (q >= xi) & (q <= d)
    return np.where(full, d, np.where(partial, q, 0.0))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.sampled_from([0.0, 1e-4, 0.001, 0.2, 1.0, 65.0]) | st.floats(0.0, 70.0),
                          st.sampled_from([0.0, 0.001, 0.2, 1.0, 65.0]) | st.floats(0.0, 65.0)),
                min_size=1, max_size=8))
def test_collected_mb_matches_eq8_case_by_case(pairs):
    from iot_field.field import collected_mb

    q = np.array([p[0] for p in pairs])
    d = np.array([p[1] for p in pairs])
    for xi in (0.001, 0.0, 0.2):
        assert collected_mb(q, d, xi).tobytes() == _collected_mb_reference(q, d, xi).tobytes()


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # 1e308 + 1e308, as before
@pytest.mark.parametrize("split, message", [
    ([np.nan, 2.5e5, 2.5e5], "must be finite"), ([np.inf, 0.0, 0.0], "must be finite"),
    ([-1.0, 2.5e5 + 1.0, 2.5e5], "must not be negative"), ([1e5, 1e5, 1e5], "must sum to B"),
    ([1e308, 1e308, 0.0], "must sum to B"),
])
def test_check_split_fast_path_keeps_the_messages(split, message):
    from hdrl_planner.mission import ActionError, MissionSim

    class _Sim:  # check_split only reads num_nodes and bandwidth_hz
        num_nodes, bandwidth_hz = 3, B

    with pytest.raises(ActionError, match=message):
        MissionSim.check_split(_Sim(), split)
    ok = np.array([1e5, 2e5, 2e5])
    assert MissionSim.check_split(_Sim(), ok).tobytes() == ok.tobytes()


def test_band_to_send_by_hand():
    # s = 15 N0 B = 7.5e-11 W, no jammer: with the whole band SNR = 15 and q = KAPPA B log2(16) = 0.5 Mb;
    # with half of it SNR = 30 and q = KAPPA (B / 2) log2(31) = 0.0625 x 4.9541963 = 0.3096373 Mb.  So
    # sending 0.3096373 Mb takes half the band, 0.5 Mb all of it, 0.6 Mb more than there is (inf), 0 Mb none.
    s = np.full(4, 15 * SN * B)
    d = np.array([0.0625 * math.log2(31.0), 0.5, 0.6, 0.0])
    band = band_to_send_hz(s, 0.0, d, B, SN, 1.0, TAU)
    assert band[0] == pytest.approx(B / 2, rel=1e-9)
    assert band[1] == pytest.approx(B, rel=1e-9) and band[1] <= B
    assert band[2] == math.inf and band[3] == 0.0
    # the smallest such band: it sends the data (the simulator's own q), a hair less does not
    q = slot_data_mb(band[:2], s[:2], 0.0, SN, 1.0, TAU)
    assert np.all(q >= d[:2])
    assert np.all(slot_data_mb(band[:2] * (1 - 1e-9), s[:2], 0.0, SN, 1.0, TAU) < d[:2])
    with pytest.raises(ValueError, match="differ in length"):
        band_to_send_hz(s, 0.0, d[:2], B, SN, 1.0, TAU)


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.floats(1e-14, 1e-8), min_size=1, max_size=7), st.floats(0.0, 1e-10),
       st.one_of(st.just(0.0), st.floats(1e-6, 1.5)))
def test_band_to_send_is_the_smallest_band_that_sends_the_data(s, interference, share):
    # data = q_i(share x B) for share <= 1 takes exactly that band; beyond the whole band, inf (shares
    # from 1e-6 of the band: below that the data is a denormal number, not a backlog)
    s = np.asarray(s)
    b = min(share, 1.0) * B
    d = slot_data_mb(np.full(s.size, b), s, interference, SN, 1.0, TAU) * (1.0 if share <= 1.0 else 1.0 + share)
    band = band_to_send_hz(s, interference, d, B, SN, 1.0, TAU)
    some = d > 0
    assert np.all(band[~some] == 0.0)
    if share <= 1.0:
        np.testing.assert_allclose(band[some], b, rtol=1e-6)
        assert np.all(slot_data_mb(band[some], s[some], interference, SN, 1.0, TAU) >= d[some])
    else:
        assert np.all(band[some] == math.inf)


def test_full_band_capacity_by_hand():
    from hdrl_interfaces.params import ChannelParams
    from iot_field.bandwidth import full_band_capacity_mb

    params = ChannelParams(bandwidth_hz=B, noise_psd_w_per_hz=SN)
    # two cells, two nodes.  Noise over the whole band: N0 B = 1e-17 * 5e5 = 5e-12 W.
    # cell 0, no jammer: s = 7.5e-11 gives SINR 7.5e-11 / 5e-12 = 15, so B log2(16) = 2e6 bit/s,
    #   0.5 Mb in a 0.25 s slot; s = 1.5e-11 gives SINR 3, B log2(4) = 1e6 bit/s, 0.25 Mb.
    # cell 1, jammer 5e-12 W: the noise and interference double to 1e-11 W, so s = 1.5e-10 gives
    #   SINR 15 (0.5 Mb) and s = 7.5e-11 gives SINR 7.5, 5e5 * log2(8.5) * 0.25 / 1e6 Mb.
    signal = np.array([[7.5e-11, 1.5e-11], [1.5e-10, 7.5e-11]])
    q = full_band_capacity_mb(signal, np.array([0.0, 5e-12]), params, TAU)
    np.testing.assert_allclose(q, [[0.5, 0.25], [0.5, 5e5 * math.log2(8.5) * TAU / 1e6]], rtol=1e-12)
