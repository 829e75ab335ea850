"""The reward ceiling (hdrl_planner.bounds), checked against hand derivations."""

from __future__ import annotations

import json

import pytest

from hdrl_planner.bounds import reward_ceiling, with_ceiling
from hdrl_planner.cli import main
from hdrl_planner.config import load_config
from hdrl_planner.scenario import load_scenario, scenario_from_dict

# 4 x 4 map, take-off at (0, 3), landing at (3, 0), no obstacles: m* = 3 + 3 = 6 moves.
TINY = {"name": "tiny", "map": ["T...", "....", "....", "...L"], "iot_nodes": [{"cell": [1, 1], "data_mb": 10}],
        "jammers": []}


def test_ceiling_tiny_map_by_hand():
    cfg = load_config()
    c = reward_ceiling(scenario_from_dict(TINY, "tiny", cfg), cfg)
    # move cost P(20 m/s) / P(0) = 178.29 / 168.47 = 1.0583 (MODEL.md 6): after the 6 moves
    # E = 90 - 6.35 = 83.65, so 84 - 1 = 83 hovers leave E > 0: N_land = 6 + 83 = 89 periods.
    assert c.moves_to_landing == 6 and c.collecting_periods_land == 89
    # data: 10 Mb + 1 node * 0.2 Mb * (4 * 89 - 1) slots = 10 + 71 = 81 Mb; reward 1.5 * 81 = 121.5
    assert c.data_bound_land_mb == pytest.approx(81.0)
    assert c.landing_reward == pytest.approx(121.5)
    # crash: 90 periods, 10 + 0.2 * 359 = 81.8 Mb -> 122.7, minus 100 at an L cell = 22.7
    assert c.collecting_periods_crash == 90
    assert c.crash_reward == pytest.approx(22.7)
    assert c.reward == pytest.approx(121.5)


def test_ceiling_takes_the_crash_bound_when_crashing_is_free():
    cfg = load_config(None, ["reward.crash_factor_constant=0", "reward.crash_factor_distance=0"])
    c = reward_ceiling(scenario_from_dict(TINY, "tiny", cfg), cfg)
    assert c.reward == pytest.approx(122.7)  # 1.5 * 81.8, now above the landing bound 121.5


@pytest.mark.parametrize("key", ["1", "2", "3"])
def test_ceiling_default_scenarios(key):
    # issue 7: shortest take-off -> landing path 26 moves, 88 collecting periods,
    # 1.5 * (230 + 1.4 * (4 * 88 - 1)) = 1.5 * 721.4 = 1082.1 on all three layouts
    cfg = load_config()
    c = reward_ceiling(load_scenario(key, cfg), cfg)
    assert c.moves_to_landing == 26 and c.collecting_periods_land == 88
    assert c.reward == pytest.approx(1082.1)


def test_with_ceiling_fraction():
    out = with_ceiling({"reward": 541.05}, 1082.1)
    assert out["ceiling"] == 1082.1 and out["reward_fraction_of_ceiling"] == pytest.approx(0.5)


def test_episode_json_reports_ceiling(capsys):
    assert main(["episode", "--scenario", "3", "--policy", "greedy", "--seed", "1", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["ceiling"] == pytest.approx(1082.1)
    assert s["reward_fraction_of_ceiling"] == pytest.approx(s["reward"] / 1082.1)
    assert s["reward"] <= s["ceiling"] + 1e-9
