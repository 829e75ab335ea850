"""Reference policies end to end: greedy lands and collects, hover crashes, random is reproducible."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hdrl_planner.config import load_config
from hdrl_planner.envs import make_sim
from hdrl_planner.policies import (
    POLICIES,
    GreedyPolicy,
    HoverPolicy,
    RandomPolicy,
    best_split,
    equal_split,
    make_policy,
    tdma_split,
)
from hdrl_planner.runner import EpisodeTrace, run_episode
from hdrl_planner.scenario import load_scenario
from iot_field.bandwidth import slot_data_mb
from uav_sim.flight import Option

# Greedy episodes are slow (optimal split per slot): 4 in this file, cached per module.
GREEDY_RUNS = [(1, 0), (2, 0), (3, 0), (1, 1)]


@pytest.fixture(scope="module")
def sims():
    cfg = load_config()
    return {k: make_sim(k, cfg) for k in (1, 2, 3)}


@pytest.fixture(scope="module")
def greedy_results(sims):
    out = {}
    for key, seed in GREEDY_RUNS:
        trace = EpisodeTrace()
        out[(key, seed)] = (run_episode(sims[key], GreedyPolicy(), seed, trace), trace)
    return out


@pytest.fixture(scope="module")
def hover_results(sims):
    return {key: run_episode(sims[key], HoverPolicy(), 0) for key in (1, 2, 3)}


def _conserved(s):
    return math.isclose(s["initial_mb"] + s["generated_mb"], s["collected_mb"] + s["remaining_mb"] + s["lost_mb"],
                        rel_tol=1e-9)


@pytest.mark.parametrize("key,seed", GREEDY_RUNS)
def test_greedy_lands_without_collision(greedy_results, key, seed):
    s, trace = greedy_results[(key, seed)]
    assert s["landed"] and not s["crashed"]
    assert s["collisions"] == 0
    assert s["energy_left"] < 1.0  # it lands only once one more hover would empty the battery
    assert _conserved(s)
    # behavioural threshold: a good tour of 7 nodes (230 Mb initial) scores well above 900
    assert s["reward"] > 900.0
    # the trace: start plus one cell per flight period, moves of at most one cell
    cells = trace.arrays()["cells"]
    assert len(cells) == s["flight_periods"] + 1
    assert np.all(np.abs(np.diff(cells, axis=0)).sum(axis=1) <= 1)
    world = load_scenario(key).world
    assert world.code(tuple(cells[-1])) == "L"
    assert trace.arrays()["bandwidth_ratio"].sum(axis=1) == pytest.approx(np.ones(s["slots"]))


@pytest.mark.parametrize("key", [1, 2, 3])
def test_greedy_beats_hover(greedy_results, hover_results, key):
    g, _ = greedy_results[(key, 0)]
    h = hover_results[key]
    # behavioural thresholds: hovering at the take-off zone with an equal split already collects a lot
    # from the nodes in range, so the margin on data is modest; the reward gap is large (hover crashes).
    assert g["collected_mb"] > 1.15 * h["collected_mb"]
    assert g["reward"] > h["reward"] + 1000.0
    assert g["lost_mb"] <= h["lost_mb"]


@pytest.mark.parametrize("key", [1, 2, 3])
def test_hover_crashes(hover_results, key):
    h = hover_results[key]
    assert h["crashed"] and not h["landed"]
    assert h["flight_periods"] == 90 and h["slots"] == 360
    assert h["energy_left"] == 0.0 and h["collisions"] == 0
    assert _conserved(h)
    assert h["reward"] < 0.0


def test_random_policy_is_reproducible(sims):
    a = run_episode(sims[1], RandomPolicy(), 3)
    b = run_episode(sims[1], RandomPolicy(), 3)
    assert a == b
    assert _conserved(a)
    c = run_episode(sims[1], RandomPolicy(), 4)
    assert c != a


def test_make_policy():
    assert POLICIES == ("hover", "random", "greedy", "climb", "reach", "field", "oracle")
    assert isinstance(make_policy("hover"), HoverPolicy)
    reach = make_policy("reach")  # the climb rule looking 4 moves ahead at 0.003 potential per move
    assert (reach.radius_moves, reach.move_cost) == (4, 0.003)
    assert (make_policy("climb").radius_moves, make_policy("climb").move_cost) == (1, 0.0)
    assert isinstance(make_policy("greedy"), GreedyPolicy)
    with pytest.raises(ValueError, match="unknown policy"):
        make_policy("smart")


def _slot_sim(sims, key=1, steps=(Option.SOUTH, Option.SOUTH, Option.EAST)):
    sim = sims[key]
    sim.reset(0)
    for o in steps[:-1]:
        sim.flight_step(int(o))
        while sim.in_period:
            sim.slot_step(equal_split(sim))
    sim.flight_step(int(steps[-1]))
    return sim


def test_splits_sum_to_b_and_tdma_picks_best_node(sims):
    sim = _slot_sim(sims)
    B = 5e5
    eq = equal_split(sim)
    assert eq == pytest.approx([B / 7] * 7)
    t = tdma_split(sim)
    assert np.count_nonzero(t) == 1 and t.sum() == B
    # With the whole band every node sees the same noise and interference, so the best rate is the
    # strongest signal among the nodes that still hold data.
    ch = sim.slot_channel
    holding = sim.field.remaining_mb > 0
    assert int(np.argmax(t)) == int(np.argmax(np.where(holding, ch.signal_w, -1.0)))
    b = best_split(sim)
    assert b.sum() == pytest.approx(B, rel=1e-9) and np.all(b >= 0)


def test_best_split_collects_at_least_equal_and_tdma(sims):
    sim = _slot_sim(sims)
    ch = sim.slot_channel
    d = sim.field.remaining_mb

    def collected(b):
        q = slot_data_mb(b, ch.signal_w, ch.interference_w, 1e-17, ch.noise_factor, 0.25)
        return float(np.minimum(q, d).sum())

    best = collected(best_split(sim))
    assert best >= collected(equal_split(sim)) - 1e-9
    assert best >= collected(tdma_split(sim)) - 1e-9
