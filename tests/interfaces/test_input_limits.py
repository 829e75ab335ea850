"""Hostile inputs (issue 8): the one YAML reader, physical ranges, the episode cap, --set values,
model files.  Messages are asserted exactly where the wording is the contract."""

from __future__ import annotations

import dataclasses
import math
import os
import re
import time
import tracemalloc
import typing
from pathlib import Path

import pytest
import torch

from hdrl_planner.cli import main
from hdrl_planner.config import (
    MAX_FLIGHT_PERIODS,
    RANGES,
    Config,
    ConfigError,
    config_from_dict,
    episode_bound,
    load_config,
    ranges_markdown,
)
from hdrl_planner.inputs import MAX_FILE_BYTES, MAX_NODES, load_yaml_text, read_yaml_file, short
from hdrl_planner.learning.agents import LearnedPolicy
from hdrl_planner.learning.algorithms import ALGOS
from hdrl_planner.learning.default_model import default_model_path
from hdrl_planner.scenario import scenario_from_dict
from uav_sim.energy import move_cost

REPO = Path(__file__).resolve().parents[2]
BOMB = "a: &a [x,x,x,x,x,x,x,x,x]\n" + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(9))  # 9^10 leaves


def problems_of(fn, *args, **kw) -> list[str]:
    with pytest.raises(ConfigError) as exc:
        fn(*args, **kw)
    return exc.value.problems


def write(tmp_path, text: str | bytes, name: str = "f.yaml") -> Path:
    p = tmp_path / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return p


# ---- the one YAML reader -------------------------------------------------------------------------
def test_empty_files_are_errors(tmp_path):
    for text in ("", "\n  \n", "# only a comment\n", "~\n"):
        p = write(tmp_path, text)
        assert problems_of(read_yaml_file, p) == [f"{p}: empty: the file holds no YAML document"]
    code = main(["validate", str(write(tmp_path, ""))])
    assert code == 1


def test_duplicate_keys_are_errors(tmp_path):
    p = write(tmp_path, "uav: {energy_max: 80}\nuav: {energy_max: 10}\n")
    assert problems_of(load_config, p) == [f"{p}: not valid YAML: line 2, column 1: duplicate key 'uav' (first on line 1)"]
    p = write(tmp_path, "name: x\nmap: ['T.L', '...', '...']\nmap: ['T..', '...', '..L']\n", "s.yaml")
    assert problems_of(read_yaml_file, p) == [f"{p}: not valid YAML: line 3, column 1: duplicate key 'map' "
                                               "(first on line 2)"]
    # merge keys are not duplicates; a merged key may be overridden
    assert load_yaml_text("base: &b {x: 1}\nd: {<<: *b, x: 2}\n", "s") == {"base": {"x": 1}, "d": {"x": 2}}


def test_yaml_bomb_fails_fast_and_small(tmp_path):
    p = write(tmp_path, BOMB)
    assert len(BOMB) < 1100
    tracemalloc.start()
    t0 = time.monotonic()
    lines = problems_of(read_yaml_file, p)
    elapsed = time.monotonic() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert lines == [f"{p}: refused YAML: more than {MAX_NODES} values once its aliases are expanded "
                     "(an alias bomb?)"]
    assert elapsed < 1.0 and peak < 100e6, (elapsed, peak)


def test_aliases_within_the_budget_are_fine():
    assert load_yaml_text("a: &x [1, 2]\nb: *x\n", "s") == {"a": [1, 2], "b": [1, 2]}


def test_recursive_alias_and_deep_nesting_are_refused():
    assert problems_of(load_yaml_text, "a: &x {b: *x}\n", "s") == [
        "s: refused YAML: a recursive alias (a node that contains itself)"]
    assert problems_of(load_yaml_text, "a: " + "[" * 70 + "]" * 70, "s") == ["s: refused YAML: nested more than 64 levels deep"]
    t0 = time.monotonic()
    assert problems_of(load_yaml_text, "a: " + "[" * 20000 + "]" * 20000, "s") == ["s: refused YAML: nested too deeply"]
    deep_s = time.monotonic() - t0
    t0 = time.monotonic()
    load_yaml_text("a: [" + ", ".join(["1"] * 20000) + "]", "s")  # a flat list of 20000 items, measured alike
    flat_s = time.monotonic() - t0
    # refused about as fast as a flat list of as many items is read (measured 1.9x; a ratio in one run, so
    # a loaded machine does not fail it, where the former 4 s bound did)
    assert deep_s < 10 * flat_s, (deep_s, flat_s)


def test_size_limit_and_special_files(tmp_path):
    big = write(tmp_path, "# " + "x" * MAX_FILE_BYTES + "\n")
    assert problems_of(read_yaml_file, big) == [f"{big}: too large: {MAX_FILE_BYTES + 3} bytes, the limit is "
                                                f"{MAX_FILE_BYTES}"]
    assert problems_of(read_yaml_file, tmp_path) == [f"{tmp_path}: cannot read: is a directory, not a file"]
    assert problems_of(read_yaml_file, "/dev/zero") == ["/dev/zero: cannot read: not a regular file"]
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    assert problems_of(read_yaml_file, fifo) == [f"{fifo}: cannot read: not a regular file"]  # no blocking open()
    assert problems_of(read_yaml_file, tmp_path / "nope.yaml")[0].endswith("cannot read: No such file or directory")


def test_not_utf8(tmp_path):
    p = write(tmp_path, "uav: {energy_max: 80}  # caf\xe9\n".encode("latin-1"))
    assert problems_of(load_config, p) == [f"{p}: not UTF-8 text: byte 0xe9 at offset 28 (line 1)"]
    p = write(tmp_path, "a: 1\nb: 2\n\xff\n".encode("latin-1"))
    assert problems_of(read_yaml_file, p) == [f"{p}: not UTF-8 text: byte 0xff at offset 10 (line 3)"]


def test_yaml_12_exponents_are_numbers():
    # PyYAML (YAML 1.1) reads 1e12 as a string; every YAML 1.2 reader as a number, and so do we
    assert load_yaml_text("a: 1e12\nb: -2E-3\nc: 5.e+4\nd: 1.5\ne: e12\nf: '1e3'\n", "s") == {
        "a": 1e12, "b": -2e-3, "c": 5e4, "d": 1.5, "e": "e12", "f": "1e3"}


def test_short_is_bounded_for_shared_structures():
    x: list = [1] * 9
    for _ in range(12):  # 9^13 leaves if printed in full
        x = [x] * 9
    t0 = time.monotonic()
    text = short(x)
    assert time.monotonic() - t0 < 0.1 and len(text) < 400
    assert short("y" * 10_000).endswith("yyy'") and len(short("y" * 10_000)) < 80


def test_many_problems_are_cut(tmp_path):
    p = write(tmp_path, "".join(f"k{i}: {i}\n" for i in range(500)))
    lines = problems_of(load_config, p)
    assert len(lines) == 21 and lines[-1] == f"{p}: ... and 480 more problems"


# ---- --set values --------------------------------------------------------------------------------
@pytest.mark.parametrize("override,line", [
    ("channel.bandwidth_hz=[1", "--set channel.bandwidth_hz=[1: not valid YAML: line 1, column 3: while parsing "
                                "a flow sequence expected ',' or ']', but got '<stream end>'"),
    ("=5", "--set =5: expected KEY=VALUE with KEY like section.key (dot-separated names), got key ''"),
    ("uav..energy_max=5", "--set uav..energy_max=5: expected KEY=VALUE with KEY like section.key "
                          "(dot-separated names), got key 'uav..energy_max'"),
    ("uav.energy_max=" + "9" * 20_000, "--set uav.energy_max=" + "9" * 62 + "...: value too long (20000 "
                                       "characters, the limit is 10000)"),
    ("uav.energy_max=1e12", "--set uav.energy_max=1e12: uav.energy_max: out of range (0, 2000] hover periods, "
                            "got 1000000000000.0"),
])
def test_bad_set_values(capsys, override, line):
    assert main(["episode", "--policy", "hover", "--set", override]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == f"error: {line}\n"


# ---- ranges and the episode cap -------------------------------------------------------------------
def numeric_fields(cls=Config, prefix=""):
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if f.metadata.get("derived"):  # field.slot_s follows from d_cell, v and M: not a setting
            continue
        t = hints[f.name]
        path = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(t):
            yield from numeric_fields(t, path + ".")
        elif t in (int, float) or typing.get_origin(t) is tuple:
            yield path


def test_every_numeric_field_has_a_range_and_defaults_are_inside():
    fields = list(numeric_fields())
    assert sorted(fields) == sorted(RANGES)
    d = dataclasses.asdict(Config())
    for key, r in RANGES.items():
        v = d
        for part in key.split("."):
            v = v[part]
        for item in (v if isinstance(v, tuple) else [v]):
            assert item in r, (key, item, r.text())


def test_readme_documents_every_range():
    readme = (REPO / "README.md").read_text()
    assert ranges_markdown() in readme
    assert f"{MAX_FLIGHT_PERIODS} flight periods" in readme


def _nested(key: str, value) -> dict:
    out: dict = {}
    node = out
    parts = key.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = value
    return out


@pytest.mark.parametrize("key", sorted(RANGES))
def test_range_boundaries(key):
    r = RANGES[key]
    is_list = isinstance(getattr_path(Config(), key, item=False), tuple)  # a list field: the range holds for each item
    is_int = isinstance(getattr_path(Config(), key), int)

    def cfg(v):
        return config_from_dict(_nested(key, [v] if is_list else v), "c")

    extra = {}
    if key == "agent.batch_size":  # a buffer must hold one batch
        extra = {"agent": {"upper": {"buffer_size": 65_536}, "lower": {"buffer_size": 65_536}}}
    if key.endswith("buffer_size"):
        extra = {"agent": {"batch_size": 1}}
    if key == "agent.random_layout_nodes":  # several counts need count-free actors (and their inputs)
        extra = {"agent": {"upper_actor": "per_option_land_pooled", "upper_inputs": "planner+field+land",
                           "lower_actor": "per_node", "lower_inputs": "nodes+risk"}}

    def ok(v):
        data = _nested(key, [v] if is_list else v)
        for k, sub in extra.items():
            data.setdefault(k, {}).update(sub)
        return config_from_dict(data, "c")

    if not r.lo_open:
        ok(r.lo)
    ok(r.hi)
    above = r.hi + 1 if is_int else r.hi * 1.001 + 1e-9
    where = f"{key}[0]" if is_list else key
    lines = problems_of(cfg, above)
    assert any(line.startswith(f"c: {where}: out of range {r.text()}") for line in lines), lines
    below = r.lo - 1 if is_int else (r.lo if r.lo_open else r.lo - abs(r.lo) * 0.001 - 1e-9)
    lines = problems_of(cfg, below)
    assert any(line.startswith(f"c: {where}: ") and r.text() in line for line in lines), lines


def getattr_path(obj, key, item=True):
    """The config value at a dotted key; of a list field its first item (``item``) or the list."""
    for p in key.split("."):
        obj = getattr(obj, p)
    return obj[0] if item and isinstance(obj, tuple) else obj


@pytest.mark.parametrize("override,line", [
    # the configs of issue 8 that validated and then crashed, hung or gave NaN
    ("uav.rotorcraft.rotor_tip_speed_mps=0", "uav.rotorcraft.rotor_tip_speed_mps: out of range [1, 1000] m/s, got 0"),
    ("uav.rotorcraft.mean_induced_speed_mps=0", "uav.rotorcraft.mean_induced_speed_mps: out of range [0.1, 100] "
                                                "m/s, got 0"),
    ("uav.altitude_m=1.0e+200", "uav.altitude_m: out of range [1, 10000] m, got 1e+200"),
    ("channel.jammer_power_dbm_choices=[1.0e+6]", "channel.jammer_power_dbm_choices[0]: out of range [-150, 100] "
                                                  "dBm, got 1000000.0"),
    ("episode.slots_per_period=1000000000", "episode.slots_per_period: out of range [1, 100] slots, got 1000000000"),
    ("channel.jammer_layer_inr_db_max=0", "channel.jammer_layer_inr_db_max: out of range [1, 1000] dB, got 0"),
    ("field.storage_mb=0", "field.storage_mb: out of range [0.001, 1e+06] Mb, got 0"),
    ("uav.energy_max=0", "uav.energy_max: must be greater than 0, got 0 (range (0, 2000] hover periods)"),
])
def test_issue_configs_are_refused(override, line):
    assert problems_of(load_config, overrides=[override]) == [f"--set {override}: {line}"]


def test_zero_hover_power_is_refused():
    lines = problems_of(config_from_dict, {"uav": {"rotorcraft": {"blade_profile_power_w": 0, "induced_power_w": 0.5}}},
                        "c")
    assert lines == ["c: uav.rotorcraft: the hover power P(0) = blade_profile_power_w + induced_power_w = 0.5 W "
                     "must be at least 1 W (it is the unit of the normalised energy, eq. 7)"]
    config_from_dict({"uav": {"rotorcraft": {"blade_profile_power_w": 0, "induced_power_w": 1}}}, "c")  # boundary


def test_negative_jammer_power_is_a_valid_power():
    c = load_config(overrides=["channel.jammer_power_dbm_choices=[-30, -10, 0]"])
    assert c.channel.jammer_power_dbm_choices == (-30.0, -10.0, 0.0)


def test_episode_bound_and_cap():
    # hover-only default: exactly 90 periods, 360 slots (README); a move costs P(20)/P(0) = 1.0583 > 1
    assert episode_bound(Config()) == (90, 360)
    assert episode_bound(load_config(overrides=["uav.energy_max=2000"])) == (2000, 8000)  # at the cap
    # E_max 2000 with M = 5: 10000 slots, still allowed; M = 6 is 12000 > 10000
    assert episode_bound(load_config(overrides=["uav.energy_max=2000", "episode.slots_per_period=5"]))[1] == 10_000
    lines = problems_of(load_config, overrides=["uav.energy_max=2000", "episode.slots_per_period=6"])
    assert lines == ["--set uav.energy_max=2000 --set episode.slots_per_period=6: uav.energy_max: an episode could "
                     "last 2000 flight periods (12000 slots) with E_max = 2000, min(1, P(v)/P(0)) per period and M = 6; "
                     "the cap is 2000 periods and 10000 slots (lower uav.energy_max or episode.slots_per_period)"]
    # a preset's overrides beside the user's: only the ones a problem concerns are named
    from hdrl_planner.learning.presets import preset_overrides

    preset = preset_overrides("default")
    lines = problems_of(load_config, overrides=preset + ["agent.upper.expert_weight_final=-1"])
    # not also "--set agent.upper.expert_weight=50.0" (its key is a prefix of the wrong one's)
    assert [line.split(": ", 1)[0] for line in lines] == ["--set agent.upper.expert_weight_final=-1"]
    lines = problems_of(load_config, overrides=preset + ["uav.energy_max=2000", "episode.slots_per_period=6"])
    assert [line.split(": ", 1)[0] for line in lines] == ["--set uav.energy_max=2000 --set episode.slots_per_period=6"]
    # at v = 10 m/s a move is cheaper than a hover (eq. 7, Table 2): P(10) = 79.85 (1 + 300/14400)
    # + 88.62 sqrt(sqrt(1 + 10^4 / (4 4.03^4)) - 100 / (2 4.03^2)) + 0.5 0.6 1.225 0.05 0.503 10^3
    # = 81.514 + 35.261 + 9.243 = 126.017 W against P(0) = 168.47 W: 0.7480 per move, so E_max 1900
    # allows ceil(1900 / 0.7480) = 2541 periods > 2000
    c_move = move_cost(10.0)
    assert c_move == pytest.approx(126.017 / 168.47, abs=1e-4)
    lines = problems_of(load_config, overrides=["uav.energy_max=1900", "uav.speed_mps=10"])
    assert "could last 2541 flight periods (10164 slots)" in lines[0] and math.ceil(1900 / c_move) == 2541


def test_validate_refuses_and_writes_nothing(capsys, tmp_path):
    p = write(tmp_path, "uav: {altitude_m: 1.0e+200}\nfield: {growth_mb: 1.0e+308}\n", "c.yaml")
    assert main(["validate", str(p)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out == [f"{p}: uav.altitude_m: out of range [1, 10000] m, got 1e+200",
                   f"{p}: field.growth_mb: out of range [0, 10000] Mb per slot, got 1e+308"]
    png = tmp_path / "ep.png"
    assert main(["plot-episode", "--policy", "hover", "--config", str(p), "--out", str(png)]) == 2
    assert not png.exists()


# ---- scenarios ---------------------------------------------------------------------------------------
def test_scenario_limits(small_data):
    bad = dict(small_data, name=[1, 2, 3])
    assert problems_of(scenario_from_dict, bad, "s") == ["s: name: expected a string of at most 200 characters, "
                                                          "got [1, 2, 3]"]
    bad = dict(small_data, map=["T" + "." * 31 + "L"] + ["." * 33] * 32)
    assert problems_of(scenario_from_dict, bad, "s") == ["s: map: 33 rows; the largest map is 32 x 32"]
    bad = dict(small_data, iot_nodes=[{"cell": [0, 1], "data_mb": 1}] * 33)
    assert problems_of(scenario_from_dict, bad, "s") == ["s: iot_nodes: 33 nodes; at most 32"]
    bad = dict(small_data, jammers=[{"cell": [0, 1]}] * 33)
    assert problems_of(scenario_from_dict, bad, "s") == ["s: jammers: 33 jammers; at most 32"]
    bad = dict(small_data, iot_nodes=[{"cell": [10**100, 0], "data_mb": 1}])
    (line,) = problems_of(scenario_from_dict, bad, "s")
    assert line.startswith("s: iot_nodes[0].cell: node [") and "outside the 5x5 map" in line and len(line) < 200


# ---- model files ---------------------------------------------------------------------------------------
def _actors(**change):
    actors = torch.load(default_model_path(), weights_only=True)
    actors.update(change)
    return actors


def test_model_files_that_are_not_models(tmp_path):
    text = write(tmp_path, "hello, I am not a model\n", "text.pt")
    assert problems_of(LearnedPolicy.load, text) == [
        f"{text}: not a model file: it is text ('hello, I am not a model' ...); an actors file is written by "
        "hdrl train (actors.pt)"]
    empty = write(tmp_path, b"", "empty.pt")
    assert problems_of(LearnedPolicy.load, empty) == [f"{empty}: not a model file: the file is empty"]
    cut = write(tmp_path, default_model_path().read_bytes()[:50_000], "cut.pt")
    assert problems_of(LearnedPolicy.load, cut) == [
        f"{cut}: not a readable model file: the PyTorch zip archive is truncated or damaged (50000 bytes; "
        "File is not a zip file)"]
    data = bytearray(default_model_path().read_bytes())
    data[len(data) // 2: len(data) // 2 + 100] = b"\0" * 100
    flipped = write(tmp_path, bytes(data), "flipped.pt")
    (line,) = problems_of(LearnedPolicy.load, flipped)
    assert line.startswith(f"{flipped}: not a readable model file: damaged: ") and "fails its CRC check" in line
    assert problems_of(LearnedPolicy.load, tmp_path) == [
        f"{tmp_path}: is a directory, not a model file (a run directory must hold actors.pt)"]
    run = tmp_path / "run"  # a training not finished yet: its config.yaml, no actors.pt
    run.mkdir()
    (run / "config.yaml").write_text("train: {}\n")
    assert problems_of(LearnedPolicy.load, run) == [
        f"{run}: a training run without actors.pt yet (it writes them at its last episode): write "
        f"{run / 'actors_latest.pt'} from its last checkpoint with `hdrl train --resume {run} --export-latest`"]
    (run / "actors_best.pt").write_bytes(b"")  # with --eval-every: the best actors so far, named first
    assert problems_of(LearnedPolicy.load, run)[0].startswith(
        f"{run}: a training run without actors.pt yet (it writes them at its last episode): name "
        f"{run / 'actors_best.pt'}, or write")
    other = tmp_path / "other.pt"
    torch.save({"weights": torch.zeros(3)}, other)
    assert problems_of(LearnedPolicy.load, other) == [
        f"{other}: a PyTorch file but not an hdrl actors file (format hdrl-actors-1); it holds 'dict' with keys "
        "['weights']"]


def test_run_directory_stands_for_its_actors(tmp_path):
    (tmp_path / "actors.pt").write_bytes(default_model_path().read_bytes())
    assert LearnedPolicy.load(tmp_path).algo == "tbh-ddpg"


def test_model_for_another_algorithm_or_observation(tmp_path):
    p = tmp_path / "sac.pt"
    torch.save(_actors(algo="tbh-sac"), p)
    (line,) = problems_of(LearnedPolicy.load, p)
    assert line == (f"{p}: damaged or incompatible actors file (tbh-sac for 7 nodes and 4 slots per period, "
                    "observation 67 upper / 47 lower inputs (planner+field+land / nodes+risk)): its actors are DDPGLearner networks, "
                    "but tbh-sac flies SACLearner actors")
    # an MLP actor's first layer shows its input width (the paper-preset model: 393 upper inputs)
    a = torch.load(default_model_path().with_name("tbh_ddpg_scenario1.pt"), weights_only=True)
    a["dims"] = dict(a["dims"], upper_in=390)
    torch.save(a, p)
    (line,) = problems_of(LearnedPolicy.load, p)
    assert line == (f"{p}: damaged or incompatible actors file (tbh-ddpg for 7 nodes and 4 slots per period, "
                    "observation 390 upper / 397 lower inputs (maps / maps)): its upper_actor takes 393 inputs, not "
                    "the 390 its dims record")
    # a per-option actor reads some columns only: the input count is checked against the inputs
    a = _actors()
    a["dims"] = dict(a["dims"], upper_in=62)
    torch.save(a, p)
    (line,) = problems_of(LearnedPolicy.load, p)
    assert line == (f"{p}: damaged or incompatible actors file (tbh-ddpg for 7 nodes and 4 slots per period, "
                    "observation 62 upper / 47 lower inputs (planner+field+land / nodes+risk)): model inputs do not "
                    "match this version: it was trained with 62 upper / 47 lower inputs (planner+field+land / "
                    "nodes+risk), this version computes 67 / 47; retrain it")
    torch.save(_actors(algo="dqn"), p)
    (line,) = problems_of(LearnedPolicy.load, p)
    assert line == (f"{p}: damaged or incompatible actors file (dqn for 7 nodes and 4 slots per period, observation "
                    "67 upper / 47 lower inputs (planner+field+land / nodes+risk)): unknown algorithm 'dqn'; this version knows "
                    f"{', '.join(ALGOS)}")  # tbh-ddpg, tbjn-ddpg, tbh-sac, tdma-ddpg, in the registry's order


def test_model_for_another_node_count(capsys, write_yaml, small_data):
    # the shipped model pools the nodes (agent.upper_actor per_option_land_pooled): it flies the small
    # scenario's 2 nodes on its 5 x 5 map; the paper-preset scenario-1 model (CNN maps, one MLP over
    # the 7 nodes' inputs) is refused on it, naming both misfits and what to do
    path = write_yaml(small_data, "small.yaml")
    assert main(["episode", "--policy", "learned", "--scenario", str(path)]) == 0
    out = capsys.readouterr().out
    assert "outcome        landed after" in out and " 0 collisions" in out
    assert re.search(r"per node \(Mb\)  [0-9.]+, [0-9.]+\n", out)  # the two nodes' data
    scenario1 = default_model_path().parent / "tbh_ddpg_scenario1.pt"
    want = (f"error: {scenario1}: the model does not fit scenario small: it was trained as tbh-ddpg for "
            "7 nodes and 4 slots per period, observation 393 upper / 397 lower inputs (maps / maps); scenario small "
            "has 2 nodes, a 5 x 5 map (the model's maps are 16 x 16). A model flies the slots per period it was "
            "trained for, and the node count too unless it pools the nodes (agent.upper_actor per_option_land_pooled, "
            "as the shipped model does): fly the shipped model (no model file), train one for this scenario "
            "(hdrl train --scenario FILE), or fly a reference planner (policy oracle, field or greedy)\n")
    assert main(["episode", "--policy", "learned", "--model", str(scenario1), "--scenario", str(path)]) == 2
    assert capsys.readouterr() == ("", want)
    assert main(["eval", str(scenario1), "--scenario", str(path), "--episodes", "1"]) == 2
    assert capsys.readouterr() == ("", want)
    # 3 slots per period: no model fits, the shipped one neither, so it is not offered
    assert main(["episode", "--policy", "learned", "--set", "episode.slots_per_period=3"]) == 2
    err = capsys.readouterr().err
    assert "; scenario scenario-1 has 3 slots per period. A model flies" in err
    assert err.endswith("as the shipped model does): train one for this scenario (hdrl train --scenario FILE), "
                        "or fly a reference planner (policy oracle, field or greedy)\n")


def test_planner_node_refuses_a_model_for_another_scenario(tmp_path, monkeypatch, write_yaml, small_data, capsys):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "ros_log"))
    from hdrl_planner.ros import planner_node

    path = write_yaml(small_data, "small.yaml")
    scenario1 = default_model_path().parent / "tbh_ddpg_scenario1.pt"  # 7 nodes, 16 x 16 maps
    code = planner_node.main(["--ros-args", "-p", "policy:=learned", "-p", f"scenario:={path}",
                              "-p", f"model_path:={scenario1}"])
    assert code == 2
    assert "the model does not fit scenario small" in capsys.readouterr().err


def test_planner_node_refuses_an_unknown_mirror(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "ros_log"))
    from hdrl_planner.ros import planner_node

    assert planner_node.main(["--ros-args", "-p", "mirror:=everything"]) == 2
    assert "parameter mirror: must be one of none, field, all, got 'everything'" in capsys.readouterr().err
