"""The UAV-centred observation of section 3.1 / MODEL.md 8."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hdrl_planner.observation import COMM, IOT, JAMMER, NO_FLY, NUM_LAYERS, TAKEOFF_LANDING, ObservationBuilder
from hdrl_planner.policies import equal_split
from uav_sim.flight import Option

C = 15  # centre pixel of a [31, 31] view (2 * 16 - 1 = 31)


def pixel(uav, cell):
    """Pixel [row, col] of ``cell`` in the view centred on ``uav``: rows follow y, columns x."""
    return C + cell[1] - uav[1], C + cell[0] - uav[0]


@pytest.fixture
def builder(core_scenario1):
    return ObservationBuilder(core_scenario1.world, list(core_scenario1.node_cells), 65.0)


def test_layer_order():
    assert (NO_FLY, COMM, TAKEOFF_LANDING, IOT, JAMMER) == (0, 1, 2, 3, 4) and NUM_LAYERS == 5


def test_shape_and_centre(builder):
    obs = builder.maps((1, 14))
    assert obs.shape == (5, 31, 31) and obs.dtype == np.float32
    # (1,14) is a take-off cell: layer 2 = 1 at the centre, no obstacle there
    assert obs[TAKEOFF_LANDING, C, C] == 1.0
    assert obs[NO_FLY, C, C] == 0.0 and obs[COMM, C, C] == 0.0


def test_known_cells_at_their_offsets(builder):
    uav = (1, 14)
    obs = builder.maps(uav)
    # scenario 1: F at (8,14) -> no-fly only ; C at (2,12) -> comm only ; B at (11,10) -> both ;
    # T at (0,15) and L at (14,1) -> layer 2 ; (5,5) free -> all 0
    assert pixel(uav, (8, 14)) == (15, 22)
    assert obs[NO_FLY, 15, 22] == 1.0 and obs[COMM, 15, 22] == 0.0
    assert pixel(uav, (2, 12)) == (13, 16)
    assert obs[COMM, 13, 16] == 1.0 and obs[NO_FLY, 13, 16] == 0.0
    r, c = pixel(uav, (11, 10))
    assert obs[NO_FLY, r, c] == 1.0 and obs[COMM, r, c] == 1.0
    assert obs[TAKEOFF_LANDING, 16, 14] == 1.0  # (0,15)
    assert pixel(uav, (14, 1)) == (2, 28) and obs[TAKEOFF_LANDING, 2, 28] == 1.0
    r, c = pixel(uav, (5, 5))
    assert obs[:3, r, c].tolist() == [0.0, 0.0, 0.0]


def test_outside_map_padding(builder):
    builder.set_jammer_layer(np.ones((16, 16)))  # even with a full jammer layer, outside reads 0 there
    obs = builder.maps((0, 0))
    # pixel [0,0] is cell (-15,-15): outside -> no-fly 1, comm 1, the other layers 0
    assert obs[:, 0, 0].tolist() == [1.0, 1.0, 0.0, 0.0, 0.0]
    # directly west (-1,0) and south (0,-1) of the UAV are outside too
    assert obs[:, C, C - 1].tolist() == [1.0, 1.0, 0.0, 0.0, 0.0]
    assert obs[:, C - 1, C].tolist() == [1.0, 1.0, 0.0, 0.0, 0.0]
    # the UAV's own cell (0,0) is free and inside: jammer layer 1 (we set it), obstacles 0
    assert obs[:, C, C].tolist() == [0.0, 0.0, 0.0, 0.0, 1.0]
    # in the top-right corner of the map the far corner pixel [30,30] is cell (30,30): outside
    obs = builder.maps((15, 15))
    assert obs[:, 30, 30].tolist() == [1.0, 1.0, 0.0, 0.0, 0.0]
    assert obs[:, 0, 0].tolist()[:2] == [0.0, 0.0]  # cell (0,0), inside and free


def test_iot_layer_is_remaining_over_d_max(builder, core_scenario1):
    uav = (1, 14)
    builder.set_remaining(np.array(core_scenario1.initial_data_mb))  # MissionSim.reset does this
    obs = builder.maps(uav)
    # node 1 at (4,11) with 50 Mb: 50 / 65 = 0.76923 ; node 3 at (5,9) with 10 Mb: 10 / 65 = 0.153846
    r, c = pixel(uav, (4, 11))
    assert (r, c) == (12, 18)
    assert obs[IOT, r, c] == pytest.approx(0.76923, abs=1e-5)
    r, c = pixel(uav, (5, 9))
    assert obs[IOT, r, c] == pytest.approx(0.153846, abs=1e-5)
    builder.set_remaining(np.array([13.0, 65.0, 0.0, 0, 0, 0, 0]))
    obs = builder.maps(uav)
    assert obs[IOT, 12, 18] == pytest.approx(0.2)  # 13 / 65
    r, c = pixel(uav, (3, 8))  # node 2 full
    assert obs[IOT, r, c] == 1.0
    assert np.count_nonzero(obs[IOT]) == 2  # only the two nodes that hold data


def test_maps_is_a_copy(builder):
    obs = builder.maps((3, 3))
    obs[:] = 7.0
    assert builder.maps((3, 3)).max() <= 1.0


def test_global_maps(builder, core_scenario1):
    g = builder.global_maps()
    assert g.shape == (5, 16, 16)
    world = core_scenario1.world
    assert np.array_equal(g[NO_FLY], world.no_fly.astype(np.float32))
    assert np.array_equal(g[COMM], world.comm_obstacle.astype(np.float32))


@settings(max_examples=40, deadline=None)
@given(x=st.integers(0, 15), y=st.integers(0, 15), dx=st.integers(-15, 15), dy=st.integers(-15, 15))
def test_view_is_the_map_shifted(core_scenario1, x, y, dx, dy):
    b = ObservationBuilder(core_scenario1.world, list(core_scenario1.node_cells), 65.0)
    obs = b.maps((x, y))
    world = core_scenario1.world
    cx, cy = x + dx, y + dy
    px = obs[:, C + dy, C + dx]
    if world.inside((cx, cy)):
        code = world.code((cx, cy))
        assert px[NO_FLY] == float(code in "FB")
        assert px[COMM] == float(code in "CB")
        assert px[TAKEOFF_LANDING] == float(code in "TL")
    else:
        assert px.tolist() == [1.0, 1.0, 0.0, 0.0, 0.0]


def test_jammer_layer_in_unit_range_and_by_hand(core_sim1):
    sim = core_sim1
    for seed in range(4):
        sim.reset(seed)
        g = sim.observation.global_maps()[JAMMER]
        assert g.min() >= 0.0 and g.max() <= 1.0
        # Jammer 1 at (6,4): its other jammer (10,7) is sqrt(4^2 + 3^2) * 20 = 100 m away horizontally, beyond
        # every beam radius (at most 30 m), so only jammer 1 counts.  Over it: d = H = 30 m, LoS (free cell),
        # h = 10^(-22.7 log10(30) / 10) = 10^-3.35307 = 4.43542e-4, G = 4 / tan^2(theta/2),
        # INR = P G h / (B S_N) with B S_N = 5e-12 W ; layer = 10 log10(INR) / 150, clipped to [0, 1].
        p, theta = float(sim.jammers.power_w[0]), float(sim.jammers.beamwidth_rad[0])
        inr = p * 4.0 / math.tan(theta / 2) ** 2 * 4.43542e-4 / 5e-12
        expected = min(max(10 * math.log10(inr) / 150.0, 0.0), 1.0)
        assert g[4, 6] == pytest.approx(expected, abs=1e-4)
        assert g[4, 6] > 0.0
        # (0,15) is far from both jammers (> 30 m): no interference, layer 0
        assert g[15, 0] == 0.0


def test_iot_layer_follows_collection(core_sim1):
    sim = core_sim1
    sim.reset(0)
    for _ in range(3):
        sim.flight_step(int(Option.SOUTH))
        while sim.in_period:
            sim.slot_step(equal_split(sim))
    maps, energy = sim.upper_features()
    assert sim.cell == (1, 11)
    r, c = pixel(sim.cell, (4, 11))
    assert maps[IOT, r, c] == pytest.approx(sim.field.remaining_mb[0] / 65.0, abs=1e-6)
    assert energy == pytest.approx((90.0 - 3 * 178.28742 / 168.47) / 90.0, abs=1e-6)
