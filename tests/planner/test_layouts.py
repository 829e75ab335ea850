"""Random scenario layouts and the 8 symmetries of the square (hdrl_planner.layouts, ``hdrl layouts``)."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hdrl_planner.cli import main
from hdrl_planner.config import Config, read_yaml
from hdrl_planner.layouts import (
    DATA_CHOICES_MB,
    NUM_SYMMETRIES,
    corner_block,
    design_layouts,
    layout_seed,
    random_scenario_dict,
    scenario_yaml,
    training_layout,
    transform_cell,
    transform_scenario_dict,
    write_layouts,
)
from hdrl_planner.scenario import load_scenario, resolve_scenario_path, scenario_from_dict

LAYOUT_DIR = Path(__file__).resolve().parents[1] / "data" / "layouts"
CFG = Config()

# A 4x4 map small enough to rotate by hand.  Rows north to south (first row is y = 3).
TINY = {
    "name": "tiny",
    "map": [
        "TT..",  # y=3  T at (0, 3), (1, 3)
        "C...",  # y=2  C at (0, 2); the node at (1, 2)
        "..F.",  # y=1  F at (2, 1); the jammer at (3, 1)
        "...L",  # y=0  L at (3, 0)
    ],
    "iot_nodes": [{"cell": [1, 2], "data_mb": 10}],
    "jammers": [{"cell": [3, 1]}],
}


def without_name(data: dict) -> dict:
    """The dict less its name (symmetries add suffixes to it)."""
    return {k: v for k, v in data.items() if k != "name"}


def corner_of(data: dict, code: str) -> int:
    """The corner 0..3 (SW, SE, NW, NE) whose 2x2 block holds every ``code`` cell of the map."""
    rows = data["map"]
    size = len(rows)
    cells = sorted((x, size - 1 - r) for r, row in enumerate(rows) for x, c in enumerate(row) if c == code)
    matches = [c for c in range(4) if sorted(corner_block(c, size)) == cells]
    assert len(matches) == 1, f"{code} cells {cells} are not one corner 2x2 block"
    return matches[0]


# ---- (a) a hand-worked example ----------------------------------------------------------------------
def test_quarter_turn_by_hand():
    # k = 1: a quarter turn counter-clockwise, (x, y) -> (n - y, x) with n = 3:
    #   T (0, 3) -> (0, 0), T (1, 3) -> (0, 1)      the north-west corner goes to the south-west
    #   C (0, 2) -> (1, 0)
    #   F (2, 1) -> (2, 2)
    #   L (3, 0) -> (3, 3)                           the south-east corner goes to the north-east
    #   node (1, 2) -> (1, 1), jammer (3, 1) -> (2, 3)
    # Rows of the image (north to south; cell (x, y) is row 3 - y, column x):
    #   y=3: L at x=3        -> "...L"
    #   y=2: F at x=2        -> "..F."
    #   y=1: T at x=0        -> "T..."
    #   y=0: T x=0, C x=1    -> "TC.."
    out = transform_scenario_dict(TINY, 1)
    assert out["map"] == ["...L", "..F.", "T...", "TC.."]
    assert out["iot_nodes"] == [{"cell": [1, 1], "data_mb": 10}]
    assert out["jammers"] == [{"cell": [2, 3]}]
    assert out["name"] == "tiny-sym1"
    assert "start" not in out
    assert TINY["map"][0] == "TT.." and TINY["iot_nodes"][0]["cell"] == [1, 2]  # the input is untouched
    sc = scenario_from_dict(out, "tiny-sym1", CFG)
    assert sc.world.code((1, 0)) == "C" and sc.world.code((3, 3)) == "L"
    assert sc.node_cells == ((1, 1),) and sc.jammer_cells == ((2, 3),)


def test_flip_and_start_by_hand():
    # k = 4: mirror west <-> east, (x, y) -> (3 - x, y); the start moves with the map.
    data = dict(TINY, start=[1, 3])
    out = transform_scenario_dict(data, 4)
    assert out["map"] == ["..TT", "...C", ".F..", "L..."]
    assert out["iot_nodes"][0]["cell"] == [2, 2] and out["jammers"][0]["cell"] == [0, 1]
    assert out["start"] == [2, 3]
    assert scenario_from_dict(out, "flip", CFG).start == (2, 3)


def test_identity_and_bad_k():
    assert transform_scenario_dict(TINY, 0) == TINY
    assert transform_scenario_dict(TINY, 0) is not TINY
    for bad in (-1, 8, 1.0, True):
        with pytest.raises(ValueError):
            transform_scenario_dict(TINY, bad)


# ---- (b) the 8 symmetries form a group ------------------------------------------------------------
def repeat(data: dict, k: int, times: int) -> dict:
    for _ in range(times):
        data = transform_scenario_dict(data, k)
    return data


@pytest.mark.parametrize("k", [1, 2, 3])
def test_rotations_have_order_dividing_four(k):
    s1 = read_yaml(resolve_scenario_path("1"))
    assert without_name(repeat(s1, k, 4)) == without_name(s1)
    assert without_name(repeat(s1, k, 1)) != without_name(s1)


@pytest.mark.parametrize("k", [4, 5, 6, 7])
def test_flips_are_involutions(k):
    s1 = read_yaml(resolve_scenario_path("1"))
    assert without_name(repeat(s1, k, 2)) == without_name(s1)
    assert without_name(repeat(s1, k, 1)) != without_name(s1)


def test_symmetries_closed_under_composition():
    size = 5
    cells = [(x, y) for y in range(size) for x in range(size)]
    perms = {k: [transform_cell(c, k, size) for c in cells] for k in range(NUM_SYMMETRIES)}
    assert len({tuple(p) for p in perms.values()}) == NUM_SYMMETRIES
    for a in range(NUM_SYMMETRIES):
        for b in range(NUM_SYMMETRIES):
            composed = [transform_cell(transform_cell(c, a, size), b, size) for c in cells]
            assert composed in perms.values(), (a, b)


def test_all_images_of_scenario_1_distinct_and_valid():
    s1 = read_yaml(resolve_scenario_path("1"))
    images = [transform_scenario_dict(s1, k) for k in range(NUM_SYMMETRIES)]
    keys = {repr(without_name(d)) for d in images}
    assert len(keys) == NUM_SYMMETRIES
    assert len({tuple(d["map"]) for d in images}) == NUM_SYMMETRIES
    for k, d in enumerate(images):
        sc = scenario_from_dict(d, f"scenario 1 sym {k}", CFG)
        assert sc.num_nodes == 7 and len(sc.jammer_cells) == 2
        assert sc.initial_data_mb == tuple(float(n["data_mb"]) for n in s1["iot_nodes"])  # node order kept
        assert sc.name == ("scenario-1" if k == 0 else f"scenario-1-sym{k}")


# ---- (c) random layouts -------------------------------------------------------------------------
@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10**6))
def test_random_layout_valid(seed):
    d = random_scenario_dict(seed)
    sc = scenario_from_dict(d, f"random {seed}", CFG)
    assert d["name"] == f"random-{seed}" and "start" not in d
    assert sc.world.size == 16 and sc.num_nodes == 7 and len(sc.jammer_cells) == 2
    assert corner_of(d, "T") != corner_of(d, "L")
    assert all(n["data_mb"] in DATA_CHOICES_MB for n in d["iot_nodes"])
    cells = [tuple(n["cell"]) for n in d["iot_nodes"]] + [tuple(j["cell"]) for j in d["jammers"]]
    assert len(set(cells)) == 9
    obstacle_cells = sum(row.count(c) for row in d["map"] for c in "CFB")
    assert 4 * 4 <= obstacle_cells <= 8 * 9
    assert set("".join(d["map"])) <= set(".CFBTL")
    assert random_scenario_dict(seed) == d


@settings(max_examples=30, deadline=None)
@given(a=st.integers(0, 10**6), b=st.integers(0, 10**6))
def test_different_seeds_differ(a, b):
    if a != b:
        assert without_name(random_scenario_dict(a)) != without_name(random_scenario_dict(b))


def test_random_layout_corners_cover_all_pairs():
    pairs = {(corner_of(d, "T"), corner_of(d, "L")) for d in map(random_scenario_dict, range(200))}
    assert pairs == {(t, l) for t in range(4) for l in range(4) if t != l}


def test_random_layout_other_sizes_and_bad_arguments():
    d = random_scenario_dict(5, size=12, num_nodes=3, num_jammers=0)
    sc = scenario_from_dict(d, "small random", CFG)
    assert sc.world.size == 12 and sc.num_nodes == 3 and sc.jammer_cells == ()
    with pytest.raises(ValueError, match="seed"):
        random_scenario_dict(-1)
    with pytest.raises(ValueError, match="size"):
        random_scenario_dict(0, size=3)
    with pytest.raises(ValueError):
        random_scenario_dict(0, size=5)  # 4..8 blocks of 2x2..3x3 cannot fit beside T and L


# ---- (d) the training stream --------------------------------------------------------------------
def fingerprint(sc) -> tuple:
    return (sc.name, sc.world.rows, sc.node_cells, sc.initial_data_mb, sc.jammer_cells, sc.start, sc.source)


def test_training_layout_deterministic_and_mixed():
    first = [training_layout(i, 3) for i in range(20)]
    again = [training_layout(i, 3) for i in range(20)]
    assert [fingerprint(s) for s in first] == [fingerprint(s) for s in again]
    names = [s.name for s in first]
    assert any(n.startswith("scenario-") for n in names)
    assert any(n.startswith("random-") for n in names)
    assert first[4].source == "<layout seed 3 index 4>"
    assert all(s.num_nodes == 7 and len(s.jammer_cells) == 2 and s.world.size == 16 for s in first)
    other = [training_layout(i, 4) for i in range(20)]
    assert [fingerprint(s)[:5] for s in other] != [fingerprint(s)[:5] for s in first]


# ---- (e) hand-written layouts -------------------------------------------------------------------
@pytest.mark.parametrize("name", ["hand_a", "hand_b", "hand_c"])
def test_hand_layouts_validate(name, capsys):
    path = LAYOUT_DIR / f"{name}.yaml"
    assert main(["validate", str(path)]) == 0
    assert capsys.readouterr().out.strip() == "ok"
    sc = load_scenario(path, CFG)
    assert sc.world.size == 16 and sc.num_nodes == 7 and len(sc.jammer_cells) == 2
    maps = {tuple(read_yaml(resolve_scenario_path(k))["map"]) for k in "123"}
    assert sc.world.rows not in maps


def test_hand_layouts_use_new_corner_pairs():
    builtin = {(corner_of(d, "T"), corner_of(d, "L")) for d in (read_yaml(resolve_scenario_path(k)) for k in "123")}
    hand = [(corner_of(d, "T"), corner_of(d, "L")) for d in (read_yaml(LAYOUT_DIR / f"{n}.yaml")
                                                           for n in ("hand_a", "hand_b", "hand_c"))]
    assert len(set(hand)) == 3 and not set(hand) & builtin


# ---- (f) files and the CLI ----------------------------------------------------------------------
def test_scenario_yaml_round_trip(tmp_path):
    s1 = read_yaml(resolve_scenario_path("1"))
    for data in (s1, dict(TINY, start=[0, 3]), random_scenario_dict(9)):
        path = tmp_path / "s.yaml"
        path.write_text(scenario_yaml(data, "a header"))
        assert read_yaml(path) == data
        assert path.read_text().startswith("# a header\n")


def test_write_layouts(tmp_path):
    paths = write_layouts(tmp_path / "out", 5, 3)
    assert [p.name for p in paths] == ["random-5-0.yaml", "random-5-1.yaml", "random-5-2.yaml"]
    scenarios = [load_scenario(p, CFG) for p in paths]
    assert [s.name for s in scenarios] == ["random-5-0", "random-5-1", "random-5-2"]
    assert len({s.world.rows for s in scenarios}) == 3
    assert [p.read_text() for p in write_layouts(tmp_path / "again", 5, 3)] == [p.read_text() for p in paths]


def test_cli_writes_loadable_files(tmp_path, capsys):
    out = tmp_path / "layouts"
    assert main(["layouts", "--seed", "7", "--count", "4", "--out", str(out)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    files = sorted(out.glob("*.yaml"))
    assert len(lines) == 4 and [f.name for f in files] == [f"random-7-{k}.yaml" for k in range(4)]
    for f in files:
        assert load_scenario(f, CFG).num_nodes == 7
        assert main(["validate", str(f)]) == 0


def test_cli_writes_layouts_of_another_node_count(tmp_path, capsys):
    # --nodes 12: the same generator with 12 nodes (the draws of random_scenario_dict(seed, num_nodes=12))
    out = tmp_path / "layouts"
    assert main(["layouts", "--seed", "7", "--count", "2", "--nodes", "12", "--out", str(out)]) == 0
    assert capsys.readouterr().out.count("(12 nodes, 2 jammers)") == 2
    for k, f in enumerate(sorted(out.glob("*.yaml"))):
        sc = load_scenario(f, CFG)
        want = scenario_from_dict(random_scenario_dict(layout_seed(7, k), num_nodes=12), "x", CFG)
        assert sc.num_nodes == 12 and sc.node_cells == want.node_cells
        assert "--nodes 12" in f.read_text()


@pytest.mark.parametrize("argv, word", [(["--count", "0"], "--count"), (["--count", "-2"], "--count"),
                                        (["--seed", "-1"], "--seed"), (["--nodes", "0"], "--nodes"),
                                        (["--nodes", "33"], "--nodes")])
def test_cli_bad_arguments_exit_2(tmp_path, capsys, argv, word):
    out = tmp_path / "never"
    assert main(["layouts", "--out", str(out), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and word in err
    assert not out.exists()


def test_the_design_layouts_are_the_generator_layouts_of_their_seeds():
    # design_layouts(count=2): seeds 556000 and 556001, each the validated random_scenario_dict of its seed
    got = design_layouts(CFG, count=2)
    assert [label for label, _ in got] == ["design 556000", "design 556001"]
    for (_, sc), seed in zip(got, (556000, 556001)):
        want = scenario_from_dict(random_scenario_dict(seed), f"random-{seed}", CFG)
        assert sc.node_cells == want.node_cells and sc.jammer_cells == want.jammer_cells and sc.name == want.name
