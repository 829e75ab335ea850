"""``hdrl train --scenario FOLDER``: a planner trained on the user's own layouts, one file per
episode under one of the 8 symmetries (layouts.FolderLayouts), from the run's own copy of the
folder, with the node counts of the files deciding the padding."""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest
import torch
import yaml

from hdrl_interfaces.config import ConfigError
from hdrl_interfaces.scenario import scenario_to_dict
from hdrl_planner.cli import main
from hdrl_planner.config import load_config
from hdrl_planner.layouts import FolderLayouts, random_scenario_dict, transform_scenario_dict
from hdrl_planner.learning.actors_file import describe_actors, learned_node_counts, node_count_note
from hdrl_planner.learning.presets import preset_overrides
from hdrl_planner.learning.train import TrainArgs, Trainer

POOLED = ["agent.upper_actor=per_option_land_pooled"]
SMALL = ["agent.hidden_size=16", "agent.batch_size=16", "agent.expert_episodes=1", "agent.upper.learning_starts=16",
         "agent.lower.learning_starts=16", "agent.upper.update_every=1", "agent.lower.update_every=1"]


def _folder(path, seeds_nodes, size: int = 16):
    path.mkdir()
    for seed, nodes in seeds_nodes:
        data = random_scenario_dict(seed, size=size, num_nodes=nodes)
        (path / f"l{seed}.yaml").write_text(f"# layout {seed}\n" + yaml.safe_dump(data))
    return path


def _config(*extra: str, preset: str = "default"):
    return load_config(None, preset_overrides(preset) + list(extra))


def _trainer(folder, run, cfg, episodes: int = 4, **kw) -> Trainer:
    return Trainer(TrainArgs(scenario=str(folder), episodes=episodes, backend="direct", tensorboard=False,
                             checkpoint_every=2, seed=3, **kw), cfg, run)


def _rows(run) -> list[dict]:
    with (run / "metrics.csv").open() as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


# ---- the stream -----------------------------------------------------------------------------------
def test_each_episode_flies_one_file_under_one_symmetry_drawn_from_seed_and_episode(tmp_path):
    folder = _folder(tmp_path / "mine", [(11, 4), (12, 6), (13, 9)])
    layouts = FolderLayouts(folder)
    assert [p.name for p in layouts.files] == ["l11.yaml", "l12.yaml", "l13.yaml"]
    assert layouts.node_counts == (4, 6, 9) and layouts.map_sizes == {16: ["l11.yaml", "l12.yaml", "l13.yaml"]}
    seen = set()
    for index in range(200):
        # the documented draw: default_rng([seed, index, 11]) picks the file, then the symmetry
        rng = np.random.default_rng([5, index, 11])
        k, symmetry = int(rng.integers(3)), int(rng.integers(8))
        expected = transform_scenario_dict(random_scenario_dict(11 + k, num_nodes=(4, 6, 9)[k]), symmetry)
        got = scenario_to_dict(layouts.layout(index, 5))
        assert got == {key: expected[key] for key in got}
        seen.add((k, symmetry))
    assert len(seen) == 24  # every file under every symmetry, within 200 episodes
    assert scenario_to_dict(layouts.layout(0, 5)) == scenario_to_dict(layouts.layout(0, 5))  # deterministic


# ---- training -------------------------------------------------------------------------------------
@pytest.mark.slow
def test_a_run_trains_on_its_copy_of_the_folder_and_resumes_from_it_exactly(tmp_path):
    folder = _folder(tmp_path / "mine", [(21, 7), (22, 7)])
    cfg = _config(*SMALL)
    t = _trainer(folder, tmp_path / "straight", cfg)
    t.train(progress=False)
    t.close()
    straight = _rows(tmp_path / "straight")
    names = {f"random-{s}" for s in (21, 22)} | {f"random-{s}-sym{k}" for s in (21, 22) for k in range(1, 8)}
    assert len(straight) == 4 and {r["scenario"] for r in straight} <= names
    # the run holds the folder's files as they were (comments included)
    for name in ("l21.yaml", "l22.yaml"):
        assert (tmp_path / "straight" / "layouts" / name).read_text() == (folder / name).read_text()
    # a second run stopped after 2 episodes, the user's folder then gone: the resume flies the copy
    # and recomputes the remaining episodes exactly
    t = _trainer(folder, tmp_path / "split", cfg)
    t.train(stop_after=2, progress=False)
    t.close()
    shutil.rmtree(folder)
    targs, cfg2 = Trainer.read_run_config(tmp_path / "split")
    t = Trainer(targs, cfg2, tmp_path / "split")
    t.train(resume=True, progress=False)
    t.close()
    assert _rows(tmp_path / "split") == straight
    actors = torch.load(tmp_path / "split" / "actors.pt", weights_only=True)
    assert actors["scenario"] == "mine" and actors["learned_node_counts"] == [7]
    assert actors["dims"]["num_nodes"] == 7


@pytest.mark.slow
def test_layouts_of_several_counts_train_one_pooled_model_that_knows_its_counts(tmp_path):
    folder = _folder(tmp_path / "mine", [(31, 5), (32, 12)])
    t = _trainer(folder, tmp_path / "run", _config(*POOLED, *SMALL), episodes=2)
    assert t.dims.num_nodes == 12 and t.node_counts == (5, 12)  # padded to the largest count
    t.train(progress=False)
    t.close()
    meta = torch.load(tmp_path / "run" / "actors.pt", weights_only=True)
    assert learned_node_counts(meta) == (5, 12)  # not the images' 7: the folder has none
    assert "layouts of 5, 12 nodes (inputs for 12 nodes)" in describe_actors(meta)
    assert node_count_note(meta, 8) is None  # inside the counts it learned from
    assert node_count_note(meta, 20).startswith("the model learned from layouts of 5 to 12 nodes and flies 20")


def test_the_cli_trains_on_a_folder_and_the_model_evaluates_on_it(tmp_path, capsys):
    folder = _folder(tmp_path / "mine", [(41, 6), (42, 6)])
    run = tmp_path / "run"
    assert main(["train", "--scenario", str(folder), "--backend", "direct", "--episodes", "1", "--no-tensorboard",
                 "--out", str(run), *sum((["--set", s] for s in SMALL), [])]) == 0
    out = capsys.readouterr().out
    assert f"training tbh-ddpg on the 2 layouts of {folder} (6 nodes; one per episode, under the 8 symmetries)" in out
    assert main(["eval", str(run), "--scenario", str(folder), "--episodes", "1", "--references", "none"]) == 0
    out = capsys.readouterr().out
    assert "over 2 layouts in" in out and "l41.yaml" in out and "l42.yaml" in out


# ---- what is refused, before anything is written ----------------------------------------------------
def test_what_a_folder_training_refuses_is_said_and_writes_nothing(tmp_path, capsys):
    mixed = _folder(tmp_path / "mixed", [(51, 5), (52, 12)])
    run = tmp_path / "run"
    with pytest.raises(ConfigError, match=r"the layouts of .*mixed have 5 and 12 nodes: tbh-ddpg's actors depend on "
                                          r"the node count .*--set agent.upper_actor=per_option_land_pooled"):
        _trainer(mixed, run, _config())
    with pytest.raises(ConfigError, match=r"agent.random_layout_nodes is the node counts of --scenario random; the "
                                          r"layouts of .*mixed bring their own \(5 and 12 nodes\): drop the key"):
        _trainer(mixed, run, _config(*POOLED, "agent.random_layout_nodes=[3, 9]"))
    sizes = tmp_path / "sizes"
    sizes.mkdir()
    for size, seed in ((12, 61), (16, 62)):
        (sizes / f"y{size}.yaml").write_text(yaml.safe_dump(random_scenario_dict(seed, size=size)))
    # the paper preset's inputs hold the maps, whose size fixes the network's input ...
    with pytest.raises(ConfigError, match=r"maps of several sizes \(12 x 12: y12.yaml; 16 x 16: y16.yaml\)"):
        _trainer(sizes, run, _config(preset="paper"))
    # ... the default preset's do not: it trains over both sizes
    assert _trainer(sizes, run, _config()).folder.map_sizes == {12: ["y12.yaml"], 16: ["y16.yaml"]}
    with pytest.raises(ValueError, match="needs --backend direct"):
        Trainer(TrainArgs(scenario=str(sizes), backend="ros", tensorboard=False), _config(), run)
    (sizes / "bad.yaml").write_text("name: bad\nmap: [\"TT\"]\n")
    args = ["train", "--scenario", str(sizes), "--backend", "direct", "--episodes", "1", "--out", str(run)]
    assert main(args) == 2
    out, err = capsys.readouterr()
    assert "bad.yaml" in err and "Traceback" not in err and not run.exists()
    assert main(args[:3] + ["--episodes", "1", "--out", str(run)]) == 2  # the ROS backend, the default
    assert "(a folder) trains on one of its layouts every episode" in capsys.readouterr().err and not run.exists()


# ---- --eval-scenario: the layouts that pick actors_best.pt ------------------------------------------
@pytest.mark.slow
def test_the_evaluations_fly_the_eval_scenario_from_the_run_s_copy(tmp_path):
    from hdrl_planner.learning.evaluate import EVAL_SEED_BASE
    from hdrl_planner.learning.learned import LearnedPolicy
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.runner import run_episode
    from hdrl_interfaces.scenario import load_scenario

    train, held = _folder(tmp_path / "train", [(71, 7)]), _folder(tmp_path / "held", [(72, 7), (73, 7)])
    cfg = _config(*SMALL)
    t = _trainer(train, tmp_path / "run", cfg, episodes=2, eval_every=2, eval_episodes=2, eval_scenario=str(held))
    t.train(progress=False)
    t.close()
    assert sorted(p.name for p in (tmp_path / "run" / "eval_layouts").iterdir()) == ["l72.yaml", "l73.yaml"]
    # the evaluation after the last episode flew the final actors: their mean over the two held-out
    # layouts and the two evaluation seeds, flown here on their own
    policy = LearnedPolicy.load(tmp_path / "run" / "actors.pt", cfg.agent)
    rewards = [run_episode(MissionSim(load_scenario(str(held / f"l{s}.yaml"), cfg), cfg), policy,
                           EVAL_SEED_BASE + 999_000 + k)["reward"] for s in (72, 73) for k in range(2)]
    assert float(_rows(tmp_path / "run")[-1]["eval_reward"]) == pytest.approx(np.mean(rewards), rel=1e-12)
    # a resume reads the copy, not the folder
    shutil.rmtree(held)
    targs, cfg2 = Trainer.read_run_config(tmp_path / "run")
    assert len(Trainer(targs, cfg2, tmp_path / "run").eval_layouts) == 2


def test_eval_layouts_the_actors_cannot_fly_are_refused(tmp_path, capsys):
    train, other = _folder(tmp_path / "train", [(81, 7)]), _folder(tmp_path / "other", [(82, 9)])
    with pytest.raises(ConfigError, match=r"--eval-scenario .*other: the actors of this training cannot fly 1 of "
                                          r"its 1 layouts \(random-82\): they are tbh-ddpg for 7 nodes"):
        _trainer(train, tmp_path / "run", _config(), eval_every=2, eval_scenario=str(other))
    assert not (tmp_path / "run").exists()
    assert main(["train", "--scenario", str(train), "--backend", "direct", "--eval-scenario", str(other),
                 "--out", str(tmp_path / "run")]) == 2
    assert "--eval-scenario picks the layouts of the evaluations of --eval-every N" in capsys.readouterr().err


# ---- maps smaller than the CNN encoder -----------------------------------------------------------------
def test_a_map_smaller_than_the_encoder_trains_without_maps_and_is_refused_with_them(tmp_path):
    # 5 x 5: 2Y - 1 = 9 cannot hold the encoder's 11 x 11 local crop
    small = tmp_path / "small.yaml"
    small.write_text(yaml.safe_dump({"name": "small", "map": ["...L.", ".....", "..C..", ".F...", "T...."],
                                     "iot_nodes": [{"cell": [2, 0], "data_mb": 10}, {"cell": [4, 3], "data_mb": 20}],
                                     "jammers": [{"cell": [4, 0]}]}))
    args = TrainArgs(scenario=str(small), episodes=1, backend="direct", tensorboard=False)
    t = Trainer(args, _config(*SMALL), tmp_path / "run")  # the default preset's inputs see no maps
    assert t.encoder.map_size == 11  # built at the smallest size, 6 x 6, and never used
    assert t.run_episode(0)["flight_periods"] > 0
    t.close()
    with pytest.raises(ConfigError, match=r"the map of small is 5 x 5; the inputs maps / maps see the maps through "
                                          r"the CNN encoder, which needs maps of at least 6 x 6"):
        Trainer(args, _config(preset="paper"), tmp_path / "run2")


# ---- hdrl eval RUN: by default the layouts the run trained on ------------------------------------------
def test_eval_of_a_run_flies_what_it_trained_on_unless_told_otherwise(tmp_path, capsys):
    from hdrl_planner.learning.cli import trained_scenario

    folder = _folder(tmp_path / "mine", [(91, 6), (92, 6)])
    small = sum((["--set", s] for s in SMALL), [])
    for run, scenario in ((tmp_path / "f", str(folder)), (tmp_path / "s2", "2")):
        assert main(["train", "--scenario", scenario, "--backend", "direct", "--episodes", "1", "--no-tensorboard",
                     "--out", str(run), *small]) == 0
    capsys.readouterr()
    assert trained_scenario(str(tmp_path / "f")) == str(tmp_path / "f" / "layouts")  # the run's copy
    assert trained_scenario(str(tmp_path / "f" / "actors.pt")) == str(tmp_path / "f" / "layouts")
    assert trained_scenario(str(tmp_path / "s2")) == "2"
    assert trained_scenario("default") is None and trained_scenario(None) is None  # a shipped model, none
    capsys.readouterr()
    moved = tmp_path / "moved"  # a run whose scenario file is not there from here: said, then scenario 1
    moved.mkdir()
    (moved / "config.yaml").write_text(yaml.safe_dump({"train": {"scenario": "gone/field.yaml"}}))
    assert trained_scenario(str(moved)) is None
    assert "trained on gone/field.yaml, which is not there from here; flying scenario 1" in capsys.readouterr().err
    assert main(["eval", str(tmp_path / "f"), "--episodes", "1", "--references", "none", "--json"]) == 0
    out, err = capsys.readouterr()
    assert [r["file"] for r in json.loads(out)["layouts"]] == ["l91.yaml", "l92.yaml"]
    assert f"scenario: {tmp_path / 'f' / 'layouts'} (what the run trained on; --scenario picks another)" in err
    assert main(["eval", str(tmp_path / "s2"), "--episodes", "1", "--references", "none", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["scenario"] == "scenario-2"
    # --scenario wins; a shipped model (no run) flies scenario 1 as before
    assert main(["eval", str(tmp_path / "s2"), "--scenario", "3", "--episodes", "1", "--references", "none",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["scenario"] == "scenario-3"
