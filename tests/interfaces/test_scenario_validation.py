"""Scenario files: the built-in scenarios of MODEL.md 2 and every refusal rule of MODEL.md 10.

Each refusal must name the file, the field and the problem.
"""

from __future__ import annotations

import pytest

from hdrl_planner.config import Config, ConfigError, UavConfig, load_config
from hdrl_planner.mission import MissionSim
from hdrl_planner.policies import HoverPolicy
from hdrl_planner.runner import run_episode
from hdrl_planner.scenario import load_scenario


def problems(write_yaml, data, config=None, name="bad.yaml"):
    path = write_yaml(data, name)
    with pytest.raises(ConfigError) as exc:
        load_scenario(path, config)
    for p in exc.value.problems:
        assert p.startswith(str(path)), p  # every line names the file
    return exc.value.problems, str(path)


def assert_problem(lines, *parts):
    assert any(all(part in line for part in parts) for line in lines), (parts, lines)


# ---- the built-in scenarios -----------------------------------------------------------------------
# Table 3 (node order as in the table), typed from MODEL.md section 2.
TABLE3 = {
    1: ([(4, 11), (3, 8), (5, 9), (5, 6), (7, 10), (10, 4), (8, 6)], [50, 50, 10, 10, 50, 50, 10], [(6, 4), (10, 7)]),
    2: ([(3, 10), (6, 12), (8, 10), (7, 7), (10, 9), (9, 3), (6, 5)], [50, 50, 10, 10, 50, 50, 10], [(6, 9), (10, 7)]),
    3: ([(9, 13), (8, 10), (6, 3), (5, 6), (5, 10), (9, 4), (3, 2)], [10, 10, 10, 50, 50, 50, 50], [(4, 4), (7, 12)]),
}
# Start = the take-off cell nearest the centre (8,8), ties by lowest (y, x):
#   1: T at x 0-1, y 14-15 -> (1,14) (6.5^2 + 6.5^2) ; 2: T at x 0-1, y 0-1 -> (1,1) ;
#   3: T at x 14-15, y 14-15 -> (14,14).
STARTS = {1: (1, 14), 2: (1, 1), 3: (14, 14)}


@pytest.mark.parametrize("key", [1, 2, 3])
def test_builtin_scenarios_match_table3(key):
    sc = load_scenario(key)
    nodes, data, jammers = TABLE3[key]
    assert list(sc.node_cells) == nodes
    assert list(sc.initial_data_mb) == data
    assert list(sc.jammer_cells) == jammers
    assert sc.world.size == 16
    assert sc.start_cell == STARTS[key]
    assert len(sc.world.takeoff_cells) == 4 and len(sc.world.landing_cells) == 4


def test_scenario1_layout_spot_checks():
    w = load_scenario(1).world
    # MODEL.md scenario-1 rows: y14 "TT......FF......", y10 "...........BB...", y2 "......CC........"
    assert w.code((8, 14)) == "F" and w.code((11, 10)) == "B" and w.code((6, 2)) == "C"
    assert w.code((0, 15)) == "T" and w.code((15, 0)) == "L" and w.code((5, 5)) == "."


def test_small_valid_scenario_loads_and_runs(write_yaml, small_data):
    path = write_yaml(small_data, "small.yaml")
    sc = load_scenario(path)
    assert sc.name == "small" and sc.world.size == 5 and sc.start_cell == (0, 0)
    cfg = load_config()
    summary = run_episode(MissionSim(sc, cfg), HoverPolicy(), 0)
    assert summary["flight_periods"] == 90 and summary["crashed"]
    assert summary["initial_mb"] == 30.0  # 10 + 20


def test_explicit_start(write_yaml, small_data):
    small_data["map"][4] = "TT..."
    small_data["start"] = [1, 0]
    assert load_scenario(write_yaml(small_data)).start_cell == (1, 0)


# ---- MODEL.md 10: one test per rule ------------------------------------------------------------------
def test_wrong_map_size(write_yaml, small_data):
    small_data["map"][2] = "..C...."  # 7 columns in a 5-row map
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "map", "wrong map size", "square")


def test_unknown_cell_code(write_yaml, small_data):
    small_data["map"][1] = "..X.."  # row index 1 is y = 3
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "map[1]", "y=3", "unknown cell code", "X")


@pytest.mark.parametrize("cell", [[5, 0], [-1, 2], [0, 9]])
def test_node_outside_map(write_yaml, small_data, cell):
    small_data["iot_nodes"][1]["cell"] = cell
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "iot_nodes[1].cell", "outside", "5x5")


@pytest.mark.parametrize("cell,code", [([2, 2], "C"), ([1, 1], "F"), ([0, 0], "T"), ([3, 4], "L")])
def test_node_on_non_free_cell(write_yaml, small_data, cell, code):
    small_data["iot_nodes"][0]["cell"] = cell
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "iot_nodes[0].cell", f"'{code}'", "not a free")


def test_jammer_outside_or_on_non_free_cell(write_yaml, small_data):
    small_data["jammers"] = [{"cell": [7, 7]}, {"cell": [2, 2]}]
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "jammers[0].cell", "outside")
    assert_problem(lines, "jammers[1].cell", "'C'", "not a free")


def test_jammer_on_a_node(write_yaml, small_data):
    small_data["jammers"] = [{"cell": [2, 0]}]
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "jammers[0].cell", "same cell as a node")


def test_start_outside_or_not_takeoff(write_yaml, small_data):
    small_data["start"] = [9, 9]
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "start", "outside")
    small_data["start"] = [1, 0]  # free, not T
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "start", "not a take-off")


def test_two_nodes_on_one_cell(write_yaml, small_data):
    small_data["iot_nodes"][1]["cell"] = [2, 0]
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "iot_nodes[1].cell", "two nodes on one cell")


def test_no_takeoff(write_yaml, small_data):
    small_data["map"][4] = "....."
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "map", "no take-off")


def test_no_landing(write_yaml, small_data):
    small_data["map"][0] = "....."
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "map", "no landing cell")


def test_landing_walled_off(write_yaml, small_data):
    # L at (3,4) surrounded by F (2,4), (4,4), (3,3) and the map edge: unreachable.
    small_data["map"][0] = "..FLF"
    small_data["map"][1] = "...F."
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "map", "no landing cell is reachable", "[0, 0]")


def test_landing_too_far_for_energy(write_yaml, small_data):
    # 7 moves from (0,0) to (3,4): 7 * 1.0583 = 7.408 energy.  E_max = 7.4 is not enough, 7.5 is.
    lines, _ = problems(write_yaml, small_data, Config(uav=UavConfig(energy_max=7.4)))
    assert_problem(lines, "map", "7 moves", "E_max = 7.4", "not enough")
    assert load_scenario(write_yaml(small_data, "ok.yaml"), Config(uav=UavConfig(energy_max=7.5)))


def test_scenario1_too_far_for_energy_by_override():
    # Scenario 1: (1,14) -> (14,1) needs 13 + 13 = 26 moves (column x = 1 and row y = 1 are flyable, so the
    # Manhattan bound is met): 26 * 1.058274 = 27.515.  E_max 27.5 refused, 27.6 accepted.
    with pytest.raises(ConfigError) as exc:
        load_scenario(1, load_config(overrides=["uav.energy_max=27.5"]))
    assert_problem(exc.value.problems, "scenario_1.yaml", "map", "26 moves", "not enough")
    assert load_scenario(1, load_config(overrides=["uav.energy_max=27.6"])).num_nodes == 7


@pytest.mark.parametrize("value,word", [(-5, "negative"), (float("nan"), "finite"), (float("inf"), "finite"),
                                        ("ten", "expected a number"), (True, "expected a number"),
                                        (70, "exceeds")])
def test_bad_data_mb(write_yaml, small_data, value, word):
    small_data["iot_nodes"][1]["data_mb"] = value
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "iot_nodes[1].data_mb", word)


def test_nan_written_as_yaml(write_yaml):
    text = "\n".join([
        "map: ['...L.', '.....', '.....', '.....', 'T....']",
        "iot_nodes:",
        "  - {cell: [2, 0], data_mb: .nan}",
    ])
    lines, _ = problems(write_yaml, text)
    assert_problem(lines, "iot_nodes[0].data_mb", "finite")


def test_unknown_keys_are_errors(write_yaml, small_data):
    small_data["jamers"] = []  # typo at the top level
    small_data["iot_nodes"][0]["datamb"] = 3  # typo in a node
    small_data["jammers"][0]["power"] = 3  # unknown key in a jammer
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "jamers", "unknown key")
    assert_problem(lines, "iot_nodes[0].datamb", "unknown key")
    assert_problem(lines, "jammers[0]", "expected {cell: [x, y]}")


def test_missing_and_malformed_fields(write_yaml, small_data):
    del small_data["iot_nodes"]
    lines, _ = problems(write_yaml, small_data)
    assert_problem(lines, "iot_nodes", "missing")
    lines, _ = problems(write_yaml, {"map": small_data["map"], "iot_nodes": [{"cell": [1.5, 0], "data_mb": 1}]})
    assert_problem(lines, "iot_nodes[0].cell", "two integers")
    # a node without data_mb (e.g. the key misspelt) is reported as missing, not as "got None"
    lines, _ = problems(write_yaml, {"map": small_data["map"], "iot_nodes": [{"cell": [1, 0]}]})
    assert_problem(lines, "iot_nodes[0].data_mb", "missing")


def test_every_problem_is_listed(write_yaml, small_data):
    small_data["iot_nodes"][0]["cell"] = [9, 9]
    small_data["iot_nodes"][1]["data_mb"] = -1
    small_data["extra"] = 1
    lines, _ = problems(write_yaml, small_data)
    assert len(lines) == 3


def test_unreadable_and_invalid_yaml(tmp_path, write_yaml):
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ConfigError) as exc:
        load_scenario(missing)
    assert_problem(exc.value.problems, "nope.yaml", "cannot read")
    # a file that is not there lists the built-in names too
    assert exc.value.problems == [f"{missing}: cannot read: No such file or directory (a scenario is a YAML file "
                                  "or a built-in one: 1, 2, 3, or scenario-1, scenario-2, scenario-3)"]
    # a folder where one scenario is wanted says which commands take a folder
    with pytest.raises(ConfigError) as exc:
        load_scenario(tmp_path)
    assert exc.value.problems == [f"{tmp_path}: cannot read: is a directory, not a file: this takes one scenario "
                                  "(name one of its files); hdrl eval, hdrl train and hdrl validate also take a "
                                  "folder of them"]
    bad = write_yaml("map: [unclosed\n", "broken.yaml")
    with pytest.raises(ConfigError) as exc:
        load_scenario(bad)
    assert_problem(exc.value.problems, "broken.yaml", "not valid YAML")


def test_built_in_scenarios_load_by_their_names_too():
    # the name every summary prints ("scenario-2") loads the same file as its key ("2")
    for key in ("1", "2", "3"):
        by_key, by_name = load_scenario(key), load_scenario(f"scenario-{key}")
        assert by_name.name == by_key.name == f"scenario-{key}"
        assert by_name.source == by_key.source and by_name.node_cells == by_key.node_cells
