"""Invariants of whole episodes under random option sequences and random bandwidth splits (hypothesis)."""

from __future__ import annotations

import copy
import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hdrl_planner.config import load_config
from hdrl_planner.envs import make_sim
from hdrl_planner.mission import MissionSim

B = 0.5e6
MOVE = 178.28742 / 168.47  # P(20) / P(0), see test_energy_flight
SETTINGS = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@functools.lru_cache(maxsize=None)
def _prototype(key: int, delta_csi: float = 0.0, delta_inf: float = 0.0) -> MissionSim:
    cfg = load_config(overrides=[f"channel.delta_csi_db={delta_csi}", f"channel.delta_inf={delta_inf}"])
    return make_sim(key, cfg)


def fresh(key: int, **kw) -> MissionSim:
    return copy.deepcopy(_prototype(key, **kw))


def play(sim: MissionSim, seed: int, options: list[int], split_seed: int, check=None):
    """Run an episode: the options in order (then hover until the end), random ratios (some zero)."""
    sim.reset(seed)
    rng = np.random.default_rng(split_seed)
    i = 0
    while not sim.done:
        assert i < 200, "the episode does not end"
        option = options[i] if i < len(options) else 4
        i += 1
        before = (sim.cell, sim.energy)
        sim.flight_step(option)
        if check:
            check("flight", sim, before, option, None)
        while sim.in_period:
            ratios = rng.random(sim.num_nodes) * (rng.random(sim.num_nodes) > 0.3)
            if ratios.sum() == 0:
                ratios[rng.integers(sim.num_nodes)] = 1.0
            b = sim.split_from_ratios(ratios)
            sim.slot_step(b)
            if check:
                check("slot", sim, before, option, b)
    return sim.summary()


options_st = st.lists(st.integers(0, 5), min_size=0, max_size=100)


@SETTINGS
@given(key=st.sampled_from([1, 2, 3]), seed=st.integers(0, 2**31 - 1), options=options_st,
       split_seed=st.integers(0, 2**32 - 1))
def test_episode_invariants(key, seed, options, split_seed):
    sim = fresh(key)
    world = sim.world
    initial = float(np.sum(sim.scenario.initial_data_mb))
    state = {"energy": sim.energy_max, "slots": 0}

    def check(phase, sim, before, option, b):
        x, y = sim.cell
        # never outside the map, never on F/B
        assert world.inside(sim.cell) and not world.no_fly[y, x]
        # energy never increases and never goes below 0
        assert 0.0 <= sim.energy <= state["energy"]
        if phase == "flight":
            cost = MOVE if option < 4 else 1.0
            assert sim.energy == pytest.approx(max(0.0, before[1] - cost), abs=1e-5)
            assert abs(sim.cell[0] - before[0][0]) + abs(sim.cell[1] - before[0][1]) <= 1
        else:
            # the split handed to slot_step sums to B, with no negative share
            assert math.isclose(float(np.sum(b)), B, rel_tol=1e-9) and np.all(b >= 0)
            # data conserved at every slot: initial + generated = collected + remaining + lost
            f = sim.field
            lhs = initial + f.generated_total_mb.sum()
            rhs = f.collected_total_mb.sum() + f.remaining_mb.sum() + f.lost_total_mb.sum()
            assert math.isclose(lhs, rhs, rel_tol=1e-9)
            assert np.all(f.remaining_mb >= 0) and np.all(f.remaining_mb <= 65.0 + 1e-12)
            state["slots"] += 1
        state["energy"] = sim.energy

    s = play(sim, seed, options, split_seed, check)
    assert s["landed"] != s["crashed"]  # every episode ends one way or the other
    assert s["slots"] == state["slots"]
    # a landing period has no slots; every other period has 4
    assert s["slots"] == 4 * (s["flight_periods"] - int(s["landed"]))
    assert s["generated_mb"] == pytest.approx(0.2 * 7 * s["slots"])
    assert s["reward"] == pytest.approx(sum(sim.totals.r_up_history), abs=1e-6)


@SETTINGS
@given(seed=st.integers(0, 2**31 - 1), options=options_st, split_seed=st.integers(0, 2**32 - 1))
def test_same_seed_same_episode(seed, options, split_seed):
    a = play(fresh(1), seed, options, split_seed)
    b = play(fresh(1), seed, options, split_seed)
    assert a == b


@settings(max_examples=20, deadline=None)
@given(seeds=st.lists(st.integers(0, 2**31 - 1), min_size=2, max_size=2, unique=True))
def test_different_seeds_differ_in_shadowing(seeds):
    sim = fresh(1)
    drawn = []
    for seed in seeds:
        sim.reset(seed)
        sim.flight_step(4)
        drawn.append(sim.slot_channel.signal_w.copy())
    # eta is a continuous normal draw per link: two seeds give an equal value on a link with probability 0
    assert np.all(drawn[0] != drawn[1])


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), options=options_st, split_seed=st.integers(0, 2**32 - 1))
def test_invariants_with_robustness_variant(seed, options, split_seed):
    sim = fresh(2, delta_csi=3.0, delta_inf=0.5)
    s = play(sim, seed, options, split_seed)
    assert math.isclose(s["initial_mb"] + s["generated_mb"], s["collected_mb"] + s["remaining_mb"] + s["lost_mb"],
                        rel_tol=1e-9)
    assert 0.0 <= s["energy_left"] <= 90.0
