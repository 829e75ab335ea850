"""``hdrl train --init-from MODEL``: a fine-tuning whose actors start from a trained model's, trained
with the model's network and input settings, the node mask where the model has one, and the run's
own copy of the model for a resume."""

from __future__ import annotations

import json
import shutil

import pytest
import torch
import yaml

from hdrl_planner.cli import main
from hdrl_planner.layouts import random_scenario_dict
from hdrl_planner.learning.actors_file import shipped_model
from hdrl_planner.learning.learned import read_actors
from hdrl_planner.learning.train import INIT_ACTORS_FILE

DEFAULT = shipped_model("default")
MANY = shipped_model("many_nodes")
# no learning at all: no expert-flown episodes, and the first update after far more transitions than
# these episodes store, so the trained actors must be the model's exactly
NO_UPDATES = ["--set", "agent.expert_episodes=0", "--set", "agent.upper.learning_starts=100000",
              "--set", "agent.lower.learning_starts=100000"]


def _train(run, *extra: str) -> list[str]:
    return ["train", "--backend", "direct", "--no-tensorboard", "--checkpoint-every", "1", "--out", str(run), *extra]


def _folder(path, seeds_nodes):
    path.mkdir()
    for seed, nodes in seeds_nodes:
        (path / f"l{seed}.yaml").write_text(yaml.safe_dump(random_scenario_dict(seed, size=16, num_nodes=nodes)))
    return path


def _same_actors(a: dict, b: dict) -> bool:
    return all(torch.equal(a[key][name], b[key][name]) for key in ("upper_actor", "lower_actor") for name in a[key])


def test_without_updates_a_fine_tuning_exports_the_models_actors_and_flies_as_it_does(tmp_path, capsys):
    # the default preset's own upper actor is per_option_land (no node pooling); the model's is the
    # pooled one, and --init-from trains with the model's: otherwise its weights would not load
    run = tmp_path / "run"
    assert main(_train(run, "--scenario", "1", "--episodes", "1", "--init-from", "default", *NO_UPDATES)) == 0
    out = capsys.readouterr().out
    assert f"training tbh-ddpg from {DEFAULT} on scenario 1" in out
    meta = yaml.safe_load((run / "config.yaml").read_text())
    assert meta["train"]["init_from"] == "default"
    assert meta["config"]["agent"]["upper_actor"] == "per_option_land_pooled"
    assert (run / INIT_ACTORS_FILE).read_bytes() == DEFAULT.read_bytes()
    assert _same_actors(read_actors(run / "actors.pt"), read_actors(DEFAULT))
    # the two fly the same episodes alike (greedy actors, same seeds)
    capsys.readouterr()
    assert main(["eval", str(run / "actors.pt"), "--scenario", "2", "--episodes", "2", "--references", "none",
                 "--json"]) == 0
    tuned = json.loads(capsys.readouterr().out)
    assert main(["eval", "default", "--scenario", "2", "--episodes", "2", "--references", "none", "--json"]) == 0
    shipped = json.loads(capsys.readouterr().out)
    assert tuned["reward"] == shipped["reward"]


def test_a_model_with_the_node_mask_fine_tunes_on_one_node_count_with_the_mask(tmp_path):
    # many_nodes learned 3 to 32 nodes: its per-node inputs end with the mask (one more column per
    # node), so a training on 12-node layouts alone must keep the mask for the weights to load
    folder = _folder(tmp_path / "twelve", [(1, 12), (2, 12)])
    run = tmp_path / "run"
    assert main(_train(run, "--scenario", str(folder), "--episodes", "1", "--init-from", "many_nodes",
                       *NO_UPDATES)) == 0
    exported = torch.load(run / "actors.pt", weights_only=True)
    assert exported["random_layout_nodes"] == [12] and exported["learned_node_counts"] == [12]
    assert _same_actors(exported, read_actors(MANY))


def test_a_resumed_fine_tuning_reads_its_own_copy_of_the_model(tmp_path):
    model = tmp_path / "model.pt"
    shutil.copyfile(DEFAULT, model)
    run = tmp_path / "run"
    assert main(_train(run, "--scenario", "1", "--episodes", "3", "--init-from", str(model),
                       "--stop-after", "1", *NO_UPDATES)) == 0
    model.unlink()  # the run no longer needs it
    assert main(["train", "--resume", str(run), "--init-from", str(model)]) == 0  # the same flag: accepted
    assert _same_actors(read_actors(run / "actors.pt"), read_actors(DEFAULT))
    assert len((run / "metrics.csv").read_text().splitlines()) == 1 + 3
    # a run stopped before its first checkpoint starts again from the model, not from scratch
    (run / "checkpoint.pt").unlink()
    (run / "actors.pt").unlink()
    assert main(["train", "--resume", str(run)]) == 0
    assert _same_actors(read_actors(run / "actors.pt"), read_actors(DEFAULT))


@pytest.mark.parametrize("extra, expected", [
    (["--scenario", "FOLDER", "--init-from", "default"],
     "cannot start this training: it learned one node count, without the node mask that layouts of several counts "
     "need: fine-tune a model that learned several (many_nodes), or train from scratch"),
    (["--scenario", "1", "--init-from", "many_nodes"],
     "cannot start this training: it learned several node counts, and its inputs end with a node mask that a "
     "training of 7 nodes alone has not: fine-tune the 7-node model (default) instead"),
    (["--scenario", "1", "--init-from", "default", "--algo", "tbh-sac"],
     "holds tbh-ddpg actors, not tbh-sac's (give --algo tbh-ddpg, or leave --algo out)"),
    (["--scenario", "1", "--init-from", "default", "--set", "agent.hidden_size=64"],
     "--init-from default trains with the model's network and input settings, but --set agent.hidden_size "
     "(the model has 128, this training 64) would change them"),
    (["--scenario", "1", "--init-from", "default", "--config", "CONFIG"],
     "agent.hidden_size (the model has 128, the file 256) would change them"),
    (["--scenario", "FOLDER", "--init-from", "scenario1"],  # an MLP model of 7 nodes alone
     "cannot start this training: it learned one node count, without the node mask"),
    (["--scenario", "1", "--init-from", "BADCOUNTS"],  # a model whose node counts entry is damaged
     "damaged or incompatible actors file (tbh-ddpg for 7 nodes and 4 slots per period"),
    (["--scenario", "TWELVE", "--init-from", "scenario1"],
     "error: --init-from scenario1: the model does not fit the training layout random-3: it was trained as tbh-ddpg "
     "for 7 nodes and 4 slots per period"),
])
def test_a_model_that_cannot_start_the_training_is_refused_before_a_run_exists(tmp_path, capsys, extra, expected):
    folders = {"FOLDER": _folder(tmp_path / "mixed", [(1, 5), (2, 9)]), "TWELVE": _folder(tmp_path / "twelve", [(3, 12)]),
               "CONFIG": tmp_path / "mine.yaml"}
    folders["CONFIG"].write_text("agent: {hidden_size: 256}\n")
    folders["BADCOUNTS"] = tmp_path / "badcounts.pt"
    torch.save(dict(read_actors(DEFAULT), random_layout_nodes="many"), folders["BADCOUNTS"])
    run = tmp_path / "run"
    args = [str(folders.get(a, a)) for a in extra]
    assert main(_train(run, "--episodes", "1", *args)) == 2
    err = capsys.readouterr().err
    assert expected in err and err.startswith("error: ") and "Traceback" not in err, err
    assert not run.exists()


def test_random_layouts_of_several_counts_fine_tune_a_pooled_model_without_further_flags(tmp_path):
    # the config's own check (several counts need pooled actors) sees the model's actors, not the
    # default preset's unpooled upper actor
    run = tmp_path / "run"
    assert main(_train(run, "--scenario", "random", "--episodes", "1", "--init-from", "many_nodes",
                       "--set", "agent.random_layout_nodes=[5, 12]", *NO_UPDATES)) == 0
    exported = torch.load(run / "actors.pt", weights_only=True)
    assert exported["upper_actor_arch"] == "per_option_land_pooled" and exported["random_layout_nodes"] == [5, 12]
    assert _same_actors(exported, read_actors(MANY))
