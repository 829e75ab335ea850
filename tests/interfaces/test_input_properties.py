"""Property-based hostile inputs (issue 8): random mutations of valid configs, scenarios and their
YAML text give either a clear ConfigError or a valid episode (hover or greedy) with finite numbers,
in bounded time -- never another exception, a hang, an overflow or a NaN."""

from __future__ import annotations

import copy
import math
import time

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from hdrl_planner.config import RANGES, Config, ConfigError, config_from_dict, config_to_dict, default_config_path
from hdrl_planner.inputs import load_yaml_text
from hdrl_planner.mission import MissionSim
from hdrl_planner.policies import make_policy
from hdrl_planner.runner import run_episode
from hdrl_planner.scenario import scenario_from_dict

from small_scenario import small_scenario_dict

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
KEYS = sorted(RANGES) + ["agent.upper_inputs", "agent.lower_inputs", "episode.randomize_start", "uav.bogus",
                         "channel", "agent.upper"]


def near_bounds() -> st.SearchStrategy:
    """Values at and just beyond every range end (where the physics breaks)."""
    vals = {0, 1, -1, 1e-300, 1e300, 5e-324, 1.7e308, 10**30}
    for r in RANGES.values():
        for v in (r.lo, r.hi):
            vals |= {v, v * 1.0001 + 1e-12, v * 0.9999 - 1e-12, -v}
    return st.sampled_from(sorted(vals, key=repr))


VALUES = st.one_of(
    near_bounds(), near_bounds(),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e4, max_value=1e4),
    st.integers(min_value=-10**6, max_value=10**6),
    st.lists(st.one_of(near_bounds(), st.floats(min_value=-200, max_value=200)), max_size=4),
    st.text(max_size=8), st.none(), st.booleans(), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def set_path(data: dict, key: str, value) -> None:
    parts = key.split(".")
    node = data
    for p in parts[:-1]:
        child = node.get(p)
        if not isinstance(child, dict):
            child = {}
            node[p] = child
        node = child
    node[parts[-1]] = value


def assert_clear(exc: ConfigError) -> None:
    assert exc.problems and all(isinstance(p, str) and 0 < len(p) < 600 and "\n" not in p for p in exc.problems), \
        exc.problems


def fly(scenario_data: dict, cfg: Config, policy: str) -> None:
    """A valid config and scenario: one episode, finite numbers, no floating-point overflow/invalid."""
    try:
        sc = scenario_from_dict(scenario_data, "s", cfg)
    except ConfigError as exc:  # e.g. E_max too small to reach the landing cell
        assert_clear(exc)
        return
    t0 = time.monotonic()
    with np.errstate(over="raise", invalid="raise"):
        sim = MissionSim(sc, cfg)
        s = run_episode(sim, make_policy(policy), 0)
    assert time.monotonic() - t0 < 4.0
    for k in ("reward", "collected_mb", "lost_mb", "remaining_mb", "generated_mb", "energy_left"):
        assert math.isfinite(s[k]), (k, s[k])
    assert np.all(np.isfinite(np.asarray(s["per_node_collected_mb"], dtype=float)))
    assert s["landed"] or s["crashed"]


@SETTINGS
@given(st.lists(st.tuples(st.sampled_from(KEYS), VALUES), min_size=1, max_size=4), st.sampled_from(["hover", "greedy"]))
def test_config_mutations_give_a_clear_error_or_a_valid_episode(changes, policy):
    data = config_to_dict(Config())
    for key, value in changes:
        set_path(data, key, copy.deepcopy(value))
    try:
        cfg = config_from_dict(data, "c")
    except ConfigError as exc:
        assert_clear(exc)
        return
    fly(small_scenario_dict(), cfg, policy)


CELL = st.one_of(st.lists(st.integers(min_value=-3, max_value=8), min_size=2, max_size=2),
                 st.lists(st.integers(), max_size=3), VALUES)


@st.composite
def scenario_mutation(draw):
    d = small_scenario_dict()
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["node_cell", "data", "jammer", "row", "start", "name", "key", "drop", "nodes"]))
        nodes = d.get("iot_nodes")
        node_ok = isinstance(nodes, list) and len(nodes) >= 2 and all(isinstance(n, dict) for n in nodes)
        if op in ("node_cell", "data") and not node_ok:
            continue
        if op == "node_cell":
            nodes[draw(st.integers(0, 1))]["cell"] = draw(CELL)
        elif op == "data":
            nodes[draw(st.integers(0, 1))]["data_mb"] = draw(VALUES)
        elif op == "jammer":
            d["jammers"] = draw(st.one_of(st.lists(st.fixed_dictionaries({"cell": CELL}), max_size=3), VALUES))
        elif op == "row":
            i = draw(st.integers(0, 4))
            rows = d.get("map")
            row = list(rows[i]) if isinstance(rows, list) and i < len(rows) and isinstance(rows[i], str) else []
            if row:
                row[draw(st.integers(0, len(row) - 1))] = draw(st.sampled_from(list(".CFBTLX\u00e9 ")))
                d["map"][i] = "".join(row)
        elif op == "start":
            d["start"] = draw(CELL)
        elif op == "name":
            d["name"] = draw(VALUES)
        elif op == "key":
            d[draw(st.text(max_size=6))] = draw(VALUES)
        elif op == "drop":
            if d:
                d.pop(draw(st.sampled_from(sorted(d, key=repr))), None)
        else:
            d["iot_nodes"] = draw(st.one_of(st.lists(st.fixed_dictionaries({"cell": CELL, "data_mb": VALUES}),
                                                     max_size=3), VALUES))
    return d


@SETTINGS
@given(scenario_mutation(), st.sampled_from(["hover", "greedy"]))
def test_scenario_mutations_give_a_clear_error_or_a_valid_episode(data, policy):
    try:
        scenario_from_dict(copy.deepcopy(data), "s", Config())
    except ConfigError as exc:
        assert_clear(exc)
        return
    fly(data, Config(), policy)


CONFIG_TEXT = default_config_path().read_text()
SCENARIO_TEXT = yaml.safe_dump(small_scenario_dict(), sort_keys=False)


@st.composite
def text_mutation(draw, text: str):
    chars = list(text)
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(chars)))
        op = draw(st.sampled_from(["insert", "delete", "replace"]))
        c = draw(st.sampled_from(list("0123456789.-e:[]{}&*!|>#'\"\n\t ,~x") + ["\x00", "\u00e9", "&a ", "*a"]))
        if op == "insert":
            chars.insert(i, c)
        elif chars:
            j = min(i, len(chars) - 1)
            if op == "delete":
                del chars[j]
            else:
                chars[j] = c
    return "".join(chars)


@SETTINGS
@given(text_mutation(CONFIG_TEXT))
def test_config_text_mutations(text):
    try:
        cfg = config_from_dict(load_yaml_text(text, "c.yaml"), "c.yaml")
    except ConfigError as exc:
        assert_clear(exc)
        return
    fly(small_scenario_dict(), cfg, "hover")


@SETTINGS
@given(text_mutation(SCENARIO_TEXT))
def test_scenario_text_mutations(text):
    try:
        data = load_yaml_text(text, "s.yaml")
        scenario_from_dict(data, "s.yaml", Config())
    except ConfigError as exc:
        assert_clear(exc)
        return
    fly(data, Config(), "greedy")


@pytest.mark.parametrize("policy", ["hover", "greedy"])
def test_the_range_corners_fly(policy):
    """Every range end at once where it makes the physics most extreme still flies finitely."""
    worst = {"uav.altitude_m": 1, "uav.speed_mps": 200, "channel.node_tx_power_w": 1000, "channel.bandwidth_hz": 1e11,
             "channel.noise_psd_w_per_hz": 1e-25, "channel.alpha_los": 0, "channel.alpha_nlos": 0,
             "channel.shadowing_var_los_db2": 100, "channel.shadowing_var_nlos_db2": 100, "channel.isotropic_gain": 1000,
             "channel.jammer_power_dbm_choices": [100], "channel.jammer_beamwidth_deg_choices": [1],
             "channel.jammer_layer_inr_db_max": 1, "channel.delta_csi_db": 100, "channel.delta_inf": 1000,
             "field.growth_mb": 1e4, "field.storage_mb": 1e-3, "episode.d_cell_m": 1, "episode.slots_per_period": 100,
             "reward.collection_factor": 1e4, "reward.loss_penalty": -1e4, "reward.collision_penalty": -1e4,
             "reward.return_factor": 1e4, "reward.crash_factor_constant": -1e6, "uav.energy_max": 100,
             "uav.rotorcraft.mean_induced_speed_mps": 0.1, "uav.rotorcraft.rotor_tip_speed_mps": 1,
             "uav.rotorcraft.blade_profile_power_w": 1, "uav.rotorcraft.induced_power_w": 0}
    data = config_to_dict(Config())
    for k, v in worst.items():
        set_path(data, k, v)
    fly(small_scenario_dict(), config_from_dict(data, "c"), policy)
