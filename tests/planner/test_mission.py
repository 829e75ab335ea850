"""MissionSim: order of events (MODEL.md 3), run-time action checks (MODEL.md 10), summaries."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hdrl_planner.config import Config, EpisodeConfig
from hdrl_planner.mission import ActionError, MissionSim
from hdrl_planner.policies import equal_split
from hdrl_planner.scenario import load_scenario
from uav_sim.flight import Option

B = 0.5e6
SUMMARY_KEYS = {"reward", "collected_mb", "lost_mb", "remaining_mb", "initial_mb", "generated_mb", "collisions",
                "landed", "crashed", "flight_periods", "slots", "energy_left", "per_node_collected_mb"}


def _state(sim):
    ch = sim.slot_channel
    return (sim.cell, sim.energy, sim.field.remaining_mb.copy(), sim.field.collected_total_mb.copy(),
            sim.field.lost_total_mb.copy(), sim.slot, sim.totals.slots, sim.totals.flight_periods,
            sim.totals.reward, sim.in_period, sim.done,
            None if ch is None else (ch.signal_w.copy(), ch.interference_w, ch.noise_factor))


def _assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        if isinstance(x, np.ndarray):
            assert np.array_equal(x, y)
        elif isinstance(x, tuple) and x and isinstance(x[0], np.ndarray):
            assert np.array_equal(x[0], y[0]) and x[1:] == y[1:]
        else:
            assert x == y


def test_phases_alternate(core_sim1):
    sim = core_sim1
    with pytest.raises(ActionError):  # before reset the episode is over
        sim.flight_step(int(Option.HOVER))
    sim.reset(0)
    with pytest.raises(ActionError, match="flight_step"):
        sim.slot_step(equal_split(sim))
    sim.flight_step(int(Option.EAST))
    assert sim.in_period and sim.slot == 0 and sim.slot_channel is not None
    with pytest.raises(ActionError, match="slot_step"):
        sim.flight_step(int(Option.EAST))
    for m in range(1, 5):
        st = sim.slot_step(equal_split(sim))
        assert sim.slot == m
        assert st.period_done == (m == 4)
    assert not sim.in_period
    sim.flight_step(int(Option.HOVER))  # the next period may start


def test_slot_uses_the_position_after_the_flight_action(core_sim1):
    # The period's slots are drawn at p_u(delta_{n+1}) (the cell after the move).
    sim = core_sim1
    sim.reset(0)
    fs = sim.flight_step(int(Option.EAST))  # (1,14) -> (2,14)
    assert fs.info["position"] == (2, 14)
    assert fs.info["position_m"] == (50.0, 290.0)  # ((2 + 0.5) * 20, (14 + 0.5) * 20)
    assert fs.info["energy"] == pytest.approx(90.0 - 178.28742 / 168.47, abs=1e-5)


BAD_SPLITS = [
    ("non-finite", [np.nan] + [B / 6] * 6, "finite"),
    ("infinite", [np.inf] + [0.0] * 6, "finite"),
    ("wrong length", [B / 6] * 6, "7 values"),
    ("too long", [B / 8] * 8, "7 values"),
    ("negative", [-1e5, 2e5] + [B / 5] * 5, "negative"),
    ("wrong sum", [B / 7 * 0.9] * 7, "sum to B"),
    ("not numbers", ["a"] * 7, "7 numbers"),
    ("matrix", [[B / 7] * 7], "7 values"),
]


@pytest.mark.parametrize("label,split,msg", BAD_SPLITS, ids=[b[0] for b in BAD_SPLITS])
def test_bad_split_is_rejected_and_changes_nothing(core_sim1, label, split, msg):
    sim = core_sim1
    sim.reset(2)
    sim.flight_step(int(Option.SOUTH))
    sim.slot_step(equal_split(sim))
    before = _state(sim)
    with pytest.raises(ActionError, match=msg):
        sim.slot_step(split)
    _assert_same(before, _state(sim))
    # the sim still works afterwards, with the same pending channel
    sim.slot_step(equal_split(sim))
    assert sim.slot == 2


BAD_OPTIONS = [6, -1, 2.5, 1.0, True, "north", None, np.nan]


@pytest.mark.parametrize("option", BAD_OPTIONS, ids=[repr(o) for o in BAD_OPTIONS])
def test_bad_option_is_rejected_and_changes_nothing(core_sim1, option):
    sim = core_sim1
    sim.reset(2)
    before = _state(sim)
    with pytest.raises(ActionError, match="option"):
        sim.flight_step(option)
    _assert_same(before, _state(sim))
    sim.flight_step(np.int64(Option.HOVER))  # numpy integers are fine
    assert sim.totals.flight_periods == 1


def test_bad_ratios_rejected(core_sim1):
    sim = core_sim1
    sim.reset(0)
    for bad in ([0.0] * 7, [1.0] * 6, [np.nan] + [1.0] * 6, [-1.0] + [1.0] * 6):
        with pytest.raises(ActionError):
            sim.split_from_ratios(bad)
    # B * r / sum(r): r = [1, 3, 0, 0, 0, 0, 4] -> [62500, 187500, 0, 0, 0, 0, 250000] Hz
    assert sim.split_from_ratios([1, 3, 0, 0, 0, 0, 4]) == pytest.approx([62500, 187500, 0, 0, 0, 0, 250000])


def test_steps_after_the_end_are_rejected(core_sim1):
    sim = core_sim1
    sim.reset(0)
    for _guard in range(200):  # every period costs >= 1 energy: E_max = 90 bounds an episode
        if sim.done:
            break
        sim.flight_step(int(Option.HOVER))
        while sim.in_period:
            sim.slot_step(equal_split(sim))
    before = _state(sim)
    with pytest.raises(ActionError, match="reset"):
        sim.flight_step(int(Option.HOVER))
    with pytest.raises(ActionError, match="reset"):
        sim.slot_step(equal_split(sim))
    _assert_same(before, _state(sim))


def test_info_and_summary_contents(core_sim1):
    sim = core_sim1
    sim.reset(0)
    fs = sim.flight_step(int(Option.HOVER))
    for key in ("position", "energy", "remaining_mb", "collected_mb", "lost_mb", "rates_bps", "collision", "landed",
                "crashed"):
        assert key in fs.info
    st = sim.slot_step(equal_split(sim))
    assert st.info["rates_bps"].shape == (7,)
    assert np.all(st.info["rates_bps"] >= 0)
    s = sim.summary()
    assert SUMMARY_KEYS <= set(s)
    # Table 3 scenario 1 initial data: 50 + 50 + 10 + 10 + 50 + 50 + 10 = 230 Mb
    assert s["initial_mb"] == 230.0
    assert s["generated_mb"] == pytest.approx(7 * 0.2)  # one slot: 7 nodes * d_inc
    assert len(s["per_node_collected_mb"]) == 7


def test_land_off_l_acts_as_hover_in_mission(core_sim1):
    sim = core_sim1
    sim.reset(0)
    fs = sim.flight_step(int(Option.LAND))  # (1,14) is T, not L
    assert not fs.terminated and sim.in_period and sim.energy == 89.0
    assert not sim.totals.landed


def test_data_conserved_at_every_slot_of_a_hover_episode(core_sim1):
    sim = core_sim1
    sim.reset(7)
    f = sim.field
    for _guard in range(200):  # every period costs >= 1 energy: E_max = 90 bounds an episode
        if sim.done:
            break
        sim.flight_step(int(Option.HOVER))
        while sim.in_period:
            sim.slot_step(equal_split(sim))
            lhs = 230.0 + f.generated_total_mb.sum()
            rhs = f.collected_total_mb.sum() + f.remaining_mb.sum() + f.lost_total_mb.sum()
            assert math.isclose(lhs, rhs, rel_tol=1e-9)
    # 360 slots * 7 nodes * 0.2 Mb = 504 Mb generated
    assert sim.summary()["generated_mb"] == pytest.approx(504.0)


def test_randomized_start_uses_every_takeoff_cell(core_config):
    cfg = Config(episode=EpisodeConfig(randomize_start=True))
    sim = MissionSim(load_scenario(1, cfg), cfg)
    starts = set()
    for seed in range(40):
        sim.reset(seed)
        starts.add(sim.cell)
    # scenario 1 take-off cells; 40 draws over 4 cells miss one with probability 4 * 0.75^40 = 4e-5
    assert starts == {(0, 14), (1, 14), (0, 15), (1, 15)}


def test_same_seed_same_jammers_different_seed_differs(core_sim1):
    sim = core_sim1
    draws = []
    for seed in range(12):
        sim.reset(seed)
        draws.append((tuple(sim.jammers.power_w), tuple(sim.jammers.beamwidth_rad)))
    sim.reset(3)
    assert (tuple(sim.jammers.power_w), tuple(sim.jammers.beamwidth_rad)) == draws[3]
    assert len(set(draws)) > 1


def test_first_slot_channel_is_drawn_at_the_new_cell(small_data):
    # Small map with d_cell = 2000 m.  After two moves east, (0,0) -> (2,0), the UAV is over node 1 (2,0):
    # 3-D distance H = 30 m, LoS -> mean loss 22.7 log10(30) = 33.53 dB.  From the start (0,0) it would be
    # sqrt(4000^2 + 30^2) = 4000.1 m -> 22.7 * 3.60207 = 81.77 dB.  The shadowing std is sqrt(2) = 1.41 dB,
    # so a loss within 33.53 +- 8 dB (5.6 sigma) shows the slot was drawn at the new cell.
    from hdrl_planner.scenario import scenario_from_dict

    cfg = Config(episode=EpisodeConfig(d_cell_m=2000.0))
    sim = MissionSim(scenario_from_dict(small_data, "small.yaml", cfg), cfg)
    for seed in range(5):
        sim.reset(seed)
        sim.flight_step(int(Option.EAST))
        while sim.in_period:
            sim.slot_step(equal_split(sim))
        sim.flight_step(int(Option.EAST))
        assert sim.cell == (2, 0)
        loss_db = -10.0 * math.log10(sim.slot_channel.signal_w[0] / 0.1)  # P_i = 0.1 W
        assert loss_db == pytest.approx(33.53, abs=8.0)


def test_work_of_while_next_step_runs_once_at_the_next_step_before_it(core_sim1):
    # A flight step, then a slot step: each queued work runs exactly once, at the start of the next
    # step, and sees the state before that step (cell before the flight, remaining data before the
    # split); a rejected step runs nothing; work still pending at reset() runs then.
    sim = core_sim1
    sim.reset(0)
    seen = []
    sim.while_next_step(lambda: seen.append(("flight", sim.cell, sim.totals.flight_periods)))
    with pytest.raises(ActionError):
        sim.flight_step(9)
    assert seen == []
    start = sim.cell
    sim.flight_step(int(Option.EAST))
    assert seen == [("flight", start, 0)] and sim.cell != start
    before = sim.field.remaining_mb.copy()
    sim.while_next_step(lambda: seen.append(("slot", sim.field.remaining_mb.copy(), sim.totals.slots)))
    sim.slot_step(equal_split(sim))
    assert seen[1][0] == "slot" and seen[1][2] == 0 and np.array_equal(seen[1][1], before)
    assert not np.array_equal(sim.field.remaining_mb, before)  # the split collected data
    sim.slot_step(equal_split(sim))
    assert len(seen) == 2  # each work ran once
    sim.while_next_step(lambda: seen.append("reset"))
    sim.reset(1)
    assert seen[-1] == "reset" and len(seen) == 3
