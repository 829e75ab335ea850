"""The shipped models by name (``hdrl eval many_nodes``, ``--model many_nodes``, the planner's
``model_path:=many_nodes``), and the note where a model flies a node count outside the counts it
learned from."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from hdrl_interfaces.config import ConfigError
from hdrl_planner.cli import main
from hdrl_planner.layouts import random_scenario_dict
from hdrl_planner.learning.actors_file import (SHIPPED_MODELS_DIR, learned_node_counts, node_count_note,
                                               read_actors_meta, resolve_actors_path)
from hdrl_planner.learning.cli import resolve_model

MANY = SHIPPED_MODELS_DIR / "tbh_ddpg_many_nodes.pt"
#: the metadata that decides the note: TBH-DDPG with the pooled upper and the per-node lower actor
POOLED = {"algo": "tbh-ddpg", "upper_actor_arch": "per_option_land_pooled", "lower_actor_arch": "per_node"}


def test_a_shipped_model_is_found_by_its_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name in ("many_nodes", "tbh_ddpg_many_nodes", "tbh_ddpg_many_nodes.pt"):
        assert resolve_actors_path(name) == MANY
    # a path that exists wins over the name; a name with a folder is a path, never a shipped model
    Path("many_nodes").write_bytes(b"")
    assert resolve_actors_path("many_nodes") == Path("many_nodes")
    assert resolve_actors_path("sub/default") == Path("sub/default")
    with pytest.raises(ConfigError, match=r"nosuch: no such model file \(the shipped models, by name: "
                                          r"default, many_nodes, scenario1\)"):
        read_actors_meta("nosuch")


def test_the_shipped_models_learned_from_the_counts_models_readme_gives():
    assert learned_node_counts(read_actors_meta("default")[1]) == (7,)
    assert learned_node_counts(read_actors_meta(MANY)[1]) == (3, 5, 7, 10, 14, 20, 32)
    assert learned_node_counts({"random_layout_nodes": "7"}) == (7,)  # a broken entry: the images' count


def test_the_note_names_the_learned_counts_and_the_shipped_planner_s_model_for_the_count():
    only_7 = dict(POOLED)  # no random_layout_nodes: an older file, trained on 7 nodes
    assert node_count_note(only_7, 7) is None
    note = node_count_note(only_7, 20)
    assert note.startswith("the model learned from layouts of 7 nodes and flies 20 here")
    assert note.endswith("The shipped planner flies many_nodes on 20 nodes (learned from 3 to 32; models/README.md)")
    # inside the range of a many-node model (12 is between its counts): no note; outside it (2
    # nodes) a note that names no shipped model, since the shipped planner's model for 2 nodes (the
    # 7-node one) did not learn from 2 either
    wide = dict(POOLED, random_layout_nodes=[3, 32])
    assert node_count_note(wide, 12) is None and node_count_note(wide, 3) is None
    note = node_count_note(wide, 2)
    assert "layouts of 3 to 32 nodes and flies 2 here" in note and "The shipped planner" not in note
    # a model that flies its own count only gets no note: it is refused on others (fit_problem)
    assert node_count_note(dict(POOLED, upper_actor_arch="mlp"), 20) is None


def test_the_shipped_planner_s_own_pick_raises_no_note():
    # the 7-node model on 9 nodes is what the shipped planner flies there (measured: models/README.md);
    # on 10 it is not, and the note names the many-node model
    default = read_actors_meta("default")[1]
    assert node_count_note(default, 9, "default") is None
    assert node_count_note(default, 9, SHIPPED_MODELS_DIR / "tbh_ddpg_default.pt") is None
    assert "The shipped planner flies many_nodes on 10 nodes" in node_count_note(default, 10, "default")
    assert node_count_note(default, 9) is not None  # a copy elsewhere (no path): it learned from 7 only


def _eval_json(capsys, *args) -> dict:
    assert main(["eval", *args, "--episodes", "1", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_eval_reports_the_note_and_flies_the_shipped_model_by_name(tmp_path, capsys):
    layout = tmp_path / "twelve.yaml"
    layout.write_text(yaml.safe_dump(random_scenario_dict(5, num_nodes=12)))
    default = _eval_json(capsys, "default", "--scenario", str(layout))
    assert (default["num_nodes"], default["learned_node_counts"]) == (12, [7])
    assert default["notes"] == [node_count_note(read_actors_meta("default")[1], 12)]
    many = _eval_json(capsys, "many_nodes", "--scenario", str(layout))
    assert many["model"] == str(MANY) and many["notes"] == []
    assert main(["eval", "default", "--scenario", str(layout), "--episodes", "1"]) == 0
    assert "\n  note           the model learned from layouts of 7 nodes and flies 12 here" in capsys.readouterr().out


def test_with_no_model_the_shipped_planner_picks_the_model_by_node_count(tmp_path, capsys):
    # below 10 nodes the 7-node model, from 10 on the many-node one (models/README.md), so that
    # the shipped planner raises no note between 1 and 32 nodes
    seven = SHIPPED_MODELS_DIR / "tbh_ddpg_default.pt"
    assert resolve_model(None) == resolve_model(None, 7) == resolve_model(None, 9) == resolve_model(None, 1) == seven
    assert resolve_model(None, 10) == resolve_model(None, 32) == MANY
    for nodes, model in ((12, MANY), (9, seven)):
        layout = tmp_path / f"n{nodes}.yaml"
        layout.write_text(yaml.safe_dump(random_scenario_dict(5, num_nodes=nodes)))
        r = _eval_json(capsys, "--scenario", str(layout))
        assert (r["model"], r["notes"]) == (str(model), [])


def test_an_episode_prints_the_note_on_stderr_and_keeps_stdout_one_json_object(tmp_path, capsys):
    layout = tmp_path / "twelve.yaml"
    layout.write_text(yaml.safe_dump(random_scenario_dict(5, num_nodes=12)))
    assert main(["episode", "--policy", "learned", "--model", "default", "--scenario", str(layout), "--json"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["scenario"] == "random-5"  # the whole of stdout is the summary
    assert err.startswith("note: the model learned from layouts of 7 nodes and flies 12 here")
    for model in (["--model", "many_nodes"], []):  # by name, and as the shipped planner for 12 nodes
        assert main(["episode", "--policy", "learned", *model, "--scenario", str(layout)]) == 0
        assert "note:" not in capsys.readouterr().err


def test_eval_policy_learned_is_the_shipped_planner_for_the_layout_s_count(tmp_path, capsys):
    layout = tmp_path / "twelve.yaml"
    layout.write_text(yaml.safe_dump(random_scenario_dict(5, num_nodes=12)))
    as_policy = _eval_json(capsys, "--policy", "learned", "--scenario", str(layout), "--references", "none")
    as_model = _eval_json(capsys, "many_nodes", "--scenario", str(layout), "--references", "none")
    assert as_policy["per_episode_reward"] == as_model["per_episode_reward"]
