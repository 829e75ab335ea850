"""Rewards of eqs. (10)-(16) with the Table 4 constants (MODEL.md 7), alone and inside MissionSim."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hdrl_planner import rewards
from hdrl_planner.config import Config, RewardParams, UavConfig
from hdrl_planner.mission import MissionSim
from hdrl_planner.policies import equal_split
from hdrl_planner.scenario import scenario_from_dict
from uav_sim.flight import Option

P = RewardParams()
# Scenario 1: take-off cells (0,14), (1,14), (0,15), (1,15); distance of their centres to the map centre
# (8, 8): (1,14): 6.5^2 + 6.5^2 = 84.5 (smallest), (0,14): 7.5^2 + 6.5^2 = 98.5, ... -> start (1,14).
# Nearest L cell of (14,0), (15,0), (14,1), (15,1) is (14,1): d_re = sqrt(13^2 + 13^2) = sqrt(338) = 18.3848.
D_RE_S1 = math.sqrt(338.0)


# ---- the single terms ------------------------------------------------------------------------------
def test_lower_reward():
    # r_lo = 1.5 * collected + (-1) * nodes at D_max
    assert rewards.lower_reward(4.0, 1, P) == pytest.approx(5.0)  # 6 - 1
    assert rewards.lower_reward(2.0, 3, P) == pytest.approx(0.0)  # 3 - 3
    assert rewards.lower_reward(0.0, 0, P) == 0.0
    assert rewards.lower_reward(10.0, 0, P) == pytest.approx(15.0)


def test_collision_reward():
    assert rewards.collision_reward(True, P) == -7.0
    assert rewards.collision_reward(False, P) == 0.0


@pytest.mark.parametrize("energy,d_re,expected", [
    (4.0, 5.0, -30.0),              # E <= 10: -5 * (10 - 4)
    (0.0, D_RE_S1, -183.848),       # -18.3848 * 10
    (10.0, 5.0, 0.0),               # E = E_tsd: -5 * (10 - 10) = 0
    (10.5, 5.0, 0.0),               # E > E_tsd: no penalty
    (89.0, 5.0, 0.0),
    (3.0, 0.0, 0.0),                # already over an L cell: d_re = 0
])
def test_return_reward(energy, d_re, expected):
    assert rewards.return_reward(energy, d_re, P) == pytest.approx(expected, abs=1e-3)


def test_crash_reward():
    # -10 d_re - 100: d_re = 0 -> -100 ; d_re = 18.3848 -> -283.848
    assert rewards.crash_reward(0.0, P) == -100.0
    assert rewards.crash_reward(D_RE_S1, P) == pytest.approx(-283.848, abs=1e-3)


def test_reward_constants_come_from_the_params():
    p = RewardParams(collection_factor=2.0, loss_penalty=-3.0, collision_penalty=-1.0, return_factor=20.0,
                     return_threshold=15.0, crash_factor_distance=-1.0, crash_factor_constant=-5.0)
    assert rewards.lower_reward(1.0, 2, p) == pytest.approx(2.0 - 6.0)
    assert rewards.collision_reward(True, p) == -1.0
    assert rewards.return_reward(12.0, 2.0, p) == pytest.approx(-2.0 * (20.0 - 12.0))  # 12 <= 15
    assert rewards.crash_reward(4.0, p) == pytest.approx(-9.0)


# ---- inside MissionSim ----------------------------------------------------------------------------
def _run_period(sim, option, split=None):
    """One flight step then its slots; returns (flight step, [slot steps], [per-slot collected Mb])."""
    fs = sim.flight_step(int(option))
    slots, got = [], []
    if fs.terminated:
        return fs, slots, got
    while True:
        before = sim.field.collected_total_mb.copy()
        st = sim.slot_step(equal_split(sim) if split is None else split(sim))
        got.append(sim.field.collected_total_mb - before)
        slots.append(st)
        if st.period_done:
            return fs, slots, got


def test_start_cell_and_landing_distance_scenario1(core_sim1):
    core_sim1.reset(0)
    assert core_sim1.cell == (1, 14)
    assert core_sim1.landing_distance() == pytest.approx(18.3848, abs=1e-4)


def test_scripted_scenario1_r_up_is_r_f_plus_r_lo(core_sim1):
    # Start (1,14): north -> (1,15) (T, flyable); north again -> outside -> collision -7;
    # east (2,15), south (2,14), hover, west (1,14), land there (T, not L -> hover).
    sim = core_sim1
    sim.reset(4)
    script = [Option.NORTH, Option.NORTH, Option.EAST, Option.SOUTH, Option.HOVER, Option.WEST, Option.LAND]
    cells = [(1, 15), (1, 15), (2, 15), (2, 14), (2, 14), (1, 14), (1, 14)]
    collisions = [False, True, False, False, False, False, False]
    total = 0.0
    for option, cell, collided in zip(script, cells, collisions):
        fs, slots, got = _run_period(sim, option)
        assert sim.cell == cell and fs.info["collision"] == collided
        assert fs.r_f == (-7.0 if collided else 0.0)  # energy stays > 10: no return penalty
        assert len(slots) == 4 and not fs.terminated
        for st, g in zip(slots, got):
            at_cap = int(np.count_nonzero(st.info["remaining_mb"] >= 65.0))
            assert st.r_lo == pytest.approx(1.5 * g.sum() - at_cap, abs=1e-9)
        assert slots[-1].r_f == fs.r_f
        assert slots[-1].r_up == pytest.approx(fs.r_f + sum(s.r_lo for s in slots), abs=1e-9)
        assert all(s.r_up is None for s in slots[:-1])
        total += slots[-1].r_up
    assert sim.totals.collisions == 1
    assert sim.summary()["reward"] == pytest.approx(total, abs=1e-9)
    assert sim.summary()["collisions"] == 1


def test_hover_only_episode_crashes_after_90_periods(core_sim1):
    # Every hover costs 1: energies after the flight action are 89, 88, ..., 0.  Period k (1-based) leaves
    # E = 90 - k; the return penalty applies for E <= 10 (k >= 80): -d (10 - E) = -d (k - 80), i.e. 0, d, ... 10d
    # over k = 80..90 -> total -55 d.  After period 90 (E = 0) and its 4 slots: crash, -10 d - 100.
    sim = core_sim1
    sim.reset(0)
    d = D_RE_S1
    r_f_seen, r_lo_sum, periods = [], 0.0, 0
    for _guard in range(200):  # every period costs >= 1 energy: E_max = 90 bounds an episode
        if sim.done:
            break
        fs, slots, _ = _run_period(sim, Option.HOVER)
        periods += 1
        r_lo_sum += sum(s.r_lo for s in slots)
        r_f_seen.append(slots[-1].r_f)
        assert slots[-1].r_up == pytest.approx(slots[-1].r_f + sum(s.r_lo for s in slots), abs=1e-9)
    assert periods == 90
    s = sim.summary()
    assert s["flight_periods"] == 90 and s["slots"] == 360
    assert s["crashed"] and not s["landed"] and s["energy_left"] == 0.0
    for k, r_f in enumerate(r_f_seen, start=1):
        ret = -d * (k - 80) if k >= 80 else 0.0
        crash = -10 * d - 100 if k == 90 else 0.0
        assert r_f == pytest.approx(ret + crash, abs=1e-9), k
    assert r_f_seen[-1] == pytest.approx(-467.696, abs=1e-3)  # -20 * 18.3848 - 100
    assert s["reward"] == pytest.approx(r_lo_sum - 55 * d - 10 * d - 100, abs=1e-6)


def _small_sim(data, energy_max=90.0):
    cfg = Config(uav=UavConfig(energy_max=energy_max))
    return MissionSim(scenario_from_dict(data, "small.yaml", cfg), cfg)


def test_return_and_crash_penalties_small_map(small_data):
    # Small map: start (0,0), L at (3,4) -> d_re = 5.  E_max = 8: hovering leaves E = 7, 6, ..., 0, all <= 10,
    # so r_return = -5 (10 - E) each period: -15, -20, ..., -50; after the 8th period the crash adds
    # -10 * 5 - 100 = -150 -> last r_f = -200.
    sim = _small_sim(small_data, 8.0)
    sim.reset(0)
    assert sim.cell == (0, 0) and sim.landing_distance() == 5.0
    r_f = []
    for _guard in range(200):  # every period costs >= 1 energy: E_max = 90 bounds an episode
        if sim.done:
            break
        fs, slots, _ = _run_period(sim, Option.HOVER)
        r_f.append(slots[-1].r_f)
    assert r_f == pytest.approx([-15.0, -20.0, -25.0, -30.0, -35.0, -40.0, -45.0, -200.0])
    assert sim.totals.crashed and sim.totals.slots == 32


def test_landing_ends_the_episode_without_slots(small_data):
    # Fly (0,0) -> east (1,0), (2,0), (3,0), then north to (3,4) (7 moves; (1,1) F is not on the way), land.
    # Landing period: no slots, r_up = r_f = 0 (E = 90 - 7 * 1.0583 - 1 = 81.59 > 10, no collision).
    sim = _small_sim(small_data)
    sim.reset(0)
    for o in [Option.EAST] * 3 + [Option.NORTH] * 4:
        _run_period(sim, o)
    assert sim.cell == (3, 4)
    slots_before = sim.totals.slots
    fs, slots, _ = _run_period(sim, Option.LAND)
    assert fs.terminated and slots == [] and sim.done
    assert sim.totals.slots == slots_before == 28
    assert sim.totals.landed and not sim.totals.crashed
    assert fs.r_f == 0.0 and sim.totals.r_up_history[-1] == 0.0
    assert sim.energy == pytest.approx(90.0 - 7 * 178.28742 / 168.47 - 1.0, abs=1e-5)


def test_collision_penalty_in_mission_small_map(small_data):
    # From (0,0): west and south leave the map; (0,0) -> east (1,0) -> north (1,1) is F: three collisions.
    sim = _small_sim(small_data)
    sim.reset(0)
    for o, hit in [(Option.WEST, True), (Option.SOUTH, True), (Option.EAST, False), (Option.NORTH, True)]:
        fs, slots, _ = _run_period(sim, o)
        assert fs.r_f == (-7.0 if hit else 0.0)
        assert fs.info["collision"] == hit
    assert sim.cell == (1, 0) and sim.totals.collisions == 3
    # each cancelled move costs a move: 4 moves in all
    assert sim.energy == pytest.approx(90.0 - 4 * 178.28742 / 168.47, abs=1e-5)
