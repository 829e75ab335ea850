"""Gymnasium views of the mission: the joint UavDataCollection-v0 and the hierarchical interface."""

from __future__ import annotations

import copy

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from hdrl_planner.envs import ENV_ID, HierarchicalUavEnv, UavDataCollectionEnv
from hdrl_planner.mission import ActionError
from uav_sim.flight import Option

INFO_KEYS = ("position", "energy", "remaining_mb", "collected_mb", "lost_mb", "rates_bps", "collision", "landed",
             "crashed")


@pytest.fixture(scope="module")
def _joint_prototype():
    return gym.make(ENV_ID).unwrapped


@pytest.fixture
def joint(_joint_prototype):
    return copy.deepcopy(_joint_prototype)


@pytest.fixture
def hier(core_sim1):
    return HierarchicalUavEnv(sim=core_sim1)


def test_check_env_passes(joint):
    assert isinstance(joint, UavDataCollectionEnv)
    check_env(joint, skip_render_check=True)


def test_spaces(joint):
    assert joint.observation_space["maps"].shape == (5, 31, 31)
    assert joint.observation_space["energy"].shape == (1,)
    assert joint.action_space["option"].n == 6
    assert joint.action_space["bandwidth"].shape == (4, 7)  # M x I


def test_gym_make_with_scenario_kwarg():
    env = gym.make(ENV_ID, scenario=3).unwrapped
    obs, info = env.reset(seed=0)
    assert info["position"] == (14, 14)  # scenario 3 start (nearest T cell to the centre)
    assert obs["energy"][0] == 1.0


def test_hierarchical_one_flight_then_four_slots(hier):
    obs, info = hier.reset(0)
    assert set(obs) == {"maps", "energy"} and obs["energy"][0] == 1.0
    for key in INFO_KEYS:
        assert key in info
    obs, r_f, term, info = hier.flight_step(int(Option.SOUTH))  # (1,14) -> (1,13), energy stays high: r_f = 0
    assert r_f == 0.0 and not term and not info["period_done"]
    assert info["position"] == (1, 13)
    assert obs["slot"].tolist() == [1.0, 0.0, 0.0, 0.0]
    r_los = []
    for m in range(4):
        obs, r_lo, term, info = hier.slot_step(np.ones(7))
        r_los.append(r_lo)
        for key in INFO_KEYS:
            assert key in info
        if m < 3:
            assert not info["period_done"] and info["r_up"] is None
            assert obs["slot"].tolist() == [float(k == m + 1) for k in range(4)]
        else:
            assert info["period_done"]
            assert "slot" not in obs  # back to the upper observation
    assert info["r_f"] == r_f
    assert info["r_up"] == pytest.approx(r_f + sum(r_los), abs=1e-9)
    assert info["energy"] == pytest.approx(90.0 - 178.28742 / 168.47, abs=1e-5)


def test_hierarchical_collision_r_f(hier):
    hier.reset(0)
    hier.flight_step(int(Option.NORTH))  # (1,15)
    for _ in range(4):
        hier.slot_step(np.ones(7))
    _, r_f, _, info = hier.flight_step(int(Option.NORTH))  # off the map: -7
    assert r_f == -7.0 and info["collision"]
    r_los = [hier.slot_step(np.ones(7))[1] for _ in range(4)]
    info = hier.sim.info()
    assert hier.sim.totals.r_up_history[-1] == pytest.approx(-7.0 + sum(r_los), abs=1e-9)
    assert info["position"] == (1, 15)


def test_joint_step_reward_is_r_up_and_matches_hierarchical(joint, core_sim1):
    # The same seed and the same actions give the same rewards and states through both views.
    hier = HierarchicalUavEnv(sim=core_sim1)
    joint.reset(seed=5)
    hier.reset(5)
    rng = np.random.default_rng(0)
    for option in [Option.SOUTH, Option.EAST, Option.HOVER, Option.NORTH, Option.WEST]:
        weights = rng.random((4, 7)).astype(np.float32)
        obs, reward, term, trunc, info = joint.step({"option": np.int64(option), "bandwidth": weights})
        _, r_f, _, _ = hier.flight_step(int(option))
        r_los = [hier.slot_step(w)[1] for w in weights]
        assert reward == pytest.approx(r_f + sum(r_los), abs=1e-9)
        assert info["position"] == hier.sim.cell
        assert np.array_equal(info["remaining_mb"], hier.sim.field.remaining_mb)
        assert not term and not trunc
        assert joint.observation_space.contains(obs)


def _joint_state(env):
    s = env.env.sim
    return s.cell, s.energy, s.field.remaining_mb.copy(), s.totals.slots, s.totals.flight_periods


@pytest.mark.parametrize("action", [
    {"option": np.int64(1), "bandwidth": np.ones((3, 7))},           # wrong shape
    {"option": np.int64(1), "bandwidth": np.ones((4, 6))},           # wrong length per slot
    {"option": np.int64(1), "bandwidth": np.full((4, 7), np.nan)},   # non-finite
    {"option": np.int64(1), "bandwidth": -np.ones((4, 7))},          # negative
    {"option": np.int64(1), "bandwidth": np.zeros((4, 7))},          # no share at all
    {"option": np.int64(6), "bandwidth": np.ones((4, 7))},           # option out of range
    {"option": float("nan"), "bandwidth": np.ones((4, 7))},          # non-finite option
    {"option": 2.7, "bandwidth": np.ones((4, 7))},                   # not an integer
    {"option": np.array([1, 2]), "bandwidth": np.ones((4, 7))},      # wrong length option
], ids=["shape", "length", "nan", "negative", "zeros", "option6", "option-nan", "option-float", "option-vector"])
def test_joint_bad_action_rejected_state_unchanged(joint, action):
    joint.reset(seed=1)
    before = _joint_state(joint)
    with pytest.raises(ActionError):
        joint.step(action)
    after = _joint_state(joint)
    assert before[:2] == after[:2] and np.array_equal(before[2], after[2]) and before[3:] == after[3:]


def test_reset_is_deterministic_by_seed(joint):
    a, _ = joint.reset(seed=9)
    b, _ = joint.reset(seed=9)
    assert np.array_equal(a["maps"], b["maps"])
    w = np.ones((4, 7), dtype=np.float32)
    r1 = [joint.step({"option": np.int64(Option.HOVER), "bandwidth": w})[1] for _ in range(3)]
    joint.reset(seed=9)
    r2 = [joint.step({"option": np.int64(Option.HOVER), "bandwidth": w})[1] for _ in range(3)]
    assert r1 == r2


def test_observations_stay_in_space_over_an_episode(joint):
    joint.reset(seed=2)
    joint.action_space.seed(2)
    term = False
    steps = 0
    while not term:
        assert steps < 200, "the episode does not end"
        obs, reward, term, trunc, info = joint.step(joint.action_space.sample())
        assert joint.observation_space.contains(obs)
        assert np.isfinite(reward)
        steps += 1
    assert info["landed"] or info["crashed"]
    assert steps <= 90  # at most E_max / 1 periods (each costs at least 1)
