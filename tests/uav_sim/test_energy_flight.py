"""Eq. (7) propulsion power and the UAV flight rules of MODEL.md section 6."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uav_sim.energy import RotorcraftParams, move_cost, propulsion_power_w
from uav_sim.flight import MOVES, NUM_OPTIONS, Option, UavParams, UavSim
from uav_sim.world import GridMap

# Move cost P(20)/P(0) = 178.28742 / 168.47 = 1.058274 (derivation in test_power_at_cruise_speed).
MOVE_COST = 178.28742 / 168.47


# ---- eq. (7) ---------------------------------------------------------------------------------
def test_hover_power_is_p0_plus_p1():
    # v = 0: blade = P0 (1 + 0) = 79.85, induced = P1 sqrt(sqrt(1) - 0) = 88.62, parasite = 0
    # -> 79.85 + 88.62 = 168.47 W
    assert propulsion_power_w(0.0) == pytest.approx(168.47, abs=1e-9)


def test_power_at_cruise_speed():
    # v = 20 m/s, Table 2 parameters.
    # blade    = 79.85 * (1 + 3 * 20^2 / 120^2) = 79.85 * (1 + 1200/14400) = 79.85 * 1.0833333 = 86.504167
    # induced  : v0^4 = 4.03^4 = 263.766833, v^4 / (4 v0^4) = 160000 / 1055.067331 = 151.649089
    #            sqrt(1 + 151.649089) = 12.355124 ; v^2 / (2 v0^2) = 400 / 32.4818 = 12.314588
    #            88.62 * sqrt(12.355124 - 12.314588) = 88.62 * sqrt(0.0405355) = 88.62 * 0.201334 = 17.84225
    # parasite = 0.5 * 0.6 * 1.225 * 0.05 * 0.503 * 20^3 = 0.009242625 * 8000 = 73.941
    # total    = 86.504167 + 17.84225 + 73.941 = 178.28742 W  (MODEL.md: "about 178.29 W")
    blade = 86.504167
    induced = 17.84225
    parasite = 73.941
    assert propulsion_power_w(20.0) == pytest.approx(blade + induced + parasite, abs=2e-4)
    assert round(propulsion_power_w(20.0), 2) == 178.29


def test_power_terms_separately_with_other_parameters():
    # Switch terms off one at a time so each term of eq. (7) is checked on its own.
    # Only the blade term (P1 = 0, d0 = 0): P0 (1 + 3 v^2 / u_tip^2) = 100 * (1 + 3 * 100 / 10000) = 103
    only_blade = RotorcraftParams(blade_profile_power_w=100.0, induced_power_w=0.0, rotor_tip_speed_mps=100.0,
                                  fuselage_drag_ratio=0.0)
    assert propulsion_power_w(10.0, only_blade) == pytest.approx(103.0, abs=1e-9)
    # Only the parasite term: 0.5 * d0 * rho * s0 * A_r * v^3 = 0.5 * 1 * 1 * 0.5 * 2 * 10^3 = 500
    only_parasite = RotorcraftParams(blade_profile_power_w=0.0, induced_power_w=0.0, fuselage_drag_ratio=1.0,
                                     air_density_kgpm3=1.0, rotor_solidity=0.5, rotor_disk_area_m2=2.0)
    assert propulsion_power_w(10.0, only_parasite) == pytest.approx(500.0, abs=1e-9)
    # Only the induced term with v = v0 = 2: sqrt(sqrt(1 + 16/64) - 4/8) = sqrt(1.118034 - 0.5)
    #   = sqrt(0.618034) = 0.786151 ; times P1 = 10 -> 7.86151
    only_induced = RotorcraftParams(blade_profile_power_w=0.0, induced_power_w=10.0, mean_induced_speed_mps=2.0,
                                    fuselage_drag_ratio=0.0)
    assert propulsion_power_w(2.0, only_induced) == pytest.approx(7.86151, abs=1e-5)


def test_move_cost_ratio():
    # 178.28742 / 168.47 = 1.0582739 -> 1.0583 to 4 decimals (MODEL.md 6)
    assert round(move_cost(20.0), 4) == 1.0583
    assert move_cost(0.0) == 1.0


@settings(max_examples=40, deadline=None)
@given(p0=st.floats(0.0, 500.0), p1=st.floats(0.0, 500.0))
def test_hover_power_property(p0, p1):
    # At v = 0 every speed-dependent term vanishes: P(0) = P0 + P1 for any parameters.
    params = RotorcraftParams(blade_profile_power_w=p0, induced_power_w=p1)
    assert propulsion_power_w(0.0, params) == pytest.approx(p0 + p1, rel=1e-12, abs=1e-12)


# ---- UavSim ----------------------------------------------------------------------------------
# 4x4 map, rows north to south:
#   y3 "T.F."   T (0,3), F (2,3)
#   y2 "...."
#   y1 ".B.."   B (1,1)
#   y0 "...L"   L (3,0)
ROWS = ("T.F.", "....", ".B..", "...L")


@pytest.fixture
def uav():
    sim = UavSim(GridMap(ROWS), UavParams())
    sim.reset((0, 3))
    return sim


def test_default_start_and_full_energy():
    sim = UavSim(GridMap(ROWS))
    assert sim.cell == (0, 3)
    assert sim.energy == 90.0
    assert sim.move_cost == pytest.approx(MOVE_COST, abs=1e-6)


def test_move_costs_the_ratio(uav):
    res = uav.fly(Option.EAST)
    assert res.cell == (1, 3) and uav.cell == (1, 3)
    assert not res.collided and not res.landed
    assert res.energy == pytest.approx(90.0 - MOVE_COST, abs=1e-6)  # 90 - 1.0583 = 88.9417
    assert res.energy_used == pytest.approx(MOVE_COST, abs=1e-6)
    res = uav.fly(Option.SOUTH)
    assert res.cell == (1, 2)
    assert res.energy == pytest.approx(90.0 - 2 * MOVE_COST, abs=1e-6)


@pytest.mark.parametrize("option,cell", [(Option.NORTH, (0, 3)), (Option.WEST, (0, 3))])
def test_move_out_of_map_is_a_collision(uav, option, cell):
    # (0,3) is the north-west corner: north (0,4) and west (-1,3) are outside the 4x4 map.
    res = uav.fly(option)
    assert res.collided
    assert res.cell == cell == uav.cell
    assert res.energy == pytest.approx(90.0 - MOVE_COST, abs=1e-6)  # a cancelled move still costs a move


def test_move_into_f_and_b_is_a_collision(uav):
    uav.fly(Option.EAST)  # (1,3)
    res = uav.fly(Option.EAST)  # (2,3) is F
    assert res.collided and res.cell == (1, 3)
    assert res.energy == pytest.approx(90.0 - 2 * MOVE_COST, abs=1e-6)
    uav.fly(Option.SOUTH)  # (1,2)
    res = uav.fly(Option.SOUTH)  # (1,1) is B
    assert res.collided and res.cell == (1, 2)
    assert res.energy == pytest.approx(90.0 - 4 * MOVE_COST, abs=1e-6)


def test_hover_costs_one(uav):
    res = uav.fly(Option.HOVER)
    assert res.cell == (0, 3) and not res.collided and not res.landed
    assert res.energy == 89.0 and res.energy_used == 1.0


def test_land_off_landing_zone_acts_as_hover(uav):
    # (0,3) is a take-off cell, not L: land = hover (cost 1, not landed, stays).
    res = uav.fly(Option.LAND)
    assert not res.landed and not uav.landed
    assert res.cell == (0, 3)
    assert res.energy == 89.0


def test_land_on_landing_zone(uav):
    uav.reset((3, 1))
    res = uav.fly(Option.SOUTH)  # (3,0) = L
    assert res.cell == (3, 0) and not res.landed
    res = uav.fly(Option.LAND)
    assert res.landed and uav.landed
    assert res.energy == pytest.approx(90.0 - MOVE_COST - 1.0, abs=1e-6)


def test_energy_never_below_zero(uav):
    uav.energy = 0.5
    res = uav.fly(Option.EAST)
    assert res.energy == 0.0 and uav.energy == 0.0
    assert res.energy_used == 0.5  # only what was left is reported as used
    res = uav.fly(Option.HOVER)
    assert res.energy == 0.0 and res.energy_used == 0.0


def test_reset_restores_energy_and_landing(uav):
    uav.reset((3, 0))
    uav.fly(Option.LAND)
    uav.reset((0, 3))
    assert uav.energy == 90.0 and not uav.landed and uav.cell == (0, 3)


def test_option_order():
    # Output order of the actors (section 3.2): north, east, south, west, hover, land.
    assert [o.name for o in Option] == ["NORTH", "EAST", "SOUTH", "WEST", "HOVER", "LAND"]
    assert NUM_OPTIONS == 6
    assert MOVES == {Option.NORTH: (0, 1), Option.EAST: (1, 0), Option.SOUTH: (0, -1), Option.WEST: (-1, 0)}


@settings(max_examples=60, deadline=None)
@given(options=st.lists(st.integers(0, 5), min_size=1, max_size=100))
def test_flight_invariants(options):
    world = GridMap(ROWS)
    sim = UavSim(world)
    sim.reset((0, 3))
    for o in options:
        before_cell, before_e = sim.cell, sim.energy
        res = sim.fly(o)
        x, y = res.cell
        assert world.inside(res.cell) and not world.no_fly[y, x]
        assert 0.0 <= res.energy <= before_e
        expected_cost = MOVE_COST if o < 4 else 1.0
        assert res.energy == pytest.approx(max(0.0, before_e - expected_cost), abs=1e-6)
        if o < 4:
            dx, dy = MOVES[Option(o)]
            target = (before_cell[0] + dx, before_cell[1] + dy)
            blocked = not world.inside(target) or world.no_fly[target[1], target[0]]
            assert res.collided == blocked
            assert res.cell == (before_cell if blocked else target)
        else:
            assert res.cell == before_cell and not res.collided
        assert res.landed == (o == Option.LAND and world.code(before_cell) == "L")
