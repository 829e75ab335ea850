"""``hdrl eval`` flies greedy and the oracle on the same evaluation episodes as the planner it
evaluates (``--references``), and says by how much and in how many episodes the planner beats them."""

from __future__ import annotations

import json
from pathlib import Path

from hdrl_planner.cli import main
from hdrl_planner.config import load_config
from hdrl_planner.learning.evaluate import evaluate_policy
from hdrl_planner.policies import load_policy


def _eval(capsys, *args) -> dict:
    assert main(["eval", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_a_reference_is_flown_on_the_planner_s_episodes(capsys):
    r = _eval(capsys, "--policy", "hover", "--scenario", "2", "--episodes", "2", "--seed", "3",
              "--references", "greedy")
    assert list(r["references"]) == ["greedy"]
    # the same evaluation seeds, flown independently here
    greedy = evaluate_policy(load_policy("greedy", "", load_config(None)), "2", load_config(None), 2, seed=3)
    ref = r["references"]["greedy"]
    assert ref["per_episode_reward"] == greedy["per_episode_reward"]
    assert ref["difference_mean"] == r["reward"]["mean"] - greedy["reward"]["mean"]
    # hovering collects nothing and lands nowhere: far below greedy in each episode (the count
    # is of episodes where the planner is at least the reference)
    assert ref["difference_mean"] < -1000 and ref["at_least_episodes"] == 0
    # and the other way round greedy is at least hover in both
    r = _eval(capsys, "--policy", "greedy", "--scenario", "2", "--episodes", "2", "--seed", "3", "--references", "hover")
    assert r["references"]["hover"]["at_least_episodes"] == 2


def test_the_model_is_compared_with_greedy_and_the_oracle_by_default(capsys):
    r = _eval(capsys, "--scenario", "1", "--episodes", "1")
    assert list(r["references"]) == ["greedy", "oracle"]
    assert main(["eval", "--scenario", "1", "--episodes", "1"]) == 0
    text = capsys.readouterr().out
    assert f"  greedy         {r['references']['greedy']['reward']['mean']:.2f} +- 0.00 on the same episodes: the model " \
           f"{r['references']['greedy']['difference_mean']:+.2f}, at least greedy's reward in " in text
    # a reference never evaluates against itself; 'none' turns them off
    assert list(_eval(capsys, "--policy", "greedy", "--episodes", "1")["references"]) == ["oracle"]
    assert "references" not in _eval(capsys, "--episodes", "1", "--references", "none")


def test_an_unknown_reference_is_refused_naming_the_known_ones(capsys):
    import pytest

    with pytest.raises(SystemExit) as exc:
        main(["eval", "--references", "greedy,bogus"])
    assert exc.value.code == 2
    assert "--references: unknown reference policy bogus (known: hover, random, greedy" in capsys.readouterr().err


def test_over_layouts_adds_up_each_layout_s_means():
    from hdrl_planner.learning.evaluate import over_layouts

    # planner 10 and 4 against greedy 9 and 6: means 7 and 7.5; at least greedy on the first only;
    # a tie within TIE_TOLERANCE (1e-9) counts as at least
    rows = [{"reward": {"mean": 10.0}, "references": {"greedy": {"reward": {"mean": 9.0}}}},
            {"reward": {"mean": 4.0}, "references": {"greedy": {"reward": {"mean": 6.0}}}},
            {"reward": {"mean": 5.0}, "references": {"greedy": {"reward": {"mean": 5.0 + 1e-12}}}}]
    assert over_layouts(rows[:2]) == {"layouts": 2, "reward_mean": 7.0,
                                      "references": {"greedy": {"reward_mean": 7.5, "at_least_layouts": 1}}}
    assert over_layouts(rows)["references"]["greedy"]["at_least_layouts"] == 2


def _layouts(folder, seeds_nodes):
    import yaml

    from hdrl_planner.layouts import random_scenario_dict

    folder.mkdir()
    for seed, nodes in seeds_nodes:
        (folder / f"l{seed}.yaml").write_text(yaml.safe_dump(random_scenario_dict(seed, num_nodes=nodes)))
    return folder


def test_a_folder_of_layouts_is_evaluated_layout_by_layout(tmp_path, capsys):
    folder = _layouts(tmp_path / "mine", [(11, 10), (12, 7)])
    r = _eval(capsys, "--scenario", str(folder), "--episodes", "1", "--references", "greedy")
    assert [row["file"] for row in r["layouts"]] == ["l11.yaml", "l12.yaml"]
    # each row is what hdrl eval says of that file alone; the 10-node layout flies the many-node
    # model, the 7-node one the 7-node model (the shipped planner picks by node count)
    for row in r["layouts"]:
        alone = _eval(capsys, "--scenario", str(folder / row["file"]), "--episodes", "1", "--references", "greedy")
        assert row == {"file": row["file"], **alone}
    assert [Path(row["model"]).name for row in r["layouts"]] == ["tbh_ddpg_many_nodes.pt", "tbh_ddpg_default.pt"]
    assert r["summary"]["reward_mean"] == sum(row["reward"]["mean"] for row in r["layouts"]) / 2
    assert main(["eval", "--scenario", str(folder), "--episodes", "1", "--references", "greedy"]) == 0
    out, err = capsys.readouterr()
    assert "over 2 layouts in" in out and "the planner's mean reward is at least greedy's on" in out
    assert "layout 2/2 l12.yaml: reward" in err  # progress on stderr


def test_a_broken_file_in_the_folder_stops_everything_before_anything_flies(tmp_path, capsys):
    folder = _layouts(tmp_path / "mine", [(11, 4)])
    (folder / "bad.yaml").write_text("name: bad\nmap: [\"TT\"]\n")
    assert main(["eval", "--scenario", str(folder), "--episodes", "1"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and "bad.yaml" in err and "layout 1/" not in err
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["eval", "--scenario", str(empty)]) == 2
    assert f"{empty}: no scenario files (*.yaml, *.yml) in this folder" in capsys.readouterr().err


def test_a_model_that_fits_none_of_the_layouts_is_refused_once_per_layout_named(tmp_path, capsys):
    from hdrl_planner.learning.actors_file import SHIPPED_MODELS_DIR

    # the paper-preset model flies 7 nodes only: three 4-node layouts, the first two problems in
    # full, the third by its file name
    folder = _layouts(tmp_path / "mine", [(11, 4), (12, 4), (13, 4)])
    assert main(["eval", str(SHIPPED_MODELS_DIR / "tbh_ddpg_scenario1.pt"), "--scenario", str(folder)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 3 and all("has 4 nodes" in line for line in lines[:2])
    assert lines[2] == f"error: and 1 more layouts of {folder} the model does not fit: l13.yaml"


def test_plot_draws_the_planner_beside_the_references(tmp_path, capsys):
    from PIL import Image

    folder = _layouts(tmp_path / "mine", [(11, 4), (12, 5), (13, 6)])
    one, many = tmp_path / "one.png", tmp_path / "many.png"
    assert main(["eval", "--policy", "hover", "--scenario", "2", "--episodes", "1", "--references", "greedy",
                 "--plot", str(one)]) == 0
    assert main(["eval", "--policy", "hover", "--scenario", str(folder), "--episodes", "1", "--references",
                 "greedy", "--plot", str(many)]) == 0
    assert f"wrote {many}" in capsys.readouterr().err
    # a PNG each; the figure widens with the layouts (1.1 in per layout + 2 in, at least 5 in, 130 dpi)
    w1, w3 = Image.open(one).size[0], Image.open(many).size[0]
    assert (w1, w3) == (round(5.0 * 130), round((1.1 * 3 + 2) * 130))


def test_a_built_in_name_wins_over_a_folder_of_that_name(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    _layouts(tmp_path / "2", [(11, 4)])  # a folder named like scenario 2
    r = _eval(capsys, "--policy", "hover", "--scenario", "2", "--episodes", "1", "--references", "none")
    assert r["scenario"] == "scenario-2" and "layouts" not in r
