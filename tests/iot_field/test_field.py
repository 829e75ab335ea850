"""IoT nodes: eq. (8) collection, growth d_inc, storage cap D_max with loss (MODEL.md 3, 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from iot_field.channel import SlotChannel, dbm_to_w
from iot_field.field import FieldParams, IoTFieldSim, collected_mb
from uav_sim.world import GridMap

XI = 0.001


# ---- eq. (8) ------------------------------------------------------------------------------------
@pytest.mark.parametrize("q,d_rem,expected", [
    (0.5, 2.0, 0.5),        # xi <= q <= D_rem -> q
    (0.001, 2.0, 0.001),    # q = xi exactly -> q
    (2.0, 2.0, 2.0),        # q = D_rem: both first branches agree -> 2
    (3.0, 2.0, 2.0),        # q >= max(xi, D_rem) = 2 -> D_rem
    (0.0005, 2.0, 0.0),     # q < xi -> 0
    (0.0008, 0.0002, 0.0),  # q > D_rem but q < max(xi, D_rem) = 0.001 -> 0 (otherwise branch)
    (0.002, 0.0002, 0.0002),  # q >= max(0.001, 0.0002) -> D_rem
    (0.5, 0.0, 0.0),        # empty node: D_rem = 0
])
def test_eq8_branches(q, d_rem, expected):
    assert float(collected_mb(np.array([q]), np.array([d_rem]), XI)[0]) == pytest.approx(expected, abs=1e-15)


def test_eq8_vectorised():
    got = collected_mb(np.array([0.5, 3.0, 0.0005]), np.array([2.0, 2.0, 2.0]), XI)
    assert got == pytest.approx([0.5, 2.0, 0.0], abs=1e-15)


# ---- IoTFieldSim ------------------------------------------------------------------------------------
def _field(initial, params=FieldParams()):
    world = GridMap(tuple("...." for _ in range(4)))
    nodes = [(0, 0), (3, 3), (0, 3)][: len(initial)]
    return IoTFieldSim(world, nodes, initial, [(3, 0)], 30.0, params=params)


def _inject(field, signal_w):
    """Replace the drawn channel by a known one (no jammer, no residual interference)."""
    field.slot_channel = SlotChannel(np.asarray(signal_w, dtype=float), 0.0, 1.0)


def test_collection_then_growth():
    # One node, all of B = 5e5 Hz -> noise B S_N = 5e-12 W.  Signal 3.5e-11 W -> SINR 7 ->
    # C = 5e5 * log2(8) = 1.5e6 bit/s -> q = 1.5e6 * 0.25 s / 1e6 = 0.375 Mb.
    # D_rem 10 -> collected 0.375, then + 0.2 growth -> 9.825.
    f = _field([10.0])
    _inject(f, [3.5e-11])
    out = f.apply_split(np.array([5e5]))
    assert out.rate_bps == pytest.approx([1.5e6])
    assert out.collected_mb == pytest.approx([0.375])
    assert f.remaining_mb == pytest.approx([9.825])
    assert f.collected_total_mb == pytest.approx([0.375])
    assert f.generated_total_mb == pytest.approx([0.2])
    assert out.lost_mb == pytest.approx([0.0]) and out.nodes_at_capacity == 0


def test_collection_empties_a_small_node():
    # q = 0.375 Mb (as above) >= D_rem = 0.3 -> collected 0.3, the node then grows to 0 + 0.2
    f = _field([0.3])
    _inject(f, [3.5e-11])
    out = f.apply_split(np.array([5e5]))
    assert out.collected_mb == pytest.approx([0.3])
    assert f.remaining_mb == pytest.approx([0.2])


def test_cap_at_d_max_counts_loss():
    # Nothing collected (signal 0).  64.9 + 0.2 = 65.1 > 65 -> keeps 65, loses 0.1;
    # 65 + 0.2 -> loses 0.2; 10 + 0.2 -> 10.2.  Nodes at D_max after growth: 2.
    f = _field([64.9, 65.0, 10.0])
    _inject(f, [0.0, 0.0, 0.0])
    out = f.apply_split(np.array([2e5, 2e5, 1e5]))
    assert out.collected_mb == pytest.approx([0.0, 0.0, 0.0])
    assert f.remaining_mb == pytest.approx([65.0, 65.0, 10.2])
    assert out.lost_mb == pytest.approx([0.1, 0.2, 0.0])
    assert f.lost_total_mb == pytest.approx([0.1, 0.2, 0.0])
    assert out.nodes_at_capacity == 2


def test_node_just_below_cap_is_not_counted():
    # 64.7 + 0.2 = 64.9 < 65: no loss, not at capacity
    f = _field([64.7])
    _inject(f, [0.0])
    out = f.apply_split(np.array([5e5]))
    assert out.nodes_at_capacity == 0 and out.lost_mb == pytest.approx([0.0])
    assert f.remaining_mb == pytest.approx([64.9])


def test_collection_happens_before_growth_at_cap():
    # Node at 65 that gives 0.375 Mb: 65 - 0.375 + 0.2 = 64.825 (no loss, not at capacity).
    f = _field([65.0])
    _inject(f, [3.5e-11])
    out = f.apply_split(np.array([5e5]))
    assert f.remaining_mb == pytest.approx([64.825])
    assert out.lost_mb == pytest.approx([0.0]) and out.nodes_at_capacity == 0


def test_zero_bandwidth_collects_nothing():
    f = _field([10.0, 10.0])
    _inject(f, [1e-6, 1e-6])
    out = f.apply_split(np.array([5e5, 0.0]))
    assert out.rate_bps[1] == 0.0 and out.collected_mb[1] == 0.0
    assert f.remaining_mb[1] == pytest.approx(10.2)


def test_apply_split_needs_begin_slot():
    f = _field([10.0])
    with pytest.raises(RuntimeError):
        f.apply_split(np.array([5e5]))
    f.begin_slot((0, 0))
    f.apply_split(np.array([5e5]))
    with pytest.raises(RuntimeError):  # one split per drawn slot
        f.apply_split(np.array([5e5]))


def test_reset_jammer_draw_from_the_choices_and_deterministic():
    f = _field([10.0])
    allowed_w = set(np.round(dbm_to_w([10, 20, 30, 40, 50]), 12))  # 0.01, 0.1, 1, 10, 100 W
    allowed_rad = {round(math.radians(d), 12) for d in (30, 60, 90)}
    seen_power = set()
    for seed in range(30):
        draw = f.reset(seed)
        assert {round(float(p), 12) for p in draw.power_w} <= allowed_w
        assert {round(float(b), 12) for b in draw.beamwidth_rad} <= allowed_rad
        seen_power |= {round(float(p), 12) for p in draw.power_w}
        again = f.reset(seed)
        assert np.array_equal(again.power_w, draw.power_w)
        assert np.array_equal(again.beamwidth_rad, draw.beamwidth_rad)
    assert len(seen_power) >= 3  # it is a draw, not a constant


def test_reset_restores_data():
    f = _field([10.0, 20.0])
    f.begin_slot((0, 0))
    f.apply_split(np.array([2.5e5, 2.5e5]))
    f.reset(1)
    assert f.remaining_mb == pytest.approx([10.0, 20.0])
    assert f.collected_total_mb.sum() == 0 and f.lost_total_mb.sum() == 0 and f.generated_total_mb.sum() == 0


def test_conservation_over_many_random_slots():
    # Node 3 never gets bandwidth: 30 + 0.2 k reaches 65 at slot k = 175, so slots 176..200 each lose
    # 0.2 Mb -> 25 * 0.2 = 5 Mb lost.  Nodes 1 and 2 get random shares (collection happens).
    f = _field([64.0, 5.0, 30.0])
    f.reset(3)
    rng = np.random.default_rng(0)
    initial = 99.0
    for k in range(200):
        f.begin_slot([(0, 0), (3, 3), (1, 2)][k % 3])
        b = np.append(5e5 * rng.dirichlet(np.ones(2)), 0.0)
        f.apply_split(b)
        lhs = initial + f.generated_total_mb.sum()
        rhs = f.collected_total_mb.sum() + f.remaining_mb.sum() + f.lost_total_mb.sum()
        assert math.isclose(lhs, rhs, rel_tol=1e-9)
    assert f.generated_total_mb.sum() == pytest.approx(200 * 3 * 0.2)
    assert f.lost_total_mb[2] == pytest.approx(5.0, abs=1e-9)
    assert f.collected_total_mb[2] == 0.0 and f.remaining_mb[2] == pytest.approx(65.0)
    assert f.collected_total_mb[:2].sum() > 0


@pytest.mark.parametrize("robustness", [{}, {"delta_csi_db": 3.0, "delta_inf": 1.0}])
def test_draw_slots_draws_what_one_begin_slot_per_slot_draws(robustness):
    """The ROS node draws a flight period's M channels at once (draw_slots) so that the planner can
    send the period's splits without waiting: that must be the same numbers as the in-process
    MissionSim's begin_slot before every slot, with the splits applied in between, bit for bit --
    also with the CSI-error and interference variants, which draw more numbers per slot."""
    from iot_field.channel import ChannelParams

    world = GridMap(tuple("...." for _ in range(4)))
    make = lambda: IoTFieldSim(world, [(0, 0), (3, 3)], [30.0, 60.0], [(3, 0)], 30.0,  # noqa: E731
                               ChannelParams(**robustness))
    one_by_one, at_once = make(), make()
    one_by_one.reset(7)
    at_once.reset(7)
    splits = [np.array([b, 5e5 - b]) for b in (1e5, 2.5e5, 4e5, 5e5)]
    for period, cell in enumerate([(1, 1), (2, 3)]):
        channels = at_once.draw_slots(cell, len(splits))
        for m, b in enumerate(splits):
            ch = one_by_one.begin_slot(cell)
            mine = channels[m]
            assert ch.signal_w.tobytes() == mine.signal_w.tobytes(), (period, m)
            assert (ch.interference_w, ch.noise_factor) == (mine.interference_w, mine.noise_factor)
            a, c = one_by_one.apply_split(b), at_once.apply_split(b, channel=mine)
            assert a.collected_mb.tobytes() == c.collected_mb.tobytes()
        assert one_by_one.remaining_mb.tobytes() == at_once.remaining_mb.tobytes()
    assert at_once.slot_channel is None  # a drawn-ahead channel is passed, not left pending
    with pytest.raises(RuntimeError, match="before begin_slot"):
        at_once.apply_split(splits[0])
