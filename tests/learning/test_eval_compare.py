"""``hdrl eval MODEL MODEL ...``: several models on the same episodes, the references flown once per
layout, in one table, JSON or chart."""

from __future__ import annotations

import json

import yaml

from hdrl_planner.cli import main
from hdrl_planner.layouts import random_scenario_dict
from hdrl_planner.learning.actors_file import shipped_model


def _json(capsys, argv: list[str]) -> dict:
    capsys.readouterr()
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_each_models_numbers_equal_its_own_evaluation_on_the_same_episodes(capsys):
    both = _json(capsys, ["eval", "default", "scenario1", "--scenario", "2", "--episodes", "2",
                          "--references", "greedy", "--json"])
    assert both["models"] == ["default", "scenario1"] and both["scenario"] == "2"
    (row,) = both["layouts"]
    assert row["scenario"] == "scenario-2" and row["num_nodes"] == 7
    for name in ("default", "scenario1"):
        alone = _json(capsys, ["eval", name, "--scenario", "2", "--episodes", "2", "--references", "greedy", "--json"])
        mine = row["results"][name]
        assert mine["per_episode_reward"] == alone["per_episode_reward"]
        assert mine["references"]["greedy"]["per_episode_reward"] == alone["references"]["greedy"]["per_episode_reward"]
        # each model's difference from greedy is its own mean minus greedy's, on the same episodes
        assert mine["references"]["greedy"]["difference_mean"] == alone["references"]["greedy"]["difference_mean"]
        assert both["summary"][name]["reward_mean"] == alone["reward"]["mean"]


def test_a_folder_table_has_a_row_per_layout_and_counts_the_best_model(tmp_path, capsys):
    folder = tmp_path / "mine"
    folder.mkdir()
    for seed in (3, 4):
        (folder / f"l{seed}.yaml").write_text(yaml.safe_dump(random_scenario_dict(seed, size=16, num_nodes=7)))
    argv = ["eval", "default", "default", "--scenario", str(folder), "--episodes", "1", "--references", "none"]
    data = _json(capsys, argv + ["--json"])
    assert data["models"] == ["default", "default (2)"] and data["folder"] == str(folder)
    assert [r["file"] for r in data["layouts"]] == ["l3.yaml", "l4.yaml"]
    a, b = ([r["results"][m]["reward"]["mean"] for r in data["layouts"]] for m in data["models"])
    assert a == b  # the same model twice: the same episodes, the same rewards
    capsys.readouterr()
    assert main(argv + ["--plot", str(tmp_path / "c.png")]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0] == f"comparison: 2 models over 2 layouts in {folder}, 1 episodes each, noise-free, the same episodes " \
                     "for every planner"
    assert out[1] == f"  default      {shipped_model('default')}"
    rows = [line for line in out if line.startswith("  l3.yaml") or line.startswith("  l4.yaml")]
    assert len(rows) == 2 and f"{a[0]:.2f}" in rows[0] and f"{a[1]:.2f}" in rows[1]
    # a tie counts as best for both, on each of the 2 layouts
    assert out[-1] == "  the best (or tied) model, of 2 layouts: default on 2, default (2) on 2"
    assert (tmp_path / "c.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_model_that_cannot_fly_a_layout_is_refused_before_anything_flies(tmp_path, capsys):
    twelve = tmp_path / "twelve.yaml"
    twelve.write_text(yaml.safe_dump(random_scenario_dict(5, size=16, num_nodes=12)))
    capsys.readouterr()
    assert main(["eval", "default", "scenario1", "--scenario", str(twelve), "--episodes", "1"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "layout 1/1" not in captured.err  # nothing flew
    assert f"{shipped_model('scenario1')}: the model does not fit" in captured.err and "12 nodes" in captured.err
    assert main(["eval", "default", "scenario1", "--policy", "greedy"]) == 2
    assert "give a MODEL or --policy, not both" in capsys.readouterr().err


def test_without_a_scenario_a_comparison_flies_the_layouts_the_run_trained_on(tmp_path, capsys):
    # a shipped model has no say: `hdrl eval many_nodes RUN` compares the two on RUN's own layouts
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "l6.yaml").write_text(yaml.safe_dump(random_scenario_dict(6, size=16, num_nodes=9)))
    run = tmp_path / "run"
    assert main(["train", "--scenario", str(folder), "--backend", "direct", "--episodes", "1", "--no-tensorboard",
                 "--init-from", "many_nodes", "--out", str(run)]) == 0
    capsys.readouterr()
    assert main(["eval", "many_nodes", str(run), "--episodes", "1", "--references", "none", "--json"]) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["folder"] == str(run / "layouts") and [r["file"] for r in data["layouts"]] == ["l6.yaml"]
    assert f"scenario: {run / 'layouts'} (what the runs trained on; --scenario picks another)" in captured.err
