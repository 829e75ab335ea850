"""Typed, strict configuration: Tables 2 and 4 defaults, overrides and refusals (MODEL.md 10)."""

from __future__ import annotations

import math

import pytest

from hdrl_planner.config import (
    Config,
    ConfigError,
    config_from_dict,
    config_to_dict,
    default_config_path,
    load_config,
    parse_override,
)


def refused(write_yaml, data, name="cfg.yaml"):
    path = write_yaml(data, name)
    with pytest.raises(ConfigError) as exc:
        load_config(path)
    for p in exc.value.problems:
        assert p.startswith(str(path)), p
    return exc.value.problems


def assert_problem(lines, *parts):
    assert any(all(part in line for part in parts) for line in lines), (parts, lines)


def test_default_file_equals_dataclass_defaults():
    assert load_config() == Config()
    assert default_config_path().name == "default.yaml"


def test_table_values():
    c = load_config()
    # Table 2
    assert c.uav.altitude_m == 30.0 and c.uav.speed_mps == 20.0 and c.uav.energy_max == 90.0
    assert c.channel.bandwidth_hz == 5e5 and c.channel.node_tx_power_w == 0.1
    assert c.channel.noise_psd_w_per_hz == 1e-17
    assert (c.channel.alpha_los, c.channel.alpha_nlos) == (2.27, 3.64)
    assert (c.channel.shadowing_var_los_db2, c.channel.shadowing_var_nlos_db2) == (2.0, 5.0)
    assert (c.field.growth_mb, c.field.storage_mb, c.field.threshold_mb) == (0.2, 65.0, 0.001)
    assert c.uav.rotorcraft.blade_profile_power_w == 79.85 and c.uav.rotorcraft.induced_power_w == 88.62
    # Table 4
    r = c.reward
    assert (r.collection_factor, r.loss_penalty, r.collision_penalty) == (1.5, -1.0, -7.0)
    assert (r.return_factor, r.return_threshold, r.crash_factor_distance, r.crash_factor_constant) == \
        (10.0, 10.0, -10.0, -100.0)
    a = c.agent
    assert (a.batch_size, a.hidden_size) == (128, 128)
    assert (a.upper.gamma, a.lower.gamma, a.upper.tau, a.lower.tau) == (0.99, 0.995, 0.005, 1e-5)
    assert a.upper.buffer_size == a.lower.buffer_size == 30000
    assert (a.upper.exploration_noise, a.lower.exploration_noise) == (3.0, 1.0)
    assert a.upper.learning_starts == 30000  # Algorithm 1 default (MODEL.md 9)
    # robustness variant off, start not randomised
    assert c.channel.delta_csi_db == 0.0 and c.channel.delta_inf == 0.0 and not c.episode.randomize_start


def test_slot_length():
    # d_cell / v / M = 20 / 20 / 4 = 0.25 s
    assert load_config().slot_s == 0.25
    assert load_config(overrides=["episode.slots_per_period=5"]).slot_s == pytest.approx(0.2)
    assert load_config().field_params().slot_s == 0.25


def test_the_config_sections_are_the_core_parameter_classes():
    """One dataclass each (issue 9): ``uav`` is UavParams and ``field`` FieldParams, whose slot length
    is derived from d_cell, v and M, so a file cannot set it and config_to_dict does not write it."""
    from hdrl_interfaces.params import FieldParams, UavParams

    c = load_config(overrides=["episode.slots_per_period=5"])
    assert type(c.uav) is UavParams and type(c.field) is FieldParams
    assert c.field.slot_s == pytest.approx(0.2) and c.field_params() is c.field and c.uav_params() is c.uav
    assert Config(field=FieldParams(slot_s=9.0)).field.slot_s == 0.25
    assert "slot_s" not in config_to_dict(c)["field"]
    with pytest.raises(ConfigError) as exc:
        config_from_dict({"field": {"slot_s": 1.0}}, "c")
    assert exc.value.problems == ["c: field.slot_s: unknown key (allowed here: growth_mb, storage_mb, threshold_mb)"]


def test_overrides():
    c = load_config(overrides=["channel.bandwidth_hz=350000", "reward.collision_penalty=-3",
                               "episode.randomize_start=true", "channel.jammer_beamwidth_deg_choices=[45, 90]"])
    assert c.channel.bandwidth_hz == 350000.0 and isinstance(c.channel.bandwidth_hz, float)
    assert c.reward.collision_penalty == -3.0
    assert c.episode.randomize_start is True
    assert c.channel.jammer_beamwidth_deg_choices == (45.0, 90.0)
    assert c.uav_params().energy_max == 90.0


def test_parse_override():
    assert parse_override("a.b.c=1.5") == (["a", "b", "c"], 1.5)
    with pytest.raises(ConfigError, match="KEY=VALUE"):
        parse_override("uav.energy_max")


def test_unknown_key_in_file(write_yaml):
    lines = refused(write_yaml, {"uav": {"energy_maxx": 80}, "rewards": {}})
    assert_problem(lines, "uav.energy_maxx", "unknown key", "energy_max")
    assert_problem(lines, "rewards", "unknown key")


def test_unknown_key_by_override():
    with pytest.raises(ConfigError) as exc:
        load_config(overrides=["channel.bandwith_hz=1"])
    # an override's problems name the --set text as their source
    assert_problem(exc.value.problems, "--set channel.bandwith_hz=1", "channel.bandwith_hz", "unknown key")


@pytest.mark.parametrize("section,key,value,word", [
    ("uav", "speed_mps", -1.0, "must not be negative"),
    ("field", "growth_mb", -0.2, "must not be negative"),
    ("reward", "collection_factor", -1.5, "must not be negative"),
    ("uav", "energy_max", float("nan"), "must be finite"),
    ("channel", "bandwidth_hz", float("inf"), "must be finite"),
    ("uav", "altitude_m", "high", "expected a number"),
    ("uav", "altitude_m", True, "expected a number"),
    ("episode", "slots_per_period", 2.5, "expected an integer"),
    ("episode", "randomize_start", 1, "expected true or false"),
    ("channel", "jammer_power_dbm_choices", [], "non-empty list"),
    ("channel", "jammer_power_dbm_choices", [10, float("nan")], "must be finite"),
])
def test_bad_values_in_file(write_yaml, section, key, value, word):
    lines = refused(write_yaml, {section: {key: value}})
    assert_problem(lines, f"{section}.{key}", word)


@pytest.mark.parametrize("override,field,word", [
    ("uav.energy_max=0", "uav.energy_max", "greater than 0"),
    ("episode.slots_per_period=0", "episode.slots_per_period", "out of range [1, 100] slots, got 0"),
    ("agent.upper.gamma=1.5", "agent.upper.gamma", "[0, 1]"),
    ("agent.lower.tau=0", "agent.lower.tau", "(0, 1]"),
    ("channel.jammer_beamwidth_deg_choices=[30, 180]", "channel.jammer_beamwidth_deg_choices[1]",
     "out of range [1, 179] deg, got 180"),
    ("agent.upper.buffer_size=10", "agent.upper.buffer_size", "at least one batch"),
    ("uav.energy_max=.nan", "uav.energy_max", "finite"),
    ("agent.potential_horizons_slots=[4, 0]", "agent.potential_horizons_slots[1]", "greater than 0"),
    ("agent.field_step_weight=-1", "agent.field_step_weight", "must not be negative"),
    ("agent.field_move_cost=0.001", "agent.field_move_cost", "(0.001, 1000]"),
    ("agent.field_return=last", "agent.field_return", "must be one of first, best, got 'last'"),
    ("agent.field_stay_check=tdma", "agent.field_stay_check", "must be one of full_band, band_split, got 'tdma'"),
])
def test_semantic_refusals(override, field, word):
    # (an override's problems name the --set text as their source, the field and the problem)
    with pytest.raises(ConfigError) as exc:
        load_config(overrides=[override])
    assert_problem(exc.value.problems, f"--set {override}", field, word)


def test_signed_fields_accept_negative_values():
    c = config_from_dict({"reward": {"loss_penalty": -2, "crash_factor_constant": -50}})
    assert c.reward.loss_penalty == -2.0 and c.reward.crash_factor_constant == -50.0


def test_section_must_be_a_mapping(write_yaml):
    lines = refused(write_yaml, {"uav": 5})
    assert_problem(lines, "uav", "expected a mapping")


def test_all_problems_reported(write_yaml):
    lines = refused(write_yaml, {"uav": {"speed_mps": -1, "bogus": 1}, "field": {"storage_mb": float("nan")}})
    assert len(lines) == 3


def test_invalid_yaml(write_yaml):
    path = write_yaml("uav: {energy_max: 9\n", "broken.yaml")
    with pytest.raises(ConfigError) as exc:
        load_config(path)
    assert_problem(exc.value.problems, "broken.yaml", "not valid YAML")


def test_round_trip():
    c = load_config(overrides=["uav.energy_max=70", "channel.delta_csi_db=2"])
    d = config_to_dict(c)
    assert d["uav"]["energy_max"] == 70.0 and d["channel"]["delta_csi_db"] == 2.0
    assert config_from_dict(d) == c


def test_values_reach_the_cores():
    # A config value changes the simulator: E_max 50 -> the sim starts with 50; the slot length follows M.
    from hdrl_planner.envs import make_sim

    sim = make_sim(1, load_config(overrides=["uav.energy_max=50", "channel.bandwidth_hz=400000"]))
    sim.reset(0)
    assert sim.energy == 50.0 and sim.bandwidth_hz == 4e5
    assert math.isclose(sum(sim.split_from_ratios([1] * 7)), 4e5)
