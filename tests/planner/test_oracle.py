"""The oracle planner: the fluid model by hand, the ceiling on the paper's layouts, any layout."""

from __future__ import annotations

import glob
import json
from pathlib import Path

import numpy as np
import pytest

from hdrl_planner.bounds import reward_ceiling
from hdrl_planner.cli import main
from hdrl_planner.config import load_config
from hdrl_planner.layouts import random_scenario_dict
from hdrl_planner.mission import MissionSim
from hdrl_planner.oracle import OraclePolicy, fluid_rollout
from hdrl_planner.policies import GreedyPolicy
from hdrl_planner.runner import EpisodeTrace, run_episode
from hdrl_planner.scenario import load_scenario, scenario_from_dict


def test_fluid_rollout_one_node_by_hand():
    # cell 0 delivers 3 Mb per slot, cell 1 nothing; one slot per period, growth 0.5 Mb, D(0) = 5 Mb.
    # t0 at cell 0: collect 3 -> 2 + 0.5 = 2.5; t1 at cell 0: collect 2.5 -> 0 + 0.5; t2 at cell 1:
    # collect 0 -> 1.0.  Collected 5.5 Mb, score 1.5 * 5.5 = 8.25 (no node reaches D_max = 65).
    score, got = fluid_rollout(np.array([[0, 0, 1]]), np.array([[3.0], [0.0]]), np.array([5.0]), 1, 0.5, 65.0,
                               1.5, -1.0)
    assert got[0] == pytest.approx(5.5) and score[0] == pytest.approx(8.25)


def test_fluid_rollout_shares_the_slot_fastest_node_first():
    # node A: 4 Mb/slot, holds 2 (needs half the slot); node B: 2 Mb/slot, gets the other half -> 1 Mb.
    # A second plan that ends after 0 periods (-1) collects nothing.  At D_max = 3.5 node B (3 - 1 + 0.5
    # = 2.5) stays below the cap: no penalty.
    score, got = fluid_rollout(np.array([[0], [-1]]), np.array([[4.0, 2.0]]), np.array([2.0, 3.0]), 1, 0.5, 3.5,
                               1.5, -1.0)
    assert got.tolist() == pytest.approx([3.0, 0.0]) and score[0] == pytest.approx(4.5)
    # with D_max = 2.5 node B ends at 2.5 >= D_max: one node-slot at the cap costs -1
    score, _ = fluid_rollout(np.array([[0]]), np.array([[4.0, 2.0]]), np.array([2.0, 3.0]), 1, 0.5, 2.5, 1.5, -1.0)
    assert score[0] == pytest.approx(4.5 - 1.0)


@pytest.fixture(scope="module")
def cfg():
    return load_config()


@pytest.mark.parametrize("key", ["1", "2", "3"])
def test_oracle_reaches_the_ceiling_on_the_paper_layouts(cfg, key):
    sc = load_scenario(key, cfg)
    sim = MissionSim(sc, cfg)
    ceiling = reward_ceiling(sc, cfg).reward
    for seed in (424242, 7):
        trace = EpisodeTrace()
        s = run_episode(sim, OraclePolicy(), seed, trace)
        assert s["landed"] and s["collisions"] == 0 and s["lost_mb"] == 0.0
        assert s["reward"] >= 0.993 * ceiling  # issue 7: within 0.7 % of the ceiling
        # never hovers inside a jammer's footprint (interference > 0) on these layouts
        inr = sim.field.channel.mean_interference_w().reshape(sc.world.size, sc.world.size)
        cells = trace.arrays()["cells"]
        hovers = [tuple(b) for a, b in zip(cells[:-1], cells[1:]) if tuple(a) == tuple(b)]
        assert hovers and all(inr[y, x] == 0.0 for x, y in hovers)
        g = run_episode(sim, GreedyPolicy(), seed)
        assert s["reward"] >= g["reward"]


def test_oracle_flies_any_valid_layout(cfg):
    layouts = [scenario_from_dict(random_scenario_dict(900_000 + k), f"random-{k}", cfg) for k in range(4)]
    hand = sorted(glob.glob(str(Path(__file__).parents[1] / "data" / "layouts" / "*.yaml")))
    assert len(hand) >= 3  # the hand-written layouts, wherever pytest is started from
    layouts += [load_scenario(p, cfg) for p in hand]
    for sc in layouts:
        sim = MissionSim(sc, cfg)
        s = run_episode(sim, OraclePolicy(), 11)
        g = run_episode(sim, GreedyPolicy(), 11)
        assert s["landed"] and s["collisions"] == 0, sc.name
        assert s["reward"] >= g["reward"] - 1e-9, sc.name
        assert s["reward"] <= reward_ceiling(sc, cfg).reward + 1e-9


def test_oracle_from_the_command_line(capsys):
    assert main(["eval", "--policy", "oracle", "--scenario", "2", "--episodes", "2", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["landed_rate"] == 1.0 and r["reward_fraction_of_ceiling"] >= 0.993


def test_collection_potential_by_hand():
    from hdrl_planner.oracle import ExpectedChannel

    k = ExpectedChannel()
    k.update = lambda sim: np.array([[1.0, 5.0]])  # one cell: node 1 sends 1 Mb per slot, node 2 5 Mb
    # node 1 holds all the data (weight 1): 16 slots x 1 Mb vs 10 Mb -> log(1 + 1.6) = 0.956, capped
    # at log 2 = 0.693 (the cell empties it within the horizon); with 40 Mb: log(1 + 0.4) = 0.336
    assert k.potential(None, np.array([10.0, 0.0]), np.array([0]))[0] == pytest.approx(np.log(2.0))
    assert k.potential(None, np.array([40.0, 0.0]), np.array([0]))[0] == pytest.approx(np.log(1.4))
    # equal data: weights 1/2 each; node 2 (5 Mb/slot, 80 in 16 slots vs 40) is capped: (0.336 + 0.693) / 2
    assert k.potential(None, np.array([40.0, 40.0]), np.array([0]))[0] == pytest.approx(
        (np.log(1.4) + np.log(2.0)) / 2)


def test_collection_potential_over_several_horizons_by_hand(cfg):
    import dataclasses
    from types import SimpleNamespace

    from hdrl_planner.oracle import ExpectedChannel

    # the cell of test_collection_potential_by_hand, node 1 holding 40 Mb (weight 1), q = 1 Mb per slot:
    # T = 4: log(1 + 4 / 40) = log 1.1; T = 8: log 1.2; the potential is their mean
    want = (np.log(1.1) + np.log(1.2)) / 2
    k = ExpectedChannel((4, 8))
    k.update = lambda sim: np.array([[1.0, 5.0]])
    assert k.potential(None, np.array([40.0, 0.0]), np.array([0]))[0] == pytest.approx(want)
    # a rule's potential (no horizons given) reads them from the config it flies under
    rule = ExpectedChannel()
    rule.update = k.update
    sim = SimpleNamespace(config=dataclasses.replace(cfg, agent=dataclasses.replace(
        cfg.agent, potential_horizons_slots=(4.0, 8.0))))
    assert rule.potential(sim, np.array([40.0, 0.0]), np.array([0]))[0] == pytest.approx(want)
    assert rule.potential(SimpleNamespace(config=cfg), np.array([40.0, 0.0]), np.array([0]))[0] == pytest.approx(
        np.log(1.4))  # the default, T = 16


def test_return_due_by_hand(cfg):
    from hdrl_planner.oracle import return_due
    from uav_sim.energy import move_cost

    sim = MissionSim(load_scenario("1", cfg), cfg)
    sim.reset(0)
    c = move_cost(20.0)
    # (14, 4) is 3 moves from the landing cell (14, 1): after one more hover the way home has 2 moves
    # before L, so it is due when E - 1 - 2 c <= 10, i.e. E <= 13.117
    sim.uav.cell = (14, 4)
    assert sim.world.moves_to_landing[4, 14] == 3
    sim.uav.energy = 11.0 + 2 * c + 1e-6
    assert not return_due(sim)
    sim.uav.energy = 11.0 + 2 * c - 1e-6
    assert return_due(sim)


def test_climb_flies_any_layout_without_collision(cfg):
    from hdrl_planner.oracle import ClimbPolicy

    layouts = [load_scenario(k, cfg) for k in "123"]
    layouts += [scenario_from_dict(random_scenario_dict(910_000 + k), f"random-{k}", cfg) for k in range(3)]
    for sc in layouts:
        sim = MissionSim(sc, cfg)
        s = run_episode(sim, ClimbPolicy(), 5)
        assert s["landed"] and s["collisions"] == 0 and s["lost_mb"] == 0.0, sc.name
        assert s["reward"] >= 0.9 * reward_ceiling(sc, cfg).reward, sc.name


def test_oracle_takes_a_tour_when_one_waypoint_loses(cfg):
    # Generator layout 557001 spreads its data so that no single hover waypoint does as well as
    # greedy's tour of the nodes (measured: plan alone 1004.8, greedy 1014.0 on the hdrl eval seeds).
    # The rollout check flies both in the expected world (no shadowing, this episode's jammer draw)
    # and keeps the better one, so the oracle is never below greedy here.
    sc = scenario_from_dict(random_scenario_dict(557001), "g557001", cfg)
    seed = 1_000_000 + 424242 * 10_007
    greedy = run_episode(MissionSim(sc, cfg), GreedyPolicy(), seed)["reward"]
    plan_only = run_episode(MissionSim(sc, cfg), OraclePolicy(alternatives=()), seed)["reward"]
    oracle = OraclePolicy()
    checked = run_episode(MissionSim(sc, cfg), oracle, seed)["reward"]
    assert plan_only < greedy - 1.0  # the single-waypoint plan loses here ...
    assert checked >= greedy - 1e-9  # ... and the checked oracle does not
    assert set(oracle.rollout_rewards) == {"plan", "greedy", "reach"}
    assert oracle.rollout_rewards["greedy"] > oracle.rollout_rewards["plan"] + 1.0
