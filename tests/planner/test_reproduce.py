"""hdrl reproduce (issue 10): experiment files, trial planning, resume and skip, status, the report, Ray Tune."""

from __future__ import annotations

import contextlib
import csv
import importlib.util
import io
import json
import re
import shutil
import time
from contextlib import redirect_stdout
from pathlib import Path

import numpy as np
import pytest
import yaml

from hdrl_interfaces.inputs import ConfigError
from hdrl_planner.reproduce import plan as planmod
from hdrl_planner.reproduce import report, trial
from hdrl_planner.reproduce.plan import TrainSpec, make_plan, missing_work, status
from hdrl_planner.reproduce.spec import EXPERIMENTS_DIR, load_experiment, load_experiments

ROOT = Path(__file__).resolve().parents[2]
NAMES = ["fig6", "fig7", "fig8", "fig9", "fig10", "fig11", "table5", "table6", "fig12"]


def _yaml(name: str) -> dict:
    return yaml.safe_load((EXPERIMENTS_DIR / f"{name}.yaml").read_text())


def _write(tmp: Path, name: str, data: dict) -> Path:
    tmp.mkdir(parents=True, exist_ok=True)
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def tiny_experiments(tmp: Path, names=("fig6",), episodes=2, eval_episodes=1, algorithms=("tbh-ddpg",),
                     presets=("default",)) -> Path:
    """Copies of the packaged experiments whose quick preset trains ``episodes`` episodes of a few
    algorithms and presets (the real trial path, in seconds)."""
    d = tmp / "experiments"
    for name in names:
        data = _yaml(name)
        quick = data["reproduction"]["quick"]
        quick["episodes"] = episodes
        quick.setdefault("only", {})
        quick["only"]["algorithms"] = [a for a in data["train"]["algorithms"] if a in algorithms]
        quick["only"]["training_presets"] = list(presets)
        data["evaluate"]["episodes"]["quick"] = eval_episodes
        _write(d, name, data)
    return d


# ---- experiment files --------------------------------------------------------------------------------
def test_the_packaged_experiments_load_and_cover_section_4():
    exps = load_experiments()
    assert [e.experiment for e in exps] == NAMES  # report order (the order field)
    assert {e.paper_item for e in exps} == {"Fig. 6", "Fig. 7", "Fig. 8", "Fig. 9", "Fig. 10", "Fig. 11",
                                            "Table 5", "Table 6", "Fig. 12"}
    for e in exps:
        assert set(e.reproduction) == {"quick", "full"}
        assert e.train.training_presets == ("paper", "default")  # every experiment runs for both presets


def test_paper_values_are_data_in_the_yaml():
    t5 = load_experiment(EXPERIMENTS_DIR / "table5.yaml")
    tbh128 = next(v for v in t5.paper.values if v.algorithm == "tbh-ddpg" and v.variant == "h128")
    assert (tbh128.reward, tbh128.converged, tbh128.saved_size, tbh128.actor_flops) == (
        1009.91, (1100, 1400), 15_506_968, 1_201_920)
    t6 = load_experiment(EXPERIMENTS_DIR / "table6.yaml")
    assert {v.variant: v.reward for v in t6.paper.values}["noise-low"] == 900.67
    # the learning.cost copy of Table 5 agrees with the YAML (the report reads the YAML)
    from hdrl_planner.learning.cost import PAPER_TABLE5

    for v in t5.paper.values:
        h = int(t5.variant(v.variant).x)
        reward, conv, saved, flops = PAPER_TABLE5[(v.algorithm, h)]
        assert (v.reward, f"{v.converged[0]}-{v.converged[1]}", v.saved_size, v.actor_flops) == (reward, conv, saved, flops)


def test_an_unknown_key_is_an_error_naming_the_file_and_the_field(tmp_path):
    data = _yaml("fig6")
    data["train"]["algoritms"] = data["train"].pop("algorithms")
    path = _write(tmp_path, "fig6", data)
    with pytest.raises(ConfigError) as exc:
        load_experiment(path)
    assert f"{path}: train.algoritms: unknown key (allowed here: algorithms," in str(exc.value)


def test_a_wrongly_typed_value_is_an_error_naming_the_file_and_the_field(tmp_path):
    data = _yaml("fig7")
    data["reproduction"]["full"]["seeds"] = "zero"
    data["evaluate"]["trace"] = 3
    data["paper"]["claims"][0]["value"] = "many"
    path = _write(tmp_path, "fig7", data)
    with pytest.raises(ConfigError) as exc:
        load_experiment(path)
    problems = exc.value.problems
    assert f"{path}: reproduction.full.seeds: expected a list, got 'zero'" in problems
    assert f"{path}: evaluate.trace: expected true or false, got 3" in problems
    assert f"{path}: paper.claims[0].value: expected a number, got 'many'" in problems


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["train"]["algorithms"].append("tbh-ppo"), "train.algorithms[4]: unknown algorithm 'tbh-ppo'"),
    (lambda d: d.update(experiment="fig66"), "experiment: 'fig66' must equal the file name (fig6)"),
    (lambda d: d["reproduction"]["quick"].update(only={"variants": ["h99"]}),
     "reproduction.quick.only.variants[0]: 'h99' is not one of train.variants"),
    (lambda d: d["reproduction"].pop("full"), "reproduction.full: missing (every experiment declares quick and full)"),
    (lambda d: d["train"].update(overrides=["channel.bandwidth_hz"]), "train.overrides[0]: --set channel.bandwidth_hz: expected KEY=VALUE"),
    (lambda d: d["reproduction"]["full"].update(episodes={"paper": 10, "fancy": 3}),
     "reproduction.full.episodes.fancy: unknown training preset"),
    (lambda d: d["paper"]["claims"][0].update(check="probably"), "paper.claims[0].check: must be one of"),
])
def test_bad_values_are_refused_with_the_field(tmp_path, edit, message):
    data = _yaml("fig6")
    edit(data)
    path = _write(tmp_path, "fig6", data)
    with pytest.raises(ConfigError) as exc:
        load_experiment(path)
    assert any(p.startswith(f"{path}: ") and message in p for p in exc.value.problems), exc.value.problems


def test_an_experiments_directory_that_is_missing_empty_or_ambiguous_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="no such directory"):
        load_experiments(tmp_path / "nowhere")
    with pytest.raises(ConfigError, match=r"no experiment files \(\*\.yaml\) in it"):
        load_experiments(tmp_path)
    _write(tmp_path, "fig6", _yaml("fig6"))
    (tmp_path / "fig6.yaml").rename(tmp_path / "fig6.yml")  # .yml is read as well
    assert [e.experiment for e in load_experiments(tmp_path)] == ["fig6"]
    _write(tmp_path, "fig6", _yaml("fig6"))
    with pytest.raises(ConfigError, match="fig6.yaml and fig6.yml name the same experiment"):
        load_experiments(tmp_path)


def test_only_names_known_experiments():
    with pytest.raises(ConfigError, match="--only: unknown experiment fig99"):
        load_experiments(only=["fig6", "fig99"])
    assert [e.experiment for e in load_experiments(only=["table5", "fig6"])] == ["fig6", "table5"]


# ---- planning ------------------------------------------------------------------------------------------
def test_trial_counts_computed_by_hand():
    exps = load_experiments()
    full = {k: len(v) for k, v in make_plan(exps, "full").by_experiment.items()}
    quick = {k: len(v) for k, v in make_plan(exps, "quick").by_experiment.items()}
    # full: algorithms x seeds x scenarios x variants x training presets (paper, default)
    assert full["fig6"] == 4 * 5 * 2 == 40  # 4 algorithms x 5 seeds x 2 presets
    assert full["fig7"] == 4 * 1 * 2 == 8  # seed 0 of each algorithm
    assert full["fig8"] == 4 * 5 * 2 == 40  # the Fig. 6 models, evaluated at 5 growth values
    assert full["fig9"] == 4 * 3 * 2 == 24  # 4 algorithms x 3 scenarios x 2 presets, seed 0
    assert full["fig10"] == 1 * 2 * 2 == 4  # TBH-DDPG x scenarios 2, 3 x 2 presets
    assert full["fig11"] == 4 * 5 * 2 == 40  # 4 algorithms x 5 node counts x 2 presets
    assert full["table5"] == 2 * 4 * 5 * 2 == 80  # 2 algorithms x 4 hidden sizes x 5 seeds x 2 presets
    assert full["table6"] == 7 * 5 * 2 == 70  # 7 rows x 5 seeds x 2 presets
    assert full["fig12"] == 7 * 2 == 14  # 7 conditions x 2 presets
    # quick: 1 seed; Fig. 11 3 node counts, Table 5 3 hidden sizes, Fig. 12 3 conditions
    assert quick == {"fig6": 8, "fig7": 8, "fig8": 8, "fig9": 24, "fig10": 4, "fig11": 4 * 3 * 2,
                     "table5": 2 * 3 * 2, "table6": 7 * 2, "fig12": 3 * 2}
    # distinct trainings: Fig. 6's 40; Fig. 9 adds scenarios 2, 3 (4 x 2 x 2 = 16); Fig. 11 adds 4 node
    # counts (4 x 4 x 2 = 32); Table 5 adds 3 sizes (2 x 3 x 5 x 2 = 60); Table 6 6 rows (6 x 5 x 2 = 60);
    # Fig. 12 its 14 (B = 0.35 MHz); Figs. 7, 8, 10 add none
    assert len(make_plan(exps, "full").trials) == 40 + 16 + 32 + 60 + 60 + 14 == 222
    assert len(make_plan(exps, "quick").trials) == 8 + 16 + 16 + 8 + 12 + 6 == 66


def test_experiments_share_the_trainings_they_have_in_common():
    exps = load_experiments()
    for preset in ("quick", "full"):
        p = make_plan(exps, preset)
        fig6 = set(p.by_experiment["fig6"])
        assert set(p.by_experiment["fig7"]) <= fig6 and set(p.by_experiment["fig8"]) <= fig6
        assert set(p.by_experiment["fig10"]) <= set(p.by_experiment["fig9"])
        seed0 = {t for t in fig6 if "-seed0-" in t}
        assert {t for t in p.by_experiment["fig9"] if "-s1-" in t} == seed0
        assert {t for t in p.by_experiment["fig11"] if "-s1-" in t} == seed0  # 7 nodes = scenario 1
        h128 = [t for t in p.by_experiment["table5"] if t in fig6]
        assert len(h128) == (2 * 5 * 2 if preset == "full" else 2 * 2)
        assert sum(t in fig6 for t in p.by_experiment["table6"]) == (5 * 2 if preset == "full" else 2)


def test_trial_ids_are_readable_stable_and_unique():
    base = TrainSpec("paper", "tbh-ddpg", "1", 0, (), 0, 2500)
    assert base.trial_id == "paper-tbh-ddpg-s1-seed0-e2500"
    h = TrainSpec("paper", "tbh-ddpg", "1", 0, ("agent.hidden_size=256",), 3, 2500)
    assert h.trial_id.startswith("paper-tbh-ddpg-s1-hidden_size256-seed3-e2500-") and len(h.trial_id.split("-")[-1]) == 6
    assert h.trial_id == TrainSpec("paper", "tbh-ddpg", "1", 0, ("agent.hidden_size=256",), 3, 2500).trial_id
    n = TrainSpec("default", "tdma-ddpg", "1", 9, (), 0, 60)
    assert n.trial_id == "default-tdma-ddpg-s1n9-seed0-e60"
    assert n.scenario_ref().endswith("reproduce/scenarios/s1-nodes9.yaml")
    ids = list(make_plan(load_experiments(), "full").trials)
    assert len(ids) == len(set(ids))


def test_node_sets_are_the_generator_output_and_nested():
    from hdrl_interfaces.scenario import load_scenario
    from hdrl_planner.layouts import builtin_scenario_dict, node_count_scenario_dict

    exps = load_experiments()
    sets = planmod.planned_node_sets(exps)
    assert sets == [("1", 3), ("1", 5), ("1", 9), ("1", 11)]
    for scenario, nodes in sets:  # the committed files are exactly what the generator writes
        assert planmod.node_set_path(scenario, nodes).read_text() == planmod.node_set_text(scenario, nodes)
        assert load_scenario(str(planmod.node_set_path(scenario, nodes))).num_nodes == nodes
    base = builtin_scenario_dict("1")
    big = node_count_scenario_dict(base, 11, 11)["iot_nodes"]
    assert node_count_scenario_dict(base, 9, 11)["iot_nodes"] == big[:9]
    assert node_count_scenario_dict(base, 3, 11)["iot_nodes"] == base["iot_nodes"][:3]
    assert node_count_scenario_dict(base, 7, 11)["iot_nodes"] == base["iot_nodes"]
    cells = [tuple(n["cell"]) for n in big]
    assert len(set(cells)) == 11 and not set(cells) & {tuple(j["cell"]) for j in base["jammers"]}


# ---- status, skip and resume -----------------------------------------------------------------------------
def _main(argv) -> tuple[int, str]:
    from hdrl_planner.cli import main

    buf = io.StringIO()
    with redirect_stdout(buf):
        rc = main(argv)
    return rc, buf.getvalue()


def _totals(counts: dict) -> dict:
    """A status entry without its per-training-preset breakdown."""
    return {k: v for k, v in counts.items() if k != "by_training_preset"}


def test_status_json_shape(tmp_path):
    rc, out = _main(["reproduce", "--status", "--json", "--root", str(tmp_path)])
    assert rc == 0
    doc = json.loads(out)
    assert list(doc) == ["experiments", "running"] and list(doc["experiments"]) == NAMES
    assert doc["running"] == []  # the trials running now, with their progress (none here)
    assert all(set(v) == {"planned", "done", "stale", "running", "by_training_preset"} for v in doc["experiments"].values())
    # full by default: 4 algorithms x 5 seeds per training preset
    assert doc["experiments"]["fig6"] == {"planned": 40, "done": 0, "stale": 0, "running": 0, "by_training_preset": {
        "paper": {"planned": 20, "done": 0}, "default": {"planned": 20, "done": 0}}}
    # a committed result counts as done
    tid = make_plan(load_experiments(only=["fig6"]), "full").by_experiment["fig6"][0]
    d = planmod.results_dir(tmp_path, "fig6", tid)
    d.mkdir(parents=True)
    (d / "eval.json").write_text("{}")
    rc, out = _main(["reproduce", "--status", "--json", "--root", str(tmp_path), "--only", "fig6,fig7"])
    assert tid.startswith("paper-")  # the plan lists the paper preset first
    assert json.loads(out) == {"experiments": {
        "fig6": {"planned": 40, "done": 1, "stale": 0, "running": 0,
                 "by_training_preset": {"paper": {"planned": 20, "done": 1}, "default": {"planned": 20, "done": 0}}},
        "fig7": {"planned": 8, "done": 0, "stale": 0, "running": 0,
                 "by_training_preset": {"paper": {"planned": 4, "done": 0}, "default": {"planned": 4, "done": 0}}}},
        "running": []}
    rc, out = _main(["reproduce", "--status", "--root", str(tmp_path), "--only", "fig6"])
    assert out.splitlines() == ["fig6        1 of   40 trials done (full: paper 1 of 20, default 0 of 20)"]
    rc, out = _main(["reproduce", "--status", "--json", "--preset", "quick", "--root", str(tmp_path)])
    assert _totals(json.loads(out)["experiments"]["fig12"]) == {"planned": 6, "done": 0, "stale": 0, "running": 0}


def test_a_done_trial_is_not_rerun_and_a_shared_one_only_evaluates(tmp_path):
    exps = load_experiments(tiny_experiments(tmp_path, names=("fig6", "fig7")))
    plan = make_plan(exps, "quick")
    work = missing_work(plan, tmp_path)
    assert [w["trial_id"] for w in work] == ["default-tbh-ddpg-s1-seed0-e2"]
    assert [e["experiment"] for e in work[0]["evals"]] == ["fig6", "fig7"]  # one training, two evaluations
    runs = tmp_path / "runs"
    out = trial.run_trial(work[0], tmp_path, runs, report=None)
    assert out["training"] == "trained"
    assert {k: _totals(v) for k, v in status(plan, tmp_path)["experiments"].items()} == {
        "fig6": {"planned": 1, "done": 1, "stale": 0, "running": 0}, "fig7": {"planned": 1, "done": 1, "stale": 0, "running": 0}}
    assert missing_work(plan, tmp_path) == []  # nothing left: a second --run does nothing
    fig7 = planmod.results_dir(tmp_path, "fig7", "default-tbh-ddpg-s1-seed0-e2")
    assert (fig7 / "actors.pt").is_file() and not (fig7 / "metrics.csv").exists()  # fig7 keeps actors, no curve
    doc = json.loads((fig7 / "eval.json").read_text())
    from hdrl_interfaces.scenario import load_scenario

    assert doc["trace"]["cells"][0] == list(load_scenario("1").start_cell) and doc["trace"]["block"] == 12
    assert {"learned", "greedy", "oracle", "ceiling"} <= set(doc["settings"][0])
    fig6 = planmod.results_dir(tmp_path, "fig6", "default-tbh-ddpg-s1-seed0-e2")
    with (fig6 / "metrics.csv").open() as f:
        assert [r["episode"] for r in csv.DictReader(f)] == ["0", "1"]
    # fig7's result is removed: the next run only evaluates (the training in runs/ is finished)
    (fig7 / "eval.json").unlink()
    work = missing_work(plan, tmp_path)
    assert [e["experiment"] for e in work[0]["evals"]] == ["fig7"]
    mtime = (runs / work[0]["trial_id"] / "actors.pt").stat().st_mtime_ns
    assert trial.run_trial(work[0], tmp_path, runs, report=None)["training"] == "finished before"
    assert (runs / work[0]["trial_id"] / "actors.pt").stat().st_mtime_ns == mtime


def test_a_trial_another_sweep_finished_after_this_one_planned_it_is_skipped(tmp_path, monkeypatch, capsys):
    # two sweeps on one checkout plan the same trial; the first trains it and writes both results,
    # the second takes the lock afterwards with its stale work item: it must neither evaluate nor
    # commit again.  With one of the two results removed, only that experiment is evaluated.
    from hdrl_planner.reproduce import commit, sweep

    plan = make_plan(load_experiments(tiny_experiments(tmp_path, names=("fig6", "fig7"))), "quick")
    planned = missing_work(plan, tmp_path)  # the second sweep's plan, made before the first finished
    runs = tmp_path / "runs"
    assert trial.run_trial(planned[0], tmp_path, runs, report=None)["training"] == "trained"
    fig6 = planmod.results_dir(tmp_path, "fig6", planned[0]["trial_id"]) / "eval.json"
    fig7 = planmod.results_dir(tmp_path, "fig7", planned[0]["trial_id"]) / "eval.json"
    before = (fig6.read_bytes(), fig7.read_bytes())

    committed = []
    monkeypatch.setattr(commit, "commit_trial", lambda root, item: committed.append(item["trial_id"]))
    assert sweep.run_serial(planned, tmp_path, runs, report=None, commit=True) == 0
    assert f"trial {planned[0]['trial_id']}: done by another process; skipped" in capsys.readouterr().err
    assert committed == [] and (fig6.read_bytes(), fig7.read_bytes()) == before

    fig7.unlink()  # now only fig7 is missing: the stale item (both experiments) evaluates fig7 alone
    seen = []
    out = trial.run_trial(planned[0], tmp_path, runs, report=seen.append)
    assert out["training"] == "finished before" and [Path(w).parent.name for w in out["written"]] == [
        planned[0]["trial_id"]] * 2  # fig7's actors.pt and eval.json
    assert all(Path(w).parts[-3] == "fig7" for w in out["written"]) and fig6.read_bytes() == before[0]
    assert {m["phase"].split()[1] for m in seen if m["phase"].startswith("eval")} == {"fig7"}


def test_an_experiment_on_a_user_s_scenario_file_trains_evaluates_and_reports(tmp_path):
    # a user's experiment: Fig. 9's collisions on their own layout, in a folder beside the experiment
    # files (every *.yaml of the experiments folder itself is an experiment)
    import hashlib

    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario
    from hdrl_planner.bounds import reward_ceiling
    from hdrl_planner.learning.presets import preset_overrides

    d = tiny_experiments(tmp_path, names=("fig9",), eval_episodes=1)
    layout = d / "layouts" / "my_field.yaml"
    layout.parent.mkdir()
    shutil.copy(ROOT / "tests" / "data" / "layouts" / "hand_a.yaml", layout)
    data = yaml.safe_load((d / "fig9.yaml").read_text())
    data["train"]["scenarios"] = ["layouts/my_field.yaml"]
    _write(d, "fig9", data)
    exps = load_experiments(d)
    assert exps[0].train.scenarios == (str(layout.resolve()),)  # resolved against the experiment file
    plan = make_plan(exps, "quick")
    # the id names the file by its stem and its content's hash: the same on every machine
    tag = "my_field." + hashlib.sha256(layout.read_bytes()).hexdigest()[:6]
    assert list(plan.trials) == [f"default-tbh-ddpg-s{tag}-seed0-e2"]
    work = missing_work(plan, tmp_path)
    assert trial.run_trial(work[0], tmp_path, tmp_path / "runs", report=None)["training"] == "trained"
    doc = json.loads((planmod.results_dir(tmp_path, "fig9", work[0]["trial_id"]) / "eval.json").read_text())
    sc = load_scenario(str(layout))
    assert doc["settings"][0]["learned"]["scenario"] == sc.name == "hand-a"  # flown on the user's layout
    ceiling = reward_ceiling(sc, load_config(None, preset_overrides("default")), sc.start_cell).reward
    assert doc["settings"][0]["ceiling"] == pytest.approx(ceiling)
    md = report.write_report(tmp_path, exps)[0].read_text()
    assert "| default | TBH-DDPG | my_field | as trained | 1 |" in md  # named by its stem
    assert "on scenario my_field;" in md
    # a changed file is another scenario: a new trial, the old result is not reused
    layout.write_text(layout.read_text().replace("data_mb: 10}", "data_mb: 11}", 1))
    planmod.scenario_tag.cache_clear()
    changed = list(make_plan(load_experiments(d), "quick").trials)
    assert len(changed) == 1 and changed != list(plan.trials) and changed[0].startswith("default-tbh-ddpg-smy_field.")


def test_an_experiment_on_a_user_s_folder_trains_on_its_layouts_and_evaluates_on_all_of_them(tmp_path):
    # a user's experiment over a folder of layouts: each training episode flies one of its files
    # (hdrl train --scenario FOLDER), and the evaluation flies every file with the same seeds, pooled
    import hashlib

    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario
    from hdrl_planner.bounds import reward_ceiling
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.learning.presets import preset_overrides

    d = tiny_experiments(tmp_path, names=("fig9",), eval_episodes=1)
    folder = d / "layouts" / "mine"
    folder.mkdir(parents=True)
    for name in ("hand_a.yaml", "hand_b.yaml"):
        shutil.copy(ROOT / "tests" / "data" / "layouts" / name, folder / name)
    data = yaml.safe_load((d / "fig9.yaml").read_text())
    data["train"]["scenarios"] = ["layouts/mine"]
    _write(d, "fig9", data)
    exps = load_experiments(d)
    plan = make_plan(exps, "quick")
    digest = hashlib.sha256()  # the files' names and contents, in name order
    for name in ("hand_a.yaml", "hand_b.yaml"):
        digest.update(name.encode() + b"\0" + (folder / name).read_bytes() + b"\0")
    assert list(plan.trials) == [f"default-tbh-ddpg-smine.{digest.hexdigest()[:6]}-seed0-e2"]
    work = missing_work(plan, tmp_path)
    assert trial.run_trial(work[0], tmp_path, tmp_path / "runs", report=None)["training"] == "trained"
    run = tmp_path / "runs" / work[0]["trial_id"]
    assert sorted(p.name for p in (run / "layouts").iterdir()) == ["hand_a.yaml", "hand_b.yaml"]
    doc = json.loads((planmod.results_dir(tmp_path, "fig9", work[0]["trial_id"]) / "eval.json").read_text())
    got = doc["settings"][0]
    cfg = load_config(None, preset_overrides("default"))
    layouts = [load_scenario(str(folder / n), cfg) for n in ("hand_a.yaml", "hand_b.yaml")]
    assert got["learned"]["scenario"] == "hand-a, hand-b" and got["learned"]["episodes"] == 2
    # the pooled episodes are each layout's own evaluation, one after the other
    policy = LearnedPolicy.load(run / "actors.pt", cfg.agent)
    alone = [evaluate_policy(policy, sc, cfg, 1, doc["eval_seed"])["per_episode_reward"][0] for sc in layouts]
    assert got["learned"]["per_episode_reward"] == pytest.approx(alone, abs=1e-4)  # eval.json rounds to 4 decimals
    assert got["ceiling"] == pytest.approx(np.mean([reward_ceiling(sc, cfg, sc.start_cell).reward for sc in layouts]))
    md = report.write_report(tmp_path, exps)[0].read_text()
    assert "| default | TBH-DDPG | mine | as trained | 1 |" in md
    data["train"]["backend"] = "ros"  # the ROS nodes hold one scenario
    path = _write(d, "fig9", data)
    with pytest.raises(ConfigError, match=r"train.scenarios\[0\]: the folder 'layouts/mine' trains on one of its "
                                          r"layouts every episode; .* needs train.backend: direct"):
        load_experiment(path)


def test_a_folder_of_several_node_counts_needs_actors_that_pool_the_nodes(tmp_path):
    d = tiny_experiments(tmp_path, names=("fig9",))
    folder = d / "layouts" / "mixed"
    folder.mkdir(parents=True)
    shutil.copy(ROOT / "tests" / "data" / "layouts" / "hand_a.yaml", folder / "seven.yaml")
    five = yaml.safe_load((ROOT / "tests" / "data" / "layouts" / "hand_b.yaml").read_text())
    five["iot_nodes"] = five["iot_nodes"][:5]
    (folder / "five.yaml").write_text(yaml.safe_dump(five))
    data = yaml.safe_load((d / "fig9.yaml").read_text())
    data["train"]["scenarios"] = ["layouts/mixed"]
    data["train"]["algorithms"] = ["tbh-ddpg"]
    data["train"]["training_presets"] = ["default"]
    for rp in data["reproduction"].values():
        rp.pop("only", None)
    data["paper"] = {}  # its values and claims name the other algorithms
    path = _write(d, "fig9", data)
    with pytest.raises(ConfigError) as exc:
        load_experiment(path)
    assert [p for p in exc.value.problems if "mixed has layouts of 5, 7 nodes, and tbh-ddpg with the default preset "
            "has actors that depend on the node count" in p], exc.value.problems
    data["train"]["overrides"] = ["agent.upper_actor=per_option_land_pooled"]  # the preset's split is per node
    assert load_experiment(_write(d, "fig9", data)).train.scenarios == (str(folder.resolve()),)


def test_a_scenario_file_is_checked_under_the_experiment_s_own_configuration(tmp_path):
    # a node holding 70 Mb exceeds the default D_max of 65 Mb: refused, unless the experiment's
    # train.overrides raise D_max (then every trial trains with that configuration)
    d = tiny_experiments(tmp_path, names=("fig9",))
    layout = yaml.safe_load((ROOT / "tests" / "data" / "layouts" / "hand_a.yaml").read_text())
    layout["iot_nodes"][0]["data_mb"] = 70
    (d / "layouts").mkdir()
    (d / "layouts" / "big.yaml").write_text(yaml.safe_dump(layout))
    data = yaml.safe_load((d / "fig9.yaml").read_text())
    data["train"]["scenarios"] = ["layouts/big.yaml"]
    path = _write(d, "fig9", data)
    with pytest.raises(ConfigError) as exc:
        load_experiment(path)
    assert any("big.yaml: iot_nodes[0].data_mb" in p and "65" in p for p in exc.value.problems), exc.value.problems
    data["train"]["overrides"] = ["field.storage_mb=80"]
    path = _write(d, "fig9", data)
    assert load_experiment(path).train.overrides == ("field.storage_mb=80",)
    # ... and the trial trains and is evaluated under it (the layout is read with that configuration)
    work = missing_work(make_plan(load_experiments(d), "quick"), tmp_path)
    assert trial.run_trial(work[0], tmp_path, tmp_path / "runs", report=None)["training"] == "trained"
    doc = json.loads((planmod.results_dir(tmp_path, "fig9", work[0]["trial_id"]) / "eval.json").read_text())
    assert doc["settings"][0]["learned"]["episodes"] == 1


@pytest.mark.parametrize("scenario, message", [
    ("layouts/missing.yaml", "no such scenario file"),
    ("four", "must be one of 1, 2, 3, a scenario file (.yaml) or a folder of them, got 'four'"),
    ("layouts/bad.yaml", "bad.yaml: map: "),
])
def test_a_bad_scenario_in_an_experiment_is_refused_naming_both_files(tmp_path, scenario, message):
    d = tiny_experiments(tmp_path, names=("fig9",))
    (d / "layouts").mkdir()
    (d / "layouts" / "bad.yaml").write_text(yaml.safe_dump({"name": "bad", "map": ["." * 16] * 3,
                                                            "iot_nodes": [], "jammers": []}))
    data = yaml.safe_load((d / "fig9.yaml").read_text())
    data["train"]["scenarios"] = [scenario]
    path = _write(d, "fig9", data)
    with pytest.raises(ConfigError) as exc:
        load_experiment(path)
    assert any(p.startswith(f"{path}: train.scenarios[0]: ") and message in p for p in exc.value.problems), exc.value.problems


def _one_trained_fig6_trial(tmp_path):
    """A tiny quick fig6 plan with its one trial trained: (plan, runs dir, trial id, today's default
    preset hash, the trial's fig6 results dir)."""
    exps = load_experiments(tiny_experiments(tmp_path, names=("fig6",)))
    plan = make_plan(exps, "quick")
    work = missing_work(plan, tmp_path)[0]
    runs = tmp_path / "runs"
    assert trial.run_trial(work, tmp_path, runs, report=None)["training"] == "trained"
    tid = work["trial_id"]
    return plan, runs, tid, planmod.preset_sha256("default"), planmod.results_dir(tmp_path, "fig6", tid)


def test_a_result_of_an_earlier_preset_version_is_stale_and_trained_again(tmp_path):
    # a finished trial whose eval.json and run directory record another hash of the default preset
    # (as after the preset changed): not done, listed again, and --run trains it afresh instead of
    # reusing the run or restoring the committed actors
    plan, runs, tid, current, res = _one_trained_fig6_trial(tmp_path)
    assert (runs / tid / trial.PRESET_FILE).read_text().strip() == current
    doc = json.loads((res / "eval.json").read_text())
    (res / "eval.json").write_text(json.dumps(dict(doc, preset_sha256="0" * 64)))
    (runs / tid / trial.PRESET_FILE).write_text("0" * 64 + "\n")
    assert _totals(status(plan, tmp_path)["experiments"]["fig6"]) == {"planned": 1, "done": 0, "stale": 1, "running": 0}
    again = missing_work(plan, tmp_path)
    assert [w["trial_id"] for w in again] == [tid]
    # the committed actors of the old version are not restored for it (they are for the old hash)
    (res / "actors.pt").write_bytes((runs / tid / "actors.pt").read_bytes())
    assert not trial.restore_committed(tmp_path, tid, tmp_path / "fresh", 2, preset_sha=current)
    assert trial.restore_committed(tmp_path, tid, tmp_path / "fresh", 2, preset_sha="0" * 64)
    out = trial.run_trial(again[0], tmp_path, runs, report=None)
    assert out["training"] == "trained"  # not "finished before": the old run was set aside
    assert (runs / f"{tid}.stale-00000000" / "actors.pt").is_file()
    assert json.loads((res / "eval.json").read_text())["preset_sha256"] == current
    assert _totals(status(plan, tmp_path)["experiments"]["fig6"]) == {"planned": 1, "done": 1, "stale": 0, "running": 0}


def test_a_run_restored_from_a_stale_result_is_trained_again(tmp_path):
    # fig7 evaluates fig6's trial from the committed results: restore_committed copies its actors into
    # runs/ and now records the preset hash those results were trained by.  When the preset changes
    # later, that run must be set aside and trained again, not passed off as "finished before" and
    # evaluated under the new hash (seen 2026-12-23: runs restored before the hash was recorded).
    plan, runs, tid, current, res = _one_trained_fig6_trial(tmp_path)
    (res / "actors.pt").write_bytes((runs / tid / "actors.pt").read_bytes())
    restored = tmp_path / "restored" / tid
    assert trial.restore_committed(tmp_path, tid, restored, 2, preset_sha=current)
    assert (restored / trial.PRESET_FILE).read_text().strip() == current
    assert trial.set_aside_stale(restored, current) is None  # trained by today's preset: kept
    # a restore made before the hash was recorded, of results an older preset trained
    (restored / trial.PRESET_FILE).unlink()
    doc = json.loads((res / "eval.json").read_text())
    (res / "eval.json").write_text(json.dumps(dict(doc, preset_sha256="0" * 64)))
    moved = trial.set_aside_stale(restored, current)
    assert moved == restored.with_name(f"{tid}.stale-00000000") and (moved / "actors.pt").is_file()
    assert not restored.exists()
    # with the run in runs/ restored that way, --run trains the trial instead of only evaluating it
    shutil.rmtree(runs / tid)
    moved.rename(runs / tid)
    again = missing_work(plan, tmp_path)
    assert [w["trial_id"] for w in again] == [tid]
    assert trial.run_trial(again[0], tmp_path, runs, report=None)["training"] == "trained"
    assert json.loads((res / "eval.json").read_text())["preset_sha256"] == current


def test_a_corrupt_committed_eval_json_stops_every_reader_with_its_name(tmp_path):
    # a hand edit or a merge conflict in docs/results: the report, the status and a restore all stop
    # with the file's name and what to do (UsageError: the CLI prints it without a traceback), and
    # restore_committed writes nothing
    from hdrl_interfaces.inputs import UsageError

    plan, runs, tid, current, res = _one_trained_fig6_trial(tmp_path)
    (res / "actors.pt").write_bytes((runs / tid / "actors.pt").read_bytes())
    exps = load_experiments(tmp_path / "experiments")
    for text, problem in (("<<<<<<< HEAD\n{}", "not valid JSON"), ("[1, 2]", "expected a JSON object, got list")):
        (res / "eval.json").write_text(text)
        with pytest.raises(UsageError, match=f"{res / 'eval.json'}: {problem}.*delete its folder"):
            report.write_report(tmp_path, exps)
        with pytest.raises(UsageError, match="eval.json"):
            status(plan, tmp_path)
        with pytest.raises(UsageError, match="eval.json"):
            trial.restore_committed(tmp_path, tid, tmp_path / "fresh", 2, preset_sha=current)
        assert not (tmp_path / "fresh").exists()


def test_a_truncated_or_edited_training_curve_stops_the_report_with_its_name(tmp_path):
    # a metrics.csv cut short would give a wrong final average and convergence episode silently
    from hdrl_interfaces.inputs import UsageError

    plan, runs, tid, current, res = _one_trained_fig6_trial(tmp_path)
    exps = load_experiments(tmp_path / "experiments")
    episodes = plan.trials[tid].spec.episodes
    lines = (res / "metrics.csv").read_text().splitlines()
    assert len(lines) == episodes + 1  # the header and one row per episode
    report.write_report(tmp_path, exps)  # as committed: fine
    (res / "metrics.csv").write_text("\n".join(lines[:-1]) + "\n")
    with pytest.raises(UsageError, match=f"metrics.csv: {episodes - 1} episodes, the trial trains {episodes}; "
                                         "fix it, or delete its folder"):
        report.write_report(tmp_path, exps)
    header = lines[0].split(",")
    row = lines[1].split(",")
    row[header.index("reward")] = "abc"
    (res / "metrics.csv").write_text("\n".join([lines[0], ",".join(row), *lines[2:]]) + "\n")
    with pytest.raises(UsageError, match="metrics.csv: line 2: reward 'abc' is not a number"):
        report.write_report(tmp_path, exps)


def test_a_progress_line_leaves_out_the_values_that_do_not_apply(capsys):
    base = {"trial_id": "t", "phase": "eval fig6 oracle", "episode": 3, "episodes": 6, "reward": 1082.1,
            "ep_per_min": 60.0, "eta_min": 0.05}
    trial.print_progress({**base, "avg100": float("nan")})
    trial.print_progress({**base, "phase": "train", "avg100": 1000.0})
    err = capsys.readouterr().err.splitlines()
    assert err == ["[t] eval fig6 oracle episode 3/6  reward   1082.10    60.0 ep/min  ETA 0.1 min",
                   "[t] train episode 3/6  reward   1082.10  avg100   1000.00    60.0 ep/min  ETA 0.1 min"]


def test_trials_on_ray_share_reference_results_through_the_sweep_s_store(monkeypatch):
    # two Ray trials each have their own ReferenceResults over one ReferenceStore (a Ray actor in
    # run_ray, the plain object here): the second trial finds the first's oracle result and does
    # not evaluate it; a result the store already holds is not replaced
    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario

    monkeypatch.setattr(trial, "REPORT_EVERY_S", 0.0)  # every episode reported
    cfg = load_config()
    scenario = load_scenario("1", cfg)
    store = trial.ReferenceStore()
    seen = []

    def progress():
        return trial._EvalProgress(2, seen.append, "t", "fig6")

    first = trial.ReferenceResults(store).evaluate("greedy", scenario, cfg, 2, 0, progress())
    second = trial.ReferenceResults(store).evaluate("greedy", scenario, cfg, 2, 0, progress())
    assert second == first
    # the first trial evaluates its 2 episodes; the second takes both at once from the store
    assert [m["phase"] for m in seen] == ["eval fig6 greedy", "eval fig6 greedy",
                                         "eval fig6 greedy (shared with an earlier trial)"]
    (key,) = store._results
    store.put(key, {"reward": {"mean": -1.0}})
    assert store.get(key) == first


def test_trials_of_one_serial_run_share_their_reference_results(tmp_path, monkeypatch):
    # TBH-DDPG and TBJN-DDPG of one preset train and evaluate on the same scenario, configuration
    # and seeds, so the second trial's greedy and oracle results are the first's, not evaluated again
    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.policies import make_policy
    from hdrl_planner.reproduce import sweep

    monkeypatch.setattr(trial, "REPORT_EVERY_S", 0.0)
    exps = load_experiments(tiny_experiments(tmp_path, names=("fig6",), eval_episodes=2,
                                             algorithms=("tbh-ddpg", "tbjn-ddpg")))
    work = missing_work(make_plan(exps, "quick"), tmp_path)
    assert [w["train"]["algo"] for w in work] == ["tbh-ddpg", "tbjn-ddpg"]
    seen: list[dict] = []
    assert sweep.run_serial(work, tmp_path, tmp_path / "runs", report=seen.append) == 0
    evals = [(m["trial_id"], m["phase"], m["episode"]) for m in seen if m["phase"].startswith("eval")]
    first, second = (w["trial_id"] for w in work)
    # 1 setting x 2 episodes x (learned + greedy + oracle) = 6 episodes a trial, each reported
    assert evals == [(first, "eval fig6 learned", 1), (first, "eval fig6 learned", 2),
                     (first, "eval fig6 greedy", 3), (first, "eval fig6 greedy", 4),
                     (first, "eval fig6 oracle", 5), (first, "eval fig6 oracle", 6),
                     (second, "eval fig6 learned", 1), (second, "eval fig6 learned", 2),
                     (second, "eval fig6 greedy (shared with an earlier trial)", 4),
                     (second, "eval fig6 oracle (shared with an earlier trial)", 6)]
    docs = [planmod.read_eval_json(tmp_path / planmod.RESULTS_SUBDIR / "fig6" / tid / "eval.json") for tid in (first, second)]
    # a shared reference's progress line shows the shared result's mean reward, not NaN
    shared = next(m for m in seen if m["phase"] == "eval fig6 oracle (shared with an earlier trial)")
    assert shared["reward"] == pytest.approx(docs[0]["settings"][0]["oracle"]["reward"]["mean"], abs=1e-3)
    spec = TrainSpec(**{**work[0]["train"], "overrides": tuple(work[0]["train"]["overrides"])})
    cfg = load_config(None, spec.config_overrides())
    for name in ("greedy", "oracle"):
        # the shared result is the one a fresh evaluation gives (JSON-rounded as the file is)
        fresh = json.loads(trial.dumps(evaluate_policy(make_policy(name), load_scenario("1", cfg), cfg, 2,
                                                       docs[0]["eval_seed"])))
        assert docs[0]["settings"][0][name] == docs[1]["settings"][0][name] == fresh
    # one trial evaluated for two experiments (Table 5 and 6 of one model) shares them without a
    # caller's ReferenceResults too (the Ray path): here a copy of fig6's evaluation as "fig6b"
    item = {**work[0], "evals": [work[0]["evals"][0], {**work[0]["evals"][0], "experiment": "fig6b"}]}
    seen.clear()
    trial.run_trial(item, tmp_path / "again", tmp_path / "runs", report=seen.append)  # trained: evaluation only
    assert [m["phase"] for m in seen if m["phase"].startswith("eval fig6b")] == [
        "eval fig6b learned", "eval fig6b learned", "eval fig6b greedy (shared with an earlier trial)",
        "eval fig6b oracle (shared with an earlier trial)"]
    # another configuration (a narrower band) is another result
    refs = trial.ReferenceResults()
    progress = trial._EvalProgress(4, None, "t", "fig6")
    narrow = load_config(None, spec.config_overrides() + ["channel.bandwidth_hz=350000"])
    a = refs.evaluate("greedy", load_scenario("1", cfg), cfg, 2, 0, progress)
    b = refs.evaluate("greedy", load_scenario("1", narrow), narrow, 2, 0, progress)
    assert len(refs) == 2 and a["collected_mb"] != b["collected_mb"]


def test_a_trial_s_progress_takes_its_eta_from_its_class_profile(tmp_path, monkeypatch):
    # what the trial hands eta_min (tested by hand above): its episodes' times by episode, NaN for
    # those before this process (a resume), and the profile its work item carries
    monkeypatch.setattr(trial, "CHECKPOINT_EVERY", 1)
    monkeypatch.setattr(trial, "REPORT_EVERY_S", 0.0)
    work = missing_work(make_plan(load_experiments(tiny_experiments(tmp_path, names=("fig6",), episodes=4)),
                                  "quick"), tmp_path)[0]
    assert work["pace_profile_s"] is None  # nothing of its class done here
    calls = []

    def eta_min(walls, episodes, profile):
        calls.append(([w == w for w in walls], episodes, profile))
        return 7.0

    monkeypatch.setattr(trial, "eta_min", eta_min)

    class Stop(Exception):
        pass

    def stop_at_3(m):
        if m["phase"] == "train" and m["episode"] == 3:
            raise Stop

    with pytest.raises(Stop):
        trial.run_trial(work, tmp_path, tmp_path / "runs", report=stop_at_3)
    calls.clear()
    seen = []
    work = {**work, "pace_profile_s": [0.5, 0.5, 2.0, 2.0]}
    trial.run_trial(work, tmp_path, tmp_path / "runs", report=seen.append)
    assert calls == [([False, False, True], 4, [0.5, 0.5, 2.0, 2.0]),  # resumed after episode 2
                     ([False, False, True, True], 4, [0.5, 0.5, 2.0, 2.0])]
    assert [m["eta_min"] for m in seen if m["phase"] == "train"] == [7.0, 7.0]


def test_an_interrupted_trial_resumes_from_its_checkpoint(tmp_path, monkeypatch):
    monkeypatch.setattr(trial, "CHECKPOINT_EVERY", 1)
    monkeypatch.setattr(trial, "REPORT_EVERY_S", 0.0)
    exps = load_experiments(tiny_experiments(tmp_path, names=("fig6",), episodes=4))
    work = missing_work(make_plan(exps, "quick"), tmp_path)[0]

    class Stop(Exception):
        pass

    def interrupt(m):
        if m["phase"] == "train" and m["episode"] == 3:  # killed during episode 3 (checkpoint after 2)
            raise Stop

    with pytest.raises(Stop):
        trial.run_trial(work, tmp_path, tmp_path / "runs", report=interrupt)
    assert not planmod.is_done(tmp_path, "fig6", work["trial_id"])
    seen = []
    out = trial.run_trial(work, tmp_path, tmp_path / "runs", report=lambda m: seen.append(m))
    assert out["training"] == "resumed"
    assert [m["episode"] for m in seen if m["phase"] == "train"] == [3, 4]  # episodes 1-2 were not redone
    # the evaluation shows progress too, counted over its every episode: 1 setting x 1 episode x
    # (the learned planner + the references)
    refs = list(exps[0].evaluate.references)
    assert refs == ["greedy", "oracle"]
    evals = [m for m in seen if m["phase"].startswith("eval")]
    assert [(m["phase"], m["episode"], m["episodes"]) for m in evals] == [
        ("eval fig6 learned", 1, 3), ("eval fig6 greedy", 2, 3), ("eval fig6 oracle", 3, 3)]
    assert evals[-1]["eta_min"] == 0.0
    resumed = [float(r["reward"]) for r in csv.DictReader(open(tmp_path / "runs" / work["trial_id"] / "metrics.csv"))]
    # the same trial uninterrupted gives the same curve
    other = tmp_path / "other"
    trial.run_trial(work, other, other / "runs", report=None)
    straight = [float(r["reward"]) for r in csv.DictReader(open(other / "runs" / work["trial_id"] / "metrics.csv"))]
    assert resumed == straight and len(straight) == 4


# ---- the report ------------------------------------------------------------------------------------------------
def _fake_eval(spec: TrainSpec, exp, experiment: str, variant: str, reward: float, lost=(1.0,), collisions=0.0,
               trace=False) -> dict:
    def stats(v):
        return {"mean": v, "std": 1.0, "median": v, "min": v - 1, "max": v + 1}

    settings = []
    for k, s in enumerate(exp.evaluate.settings):
        block = {"episodes": 3, "reward": stats(reward - 10 * k), "collected_mb": stats(500.0 + k),
                 "lost_mb": stats(lost[k % len(lost)]), "collisions": stats(collisions), "flight_periods": stats(88.0),
                 "landed_rate": 1.0, "crashed_rate": 0.0, "ceiling": 1082.1, "per_episode_reward": [reward] * 3}
        ref = dict(block, reward=stats(1000.0), per_episode_reward=[1000.0] * 3)
        settings.append({"label": s.label, "overrides": list(s.overrides), "x": s.x, "group": s.group,
                         "learned": block, "greedy": ref, "oracle": dict(ref, reward=stats(1080.0)), "ceiling": 1082.1})
    doc = {"trial_id": spec.trial_id, "experiment": experiment, "variant": variant, "settings": settings,
           "actors_bytes": 1000, "dims": {"upper_in": 393, "lower_in": 397}}
    if trace:
        doc["trace"] = {"seed": 1, "reward": reward, "collected_mb": 600.0, "landed": True, "crashed": False,
                        "collisions": 0, "cells": [[7, 0], [7, 1]], "cumulative_collected_mb": [[0.1] * 7, [0.2] * 7],
                        "bandwidth_ratio_block": [[1 / 7] * 7], "block": 12}
    return doc


def _fake_results(root: Path, exps, names, start_reward: float, final_reward: float,
                  preset: str = "quick", training_presets: tuple[str, ...] = ("paper", "default")) -> None:
    plan = make_plan(exps, preset)
    for exp in exps:
        if exp.experiment not in names:
            continue
        for tid in plan.by_experiment[exp.experiment]:
            t = plan.trials[tid]
            if t.spec.training_preset not in training_presets:
                continue
            variant = next(u.variant for u in t.uses if u.experiment == exp.experiment)
            bonus = {"tbh-ddpg": 0.0, "tbjn-ddpg": -50.0, "tbh-sac": -20.0, "tdma-ddpg": -400.0}[t.spec.algo]
            d = planmod.results_dir(root, exp.experiment, tid)
            d.mkdir(parents=True, exist_ok=True)
            doc = _fake_eval(t.spec, exp, exp.experiment, variant, final_reward + bonus,
                             lost=(1.0, 2.0, 3.0) if t.spec.algo == "tdma-ddpg" else (0.5,), trace=exp.evaluate.trace)
            (d / "eval.json").write_text(json.dumps(doc))
            if exp.evaluate.metrics:
                n = t.spec.episodes
                rewards = np.linspace(start_reward, final_reward + bonus, n)
                lines = ["episode,reward,collected_mb,lost_mb,collisions,landed,crashed,flight_periods,expert_driven,wall_s"]
                lines += [f"{e},{r:.3f},500,1,0,1,0,88,0,0.5" for e, r in enumerate(rewards)]
                (d / "metrics.csv").write_text("\n".join(lines) + "\n")


_VERDICT = re.compile(r"\*\*(holds|does not hold|within the noise|no data)\*\*")


def _summary_counts(summary: str) -> dict[str, list[list[str]]]:
    """experiment -> per preset column, the summary's counts expanded to a sorted verdict list."""
    from hdrl_planner.reproduce.summary import FIRST_LOOK, VERDICT_ORDER

    plural = {"hold": "holds", "do not hold": "does not hold"}
    out = {}
    for line in summary.splitlines():
        m = re.match(r"\| \[(\w+)\]\(#[^)]*\) \| [^|]+ \| (.*) \|$", line)
        if not m:
            continue
        cols = []
        for cell in m.group(2).split(" | "):
            cell = cell.removesuffix(f" {FIRST_LOOK}")
            got = []
            for part in ([] if cell == "-" else cell.split(", ")):
                n, word = part.split(" ", 1)
                got += [plural.get(word, word)] * int(n)
            assert all(v in VERDICT_ORDER for v in got), cell
            cols.append(sorted(got))
        out[m.group(1)] = cols
    return out


def _section_verdicts(md: str, exps, name: str) -> list[list[str]]:
    """Per preset column, the sorted verdicts of the experiment's claims table (no table: no data)."""
    exp = next(e for e in exps if e.experiment == name)
    title = f"## {exp.paper_item}: {exp.title}"
    section = md.split(title)[1].split("\n## ")[0]
    table = section.split("The paper's statements against ours")[-1]
    header = next((line for line in table.splitlines() if line.startswith("| the paper says |")), None)
    if header is None:  # not run yet: the claims are listed, without verdicts
        return [["no data"] * len(exp.paper.claims) for _ in exp.train.training_presets]
    presets = [c.strip() for c in header.strip("|").split("|")[1:]]
    cols = {p: [] for p in presets}
    for line in table.splitlines():
        if line.startswith("| ") and not line.startswith("| the paper says") and "**" in line:
            cells = line.strip().strip("|").split(" | ")[1:]
            for p, cell in zip(presets, cells):
                cols[p].append(_VERDICT.search(cell).group(1))
    return [sorted(cols.get(p, ["no data"] * len(exp.paper.claims))) for p in exp.train.training_presets]


def test_the_summary_counts_a_first_look_apart_from_the_full_results(tmp_path):
    """Fig. 12 with full results of the default preset only: the paper preset's column is judged on
    its quick trials, marked so, and left out of the totals; the default column counts as it is."""
    exps_dir = tmp_path / "experiments"
    for name in NAMES:
        data = _yaml(name)
        data["reproduction"]["quick"]["episodes"] = 150
        data["reproduction"]["full"]["episodes"] = 160  # not the quick trials (the trial id holds the episodes)
        _write(exps_dir, name, data)
    exps = load_experiments(exps_dir)
    _fake_results(tmp_path, exps, {"fig12"}, start_reward=-500.0, final_reward=1000.0)
    _fake_results(tmp_path, exps, {"fig12"}, start_reward=-500.0, final_reward=1000.0,
                  preset="full", training_presets=("default",))
    md = report.write_report(tmp_path, exps)[0].read_text()
    summary = md.split("## Summary")[1].split("## Compute")[0]
    row = next(line for line in summary.splitlines() if line.startswith("| [fig12]"))
    paper_cell, default_cell = row.strip().strip("|").split(" | ")[2:]
    assert paper_cell.endswith(" (a first look: `quick`)") and "first look" not in default_cell
    for name, counts in _summary_counts(summary).items():
        assert counts == _section_verdicts(md, exps, name), name
    # the totals: every other experiment has no result (fig6 4 + fig7 2 + fig8 2 + fig9 4 + fig10 1 +
    # fig11 3 + table5 4 + table6 6 = 26 claims with no data); fig12's 4 claims are the paper
    # column's first look and the default column's own verdicts
    totals = next(line for line in summary.splitlines() if line.startswith("| **all**"))
    paper_total, default_total = [c.strip() for c in totals.strip().strip("|").split("|")][2:]
    assert paper_total == "**26 no data; 4 more on a first look (`quick`)**"
    assert default_total.endswith(" 26 no data**") and "first look" not in default_total
    assert "A cell marked (a first look: `quick`)" in summary


def test_verdict_counts_read_as_words():
    from hdrl_planner.reproduce.summary import verdict_counts

    assert verdict_counts(["no data", "holds", "does not hold", "holds"]) == "2 hold, 1 does not hold, 1 no data"
    assert verdict_counts(["within the noise"]) == "1 within the noise"
    assert verdict_counts(["does not hold", "does not hold"]) == "2 do not hold"
    assert verdict_counts([]) == "-"


def test_the_report_regenerates_from_a_fixture_result_set(tmp_path):
    exps_dir = tmp_path / "experiments"
    for name in NAMES:
        data = _yaml(name)
        data["reproduction"]["quick"]["episodes"] = 150
        if name == "fig6":
            data["paper"]["values"][0]["reward"] = 1234.56  # the paper's numbers come from the YAML
        _write(exps_dir, name, data)
    exps = load_experiments(exps_dir)
    _fake_results(tmp_path, exps, {"fig6", "fig7", "fig8", "fig12"}, start_reward=-500.0, final_reward=1000.0)
    out, figures = report.write_report(tmp_path, exps)  # its time is measured in BENCHMARKS.md, not here
    md = out.read_text()
    assert out == tmp_path / "docs" / "REPRODUCTION.md"
    # no text template left unfilled (a string that lost its f prefix printed "{WINDOW}")
    assert re.findall(r"\{[A-Za-z_][A-Za-z_0-9.:]*\}", md) == []
    assert "has not stayed in that band for its last 100 episodes (half the run where that is shorter)" in md
    assert "| [fig9](#fig-9-mean-collisions-over-500-tests-per-scenario-and-algorithm) | Fig. 9 | not run yet (0 of 24 trials) |" in md
    assert "**Not run yet (0 of 24 trials).**" in md  # the quick preset is shown when full has nothing
    assert "1234.56" in md and "1009.91" not in md.split("## Fig. 7")[0]
    # fig6: a linear curve from -500 to R over 150 episodes; the final 100-episode average is the mean
    # of its last 100 points, (-500 + 50 (R + 500) / 149 + R) / 2: 501.68 for TBH-DDPG's R = 1000
    def final(r_end):
        return (-500 + 50 * (r_end + 500) / 149 + r_end) / 2

    assert f"{final(1000):.2f}" == "501.68"
    assert f"| paper | TBH-DDPG | 1 | {final(1000):.1f} |" in md
    assert (f"**holds** (TBH-DDPG {final(1000):.1f}, TBJN-DDPG {final(950):.1f}, TBH-SAC {final(980):.1f}, "
            f"TDMA-DDPG {final(600):.1f})") in md  # TDMA-DDPG lowest
    assert "(TDMA-DDPG: 0.1: 1.0, 0.2: 2.0, 0.3: 3.0, 0.4: 1.0, 0.5: 2.0)" in md  # fig8: not monotone
    # the summary counts exactly the verdicts the sections' claim tables give, per training preset
    summary = md.split("## Summary")[1].split("## Compute")[0]
    for name, counts in _summary_counts(summary).items():
        assert counts == _section_verdicts(md, exps, name), name
    assert "| [fig9](#fig-9-mean-collisions-over-500-tests-per-scenario-and-algorithm) | Fig. 9 | 4 no data | 4 no data |" in summary
    # every result here is a quick one in a report that shows full where it can: each judged cell is
    # marked, and the totals count its verdicts apart (fig6 4 + fig7 2 + fig8 2 + fig12 4 = 12 per preset)
    assert "| Fig. 7 | 2 hold (a first look: `quick`) | 2 hold (a first look: `quick`) |" in summary
    assert summary.count("12 more on a first look (`quick`)**") == 2
    assert "and why (the paper and default preset's numbers from a first look, `quick`):" in summary
    # the reasons quote the rows: TBH-DDPG's fake evaluation reward is 1000.0 (final_reward + 0) and its
    # oracle 1080.0, below the paper's (edited) 1234.56; TBJN-DDPG's 950.0 is above the paper's 846.57
    assert ("TBH-DDPG 1000.0 (100% landed), TBJN-DDPG 950.0 (100% landed), TBH-SAC 980.0 (100% landed) and "
            "TDMA-DDPG 600.0 (100% landed); the paper reports 1234.56 for TBH-DDPG, and the oracle reaches 1080.0") in summary
    assert "converges at episode" not in summary  # the fake curves converge late, not at the experts' end
    # a linear fake curve never settles: its 100-episode average grows by (R + 500) / 149 ~ 10 a
    # episode up to the end, out of the band (5 % of scenario 1's ceiling 1082.1: +-54.1) within 6
    # episodes; the quick runs have 150 episodes, so the rule asks for their last min(100, 150 // 2)
    # = 75 inside
    assert ("4 of its 4 Fig. 6 runs have not converged by their last episode (150): their 100-episode average "
            "was still outside the band (5% of the ceiling) around its final value within their last 75 "
            "episodes") in summary
    # the paper preset's settings the default preset changes, read from both presets (Table 4:
    # learning_starts 30000 transitions, one per flight period, at most ceil(90 / 1) = 90 periods an
    # episode: ceil(30000 / 90) = 334 episodes; noise 3 and 1; lower tau 1e-5)
    assert ("the upper level does not update before its buffer holds 30000 transitions (334 or more episodes); "
            "the option scores explore with N(0, 3^2) noise and the band scores with N(0, 1^2); the upper critic "
            "reads the raw option scores") in summary and "the lower target network moves with tau = 1e-05." in summary
    # fig8's fake TDMA-DDPG loses (1.0, 2.0, 3.0)[k % 3] Mb at setting k: 2.0 at d_inc = 0.2 (k = 1)
    assert "TDMA-DDPG (600.0) loses 2.0 Mb per episode to the storage cap at the trained growth d_inc = 0.2 Mb" in summary
    names = {f.name for f in figures}
    assert {"fig6.png", "fig7-paper.png", "fig7-default.png", "fig8.png", "fig12.png"} <= names
    assert "fig9.png" not in names
    assert all(f.stat().st_size > 1000 for f in figures)
    # regenerating gives the same document (no timestamps), and a figure whose results are gone is removed
    assert report.write_report(tmp_path, exps)[0].read_text() == md
    # (one regeneration for both checks) results trained by another version of their preset
    # (another recorded hash) are stale: drawn, but counted apart in the status table and the
    # section, with the note saying what that means; and one full result for fig7's default preset:
    # that half shows `full`, the paper half keeps its quick results (both figures drawn), and the
    # full trial's reward is the one in the table
    fig8 = sorted((tmp_path / "docs" / "results" / "reproduce" / "fig8").glob("*/eval.json"))
    assert len(fig8) == 8  # 4 algorithms x 2 training presets x 1 seed (quick)
    for path in fig8[:3]:
        path.write_text(json.dumps(dict(json.loads(path.read_text()), preset_sha256="0" * 64)))
    full = make_plan(exps, "full")
    tid = next(t for t in full.by_experiment["fig7"] if full.trials[t].spec.training_preset == "default"
               and full.trials[t].spec.algo == "tbh-ddpg")
    d = planmod.results_dir(tmp_path, "fig7", tid)
    d.mkdir(parents=True)
    fig7 = next(e for e in exps if e.experiment == "fig7")
    (d / "eval.json").write_text(json.dumps(_fake_eval(full.trials[tid].spec, fig7, "fig7", "", 777.0, trace=True)))
    changed, figures = report.write_report(tmp_path, exps)
    changed_md = changed.read_text()
    assert "| Fig. 8 | 5 of 8 (+3 stale) | not run yet (0 of 40 trials) |" in changed_md
    assert "`quick` 5 of 8 trials done (3 more stale)" in changed_md and "Here: 3 of the 8 results shown." in changed_md
    assert "**Stale results**" not in md
    mixed = changed_md.split("## Fig. 7")[1].split("## Fig. 8")[0]
    assert "Shown: `quick` for the paper preset (no `full` result yet), `full` for the default preset." in mixed
    assert {"fig7-paper.png", "fig7-default.png"} <= {f.name for f in figures}
    assert "| default | TBH-DDPG | 1 | 777.0 |" in mixed and "| paper | TBH-DDPG | 1 |" in mixed
    assert "| default | TBJN-DDPG |" not in mixed  # the default half shows its full results only
    import shutil

    shutil.rmtree(d)

    shutil.rmtree(tmp_path / "docs" / "results" / "reproduce" / "fig12")
    (tmp_path / "docs" / "results" / "reproduce" / "fig12").mkdir()
    (tmp_path / "docs" / "results" / "reproduce" / "fig12" / "fig12.png").write_bytes(b"old")
    _, figures = report.write_report(tmp_path, exps)
    assert "fig12.png" not in {f.name for f in figures}


def test_the_cost_ratio_claims_are_the_paper_s_ratios_worked_by_hand():
    t5 = load_experiment(EXPERIMENTS_DIR / "table5.yaml")
    flops, size = (c for c in t5.paper.claims if c.check == "cost_ratio")
    # Actor multiply-accumulates per flight period at the paper's input sizes (1740 upper, 1744 lower):
    # TBH-DDPG h128: upper 1740*128 + 128*128 + 128*6 = 239,872, lower (4 slots) 4 * (1744*128 + 128*128
    # + 128*7) = 4 * 240,512 = 962,048, total 1,201,920; TBJN-DDPG h1024: 1740*1024 + 1024*1024 + 1024*34
    # = 2,865,152 (6 + 4 * 7 outputs).  1 - 1,201,920 / 2,865,152 = 58.05 %, the paper's statement.
    assert 1 - 1_201_920 / 2_865_152 == pytest.approx(0.5805, abs=5e-5)
    verdict, evidence = report.check_cost_ratio(flops, t5)
    assert verdict == "holds"
    # the one claim dispatcher routes it there, with no rows needed (and without the experiment: no data)
    assert report.check_claim(flops, [], "paper", exp=t5) == (verdict, evidence)
    assert report.check_claim(flops, [], "paper") == ("no data", "")
    assert evidence == ("TBH-DDPG (128) 1,201,920 vs TBJN-DDPG (1024) 2,865,152: 58.05% less, 2.38 times smaller; "
                        "the paper's values: 58.05% less, 2.38 times smaller")
    # checkpoint bytes (16 per parameter: network, target and two Adam moments, float32) against the
    # paper's saved sizes 15,506,968 and 91,856,566 (ratio 5.92)
    verdict, evidence = report.check_cost_ratio(size, t5)
    assert verdict == "holds" and "the paper's values: 83.12% less, 5.92 times smaller" in evidence
    # a paper column that disagreed with ours beyond the tolerance would not hold
    import dataclasses

    doubled = dataclasses.replace(t5, paper=dataclasses.replace(t5.paper, values=tuple(
        dataclasses.replace(v, actor_flops=2 * v.actor_flops) if v.variant == "h1024" else v for v in t5.paper.values)))
    assert report.check_cost_ratio(flops, doubled)[0] == "does not hold"


@pytest.mark.parametrize("claim, message", [
    ({"metric": "final_reward"}, "cost_ratio needs one of actor_flops, checkpoint_bytes"),
    ({"other_variant": "h99"}, "cost_ratio needs algorithm and other"),
])
def test_a_bad_cost_ratio_claim_is_refused(tmp_path, claim, message):
    data = _yaml("table5")
    data["paper"]["claims"].append({"text": "x", "check": "cost_ratio", "metric": "actor_flops",
                                    "algorithm": "tbh-ddpg", "variant": "h128", "other": "tbjn-ddpg",
                                    "other_variant": "h1024", **claim})
    path = _write(tmp_path, "table5", data)
    with pytest.raises(ConfigError) as exc:
        load_experiment(path)
    assert any(message in p for p in exc.value.problems), exc.value.problems


def test_the_packaged_report_command_runs_without_results(tmp_path):
    rc, out = _main(["reproduce", "--root", str(tmp_path)])
    assert rc == 0 and "wrote" in out
    md = (tmp_path / "docs" / "REPRODUCTION.md").read_text()
    for name in NAMES:
        assert f"| [{name}](" in md
    assert md.count("not run yet (0 of") >= 2 * len(NAMES)


def _row(algo, x, value, metric="lost_mb", variant="base", group=""):
    r = report.Row("paper", algo, "1", variant, 0, x, group)
    r.metric = lambda name, v=value: v if name == metric else None  # type: ignore[method-assign]
    return r


def test_the_collision_figure_draws_zero_and_missing_bars(tmp_path):
    fig9 = load_experiment(EXPERIMENTS_DIR / "fig9.yaml")
    rows = []
    for k, algo in enumerate(fig9.train.algorithms):
        for s in fig9.train.scenarios:
            if (algo, s) == ("tbh-sac", "3"):
                continue  # a trial not done yet: no bar
            r = report.Row("paper", algo, s, "base", 0, None, "")
            r.metric = lambda name, v=float(k if s == "2" else 0): v if name == "collisions" else None  # type: ignore[method-assign]
            rows.append(r)
    path = report.fig_collisions(fig9, rows, tmp_path)
    assert path == tmp_path / "fig9.png" and path.stat().st_size > 1000


def test_claim_checks():
    from hdrl_planner.reproduce.spec import Claim

    rows = [_row("tdma-ddpg", 0.1, 5.0), _row("tdma-ddpg", 0.2, 9.0), _row("tbh-ddpg", 0.1, 1.0), _row("tbh-ddpg", 0.2, 1.0)]
    up = Claim(text="t", check="monotone", metric="lost_mb", algorithm="tdma-ddpg", direction="increasing")
    assert report.check_claim(up, rows, "paper")[0] == "holds"
    assert report.check_claim(Claim(text="t", check="monotone", metric="lost_mb", direction="increasing"), rows,
                              "paper")[0] == "does not hold"  # TBH-DDPG is flat
    assert report.check_claim(Claim(text="t", check="highest", metric="lost_mb", algorithm="tdma-ddpg"), rows,
                              "paper")[0] == "holds"
    assert report.check_claim(Claim(text="t", check="order", metric="lost_mb", algorithm="tbh-ddpg", other="tdma-ddpg",
                                    direction="less"), rows, "paper")[0] == "holds"
    assert report.check_claim(Claim(text="t", check="below", metric="lost_mb", algorithm="tbh-ddpg", value=1.0),
                              rows, "paper")[0] == "does not hold"  # 1.0 is not below 1
    assert report.check_claim(Claim(text="t", check="at_most", metric="lost_mb", algorithm="tbh-ddpg", value=1.0),
                              rows, "paper")[0] == "holds"
    assert report.check_claim(up, rows, "default") == ("no data", "")
    # episodes print whole, but a mean over seeds keeps its decimal: a verdict of 41 < 41.2 shows why
    assert report._fmt(41.0, 0) == "41" and report._fmt(41.2, 0) == "41.2"


def _noisy_row(algo, x, value, se, metric="lost_mb"):
    r = _row(algo, x, value, metric)
    r.noise = lambda name, v=se: v if name == metric else None  # type: ignore[method-assign]
    return r


def test_claim_comparisons_inside_two_standard_errors_are_within_the_noise():
    from hdrl_planner.reproduce.spec import Claim

    less = Claim(text="t", check="order", metric="lost_mb", algorithm="tbh-ddpg", other="tdma-ddpg", direction="less")
    # band = 2 * hypot(1, 1) = 2.83: a difference of 2 is inside it, 4 beyond it, either way
    for ours, verdict in ((7.0, "within the noise"), (5.0, "holds"), (13.0, "does not hold"), (11.0, "within the noise")):
        rows = [_noisy_row("tbh-ddpg", None, ours, 1.0), _noisy_row("tdma-ddpg", None, 9.0, 1.0)]
        got, evidence = report.check_claim(less, rows, "paper")
        assert got == verdict, (ours, got)
        assert ("within the noise (± 2.8)" in evidence) == (verdict == "within the noise")
    # one comparison beyond the noise the wrong way outweighs one inside it
    rows = [_noisy_row("tbh-ddpg", 0.1, 7.0, 1.0), _noisy_row("tdma-ddpg", 0.1, 9.0, 1.0),
            _noisy_row("tbh-ddpg", 0.2, 13.0, 1.0), _noisy_row("tdma-ddpg", 0.2, 9.0, 1.0)]
    for r in rows:
        r.variant = f"x{r.x}"
    assert report.check_claim(less, rows, "paper")[0] == "does not hold"
    # no estimate on one side: the values decide as they are (7 < 9)
    rows = [_noisy_row("tbh-ddpg", None, 7.0, 1.0), _row("tdma-ddpg", None, 9.0)]
    assert report.check_claim(less, rows, "paper")[0] == "holds"
    # equal values with no noise (both collect every Mb there is): "less" is false, and the evidence says why
    rows = [_noisy_row("tbh-ddpg", None, 9.0, 0.0), _noisy_row("tdma-ddpg", None, 9.0, 0.0)]
    assert report.check_claim(less, rows, "paper") == ("does not hold", "TBH-DDPG 9.0 vs TDMA-DDPG 9.0, equal")

    up = Claim(text="t", check="monotone", metric="lost_mb", algorithm="tdma-ddpg", direction="increasing")
    # SE 0.1 everywhere, so every band is 2 * hypot(0.1, 0.1) = 0.283
    for ys, verdict in (((1.0, 0.9, 3.0), "holds"),               # the dip of 0.1 is noise; the ends differ by 2
                        ((1.0, 0.5, 3.0), "does not hold"),       # a dip of 0.5 is not
                        ((1.0, 1.1, 1.2), "within the noise")):   # the ends differ by 0.2 < 0.283
        rows = [_noisy_row("tdma-ddpg", x, y, 0.1) for x, y in zip((1, 2, 3), ys)]
        assert report.check_claim(up, rows, "paper")[0] == verdict, ys

    low = Claim(text="t", check="lowest", metric="lost_mb", algorithm="tbh-ddpg")
    # ours 5 against 5.5 (inside 0.283 * 10 = 2.83) and against 20 (beyond): the group is within the noise
    rows = [_noisy_row("tbh-ddpg", None, 5.0, 1.0), _noisy_row("tdma-ddpg", None, 5.5, 1.0),
            _noisy_row("tbh-sac", None, 20.0, 1.0)]
    assert report.check_claim(low, rows, "paper")[0] == "within the noise"
    rows[1] = _noisy_row("tdma-ddpg", None, 9.0, 1.0)
    assert report.check_claim(low, rows, "paper")[0] == "holds"


def test_actors_sizes_print_as_a_range_of_whole_bytes():
    def res(n):
        return report.TrialResult("t", None, "base", {"actors_bytes": n})

    # Table 5's paper TBH-DDPG seeds saved 564961, 564961, 564961, 565025 and 565089 bytes: not a mean of 564999.4
    assert report._bytes_range([res(564961)] * 3 + [res(565025), res(565089)]) == "564961-565089"
    assert report._bytes_range([res(1000)]) == "1000" and report._bytes_range([res(None)]) == "-"


def test_row_noise_is_the_standard_error_over_seeds_else_over_episodes():
    def result(collected_std, episodes, rewards=None, collected_mean=100.0):
        stats = {"mean": collected_mean, "std": collected_std, "median": collected_mean, "min": 0.0, "max": 0.0}
        ev = {"settings": [{"learned": {"episodes": episodes, "collected_mb": stats, "reward": stats, "landed_rate": 1.0}}]}
        return report.TrialResult("t", None, "base", ev, rewards=None if rewards is None else np.array(rewards))

    row = report.Row("paper", "tbh-ddpg", "1", "base", 0, None, "")
    # one trial, 10 evaluation episodes, population std 3: the sample std is 3 * sqrt(10/9), so the
    # standard error 3 * sqrt(10/9) / sqrt(10) = 3 / sqrt(9) = 1
    row.results = [result(3.0, 10)]
    assert row.noise("collected_mb") == pytest.approx(1.0)
    assert row.noise("median_reward") == pytest.approx(np.sqrt(np.pi / 2))  # a median's: sqrt(pi/2) times
    assert row.noise("landed_rate") is None and row.noise("converged_episode") is None
    # the last 100 training episodes alternate 0 and 2: sample std sqrt(100 / 99), SE that / 10
    row.results = [result(3.0, 10, rewards=[5.0] * 50 + [0.0, 2.0] * 50)]
    assert row.noise("final_reward") == pytest.approx(np.sqrt(100 / 99) / 10)
    # two seeds, collected 100 and 104: sample std 2 * sqrt(2), SE that / sqrt(2) = 2 (the episodes ignored)
    row.results = [result(3.0, 10, collected_mean=100.0), result(3.0, 10, collected_mean=104.0)]
    assert row.noise("collected_mb") == pytest.approx(2.0)
    row.results = []
    assert row.noise("collected_mb") is None


def test_an_average_still_moving_in_the_last_window_has_not_converged():
    from hdrl_planner.reproduce.convergence import convergence_episode, settled_episodes

    # window 2, 5 %: [0, 0, 100, 100, 100, 100] averages to [0, 0, 50, 100, 100, 100]; the band around
    # the final 100 is 95..105, last left at episode 3, so it converged at episode 4 and stayed 3
    # episodes, at least the 2 that min(window 2, half of 6) asks
    assert convergence_episode(np.array([0.0, 0, 100, 100, 100, 100]), window=2) == 4
    # [0, 0, 0, 0, 100, 100] averages to [0, 0, 0, 0, 50, 100]: inside only at the last episode
    # (1 < 2): still moving, not converged (the old rule said episode 6)
    assert convergence_episode(np.array([0.0, 0, 0, 0, 100, 100]), window=2) is None
    # a 10-episode quick run with window 100 needs half the run, 5 episodes; a long one a window
    assert settled_episodes(10) == 5 and settled_episodes(2500) == 100
    # a curve that settles near zero: [0, 0, 10, 12, 8, 10, 12, 8] averages (window 2) to
    # [0, 0, 5, 11, 10, 9, 11, 10]; relative to the final 10 the band is +-0.5, left at episode 7:
    # inside 1 < 2 episodes, not converged.  On a reward scale of 100 the band is +-5: 5..15 from
    # episode 3 on (5 is on its edge), converged at 3
    curve = np.array([0.0, 0, 10, 12, 8, 10, 12, 8])
    assert convergence_episode(curve, window=2) is None
    assert convergence_episode(curve, window=2, scale=100.0) == 3
    # a scale below the final value's magnitude changes nothing: the band stays 5 % of the final value
    assert convergence_episode(np.array([0.0, 0, 100, 100, 100, 100]), window=2, scale=1.0) == 4


def test_a_run_not_converged_counts_at_its_last_episode_in_a_convergence_claim():
    """Leaving a not-converged seed out would compare only the seeds that did converge."""
    from hdrl_planner.reproduce.spec import Claim

    spec = TrainSpec("paper", "tbh-ddpg", "1", 0, (), 0, 300)  # scenario 1: ceiling 1082.1, band +-54.1

    def res(rewards):
        return report.TrialResult("t", spec, "base", {"settings": [{}]}, rewards=np.array(rewards, dtype=float))

    assert report.training_ceiling(spec) == pytest.approx(1082.1)
    # window 100 over 300 episodes. 100 x 0 then 200 x 1000: the average at episode k in 101..200 is
    # 10 (k - 100), inside 945.9..1054.1 from k = 195 (950), and stays there 106 >= 100 episodes:
    # converged at 195.
    early = res([0.0] * 100 + [1000.0] * 200)
    # 250 x 0 then 50 x 1000: the average ends at 500 and enters 445.9..554.1 at k = 295 (450): 6
    # episodes, not converged; 200 x 0 then 100 x 1000 enters 945.9.. at k = 295: 6, not converged.
    late, later = res([0.0] * 250 + [1000.0] * 50), res([0.0] * 200 + [1000.0] * 100)
    assert early.converged_episode == 195 and late.converged_episode is None and later.converged_episode is None
    assert report.trial_metric(late, "converged_episode") == 300.0  # censored at its last episode
    a = report.Row("paper", "tbh-ddpg", "1", "base", 0, None, "", results=[early, late])
    b = report.Row("paper", "tbjn-ddpg", "1", "base", 0, None, "", results=[later, later])
    assert report._range([r.converged_episode for r in a.results]) == "195 (1 not converged)"
    # TBH-DDPG's mean is (195 + 300) / 2 = 247.5 (a mean over seeds keeps its decimal); TBJN-DDPG's 300
    claim = Claim(text="t", check="order", metric="converged_episode", algorithm="tbh-ddpg", other="tbjn-ddpg",
                  direction="less")
    verdict, evidence = report.check_claim(claim, [a, b], "paper")
    # the seeds' spread: TBH-DDPG's SE is std(195, 300) / sqrt(2) = 52.5, TBJN-DDPG's 0, so the
    # difference 52.5 is inside 2 standard errors (105.0)
    assert verdict == "within the noise"
    assert evidence == ("TBH-DDPG 247.5 vs TBJN-DDPG 300, within the noise (± 105.0), not converged (counted at "
                        "their last episode): TBH-DDPG 1 of 2 seeds, TBJN-DDPG 2 of 2")
    assert report._vs_range(a.results, (100, 200)) == "later"  # 247.5 after the paper's 100-200


def test_the_convergence_rule_is_the_one_of_make_results():
    from hdrl_planner.reproduce import convergence

    s = importlib.util.spec_from_file_location("make_results", ROOT / "scripts" / "make_results.py")
    mr = importlib.util.module_from_spec(s)
    s.loader.exec_module(mr)
    rng = np.random.default_rng(3)
    for _ in range(20):
        r = np.cumsum(rng.normal(1, 5, size=int(rng.integers(5, 400))))
        np.testing.assert_allclose(convergence.moving_average(r), mr.moving_average(r))
        assert convergence.convergence_episode(r) == mr.convergence_episode(r)


def test_estimate_from_rates():
    from hdrl_planner.reproduce.compute import estimate

    exps = load_experiments(only=["fig6", "fig7"])
    plan = make_plan(exps, "quick")
    rates = {"by_key": {(p, a, 128): {"train_s_per_episode": 1.0, "eval_s_per_episode": 0.5}
                        for p in ("paper", "default") for a in ("tbh-ddpg", "tbjn-ddpg", "tbh-sac", "tdma-ddpg")},
             "reference_s_per_episode": {"greedy": 0.1, "oracle": 0.1}}
    est = estimate(plan, rates)
    # fig6: 4 algorithms x (100 paper + 60 default) episodes at 1 s, plus 8 trials x 5 evaluation
    # episodes x 1 setting x 0.5 s of the learned planner; the references (2 x 0.1 s per episode)
    # once per training preset: the 4 algorithms of a preset evaluate them on equal settings, and a
    # serial sweep evaluates them once (trial.ReferenceResults): 2 presets x 5 episodes x 0.2 s
    assert est["experiments"]["fig6"]["episodes"] == 4 * (100 + 60)
    assert est["experiments"]["fig6"]["cpu_hours"] == pytest.approx((4 * 160 + 8 * 5 * 0.5 + 2 * 5 * 0.2) / 3600)
    # fig7 shares every training: only its evaluation (8 trials x 1 episode x 0.5 s), and its own
    # references (1 episode, not fig6's 5: other episodes) once per preset
    assert est["experiments"]["fig7"]["new"] == 0 and est["experiments"]["fig7"]["episodes"] == 0
    assert est["experiments"]["fig7"]["cpu_hours"] == pytest.approx((8 * 0.5 + 2 * 1 * 0.2) / 3600)


def test_the_readme_s_compute_table_is_the_estimate_of_the_packaged_experiments():
    # README.md copies the estimate (quick and full) for a reader who has not run anything; it must
    # say what `hdrl reproduce --estimate` says with the packaged rates
    from hdrl_planner.reproduce.compute import estimate, load_rates

    rates = load_rates()
    exps = load_experiments()
    est = {p: estimate(make_plan(exps, p), rates) for p in ("quick", "full")}
    text = (ROOT / "README.md").read_text()
    rows = re.findall(r"^\| (\w+) \| (\d+) \((\d+)\) \| ([\d.]+) \| (\d+) \((\d+)\) \| ([\d,]+) \| ([\d.]+) \|$",
                      text, re.M)
    assert [r[0] for r in rows] == NAMES
    for name, q_trials, q_new, q_h, f_trials, f_new, f_episodes, f_h in rows:
        q, f = est["quick"]["experiments"][name], est["full"]["experiments"][name]
        assert (int(q_trials), int(q_new), q_h) == (q["planned"], q["new"], f"{q['cpu_hours']:.1f}"), name
        assert (int(f_trials), int(f_new), int(f_episodes.replace(",", "")), f_h) == (
            f["planned"], f["new"], f["episodes"], f"{f['cpu_hours']:.1f}"), name
    total = f"| all | {est['quick']['total']['trials']} | {est['quick']['total']['cpu_hours']:.1f} | " \
            f"{est['full']['total']['trials']} | {est['full']['total']['episodes']:,} | " \
            f"{est['full']['total']['cpu_hours']:.1f} |"
    assert total in text


def test_estimate_says_what_is_left(tmp_path):
    from hdrl_planner.reproduce.compute import estimate
    from hdrl_planner.reproduce.plan import preset_sha256, results_dir

    exps = load_experiments(only=["fig6", "fig7"])
    plan = make_plan(exps, "quick")
    rates = {"by_key": {(p, a, 128): {"train_s_per_episode": 1.0, "eval_s_per_episode": 0.5}
                        for p in ("paper", "default") for a in ("tbh-ddpg", "tbjn-ddpg", "tbh-sac", "tdma-ddpg")},
             "reference_s_per_episode": {"greedy": 0.1, "oracle": 0.1}}
    done_id = plan.by_experiment["fig6"][0]
    done = plan.trials[done_id]
    out = results_dir(tmp_path, "fig6", done_id)
    out.mkdir(parents=True)
    (out / "eval.json").write_text(json.dumps({"preset_sha256": preset_sha256(done.spec.training_preset)}))
    est = estimate(plan, rates, tmp_path)
    # fig6: the 7 other trials, trained (4 x 160 episodes less the done one's, at 1 s) and evaluated
    # (5 episodes x 0.5 s each), and the references once per preset (the 7 cover both presets; a new
    # sweep evaluates them again even for the done trial's preset: 2 x 5 episodes x 0.2 s)
    assert est["experiments"]["fig6"]["left"] == 7
    assert est["experiments"]["fig6"]["left_cpu_hours"] == pytest.approx(
        (4 * 160 - done.spec.episodes + 7 * 5 * 0.5 + 2 * 5 * 0.2) / 3600)
    # fig7 evaluates the same 8 trainings: all 8 are left for it, but their training is fig6's
    # (the done one is trained already): 8 x 1 episode x 0.5 s, and 2 x 1 episode x 0.2 s of references
    assert est["experiments"]["fig7"]["left"] == 8
    assert est["experiments"]["fig7"]["left_cpu_hours"] == pytest.approx((8 * 0.5 + 2 * 0.2) / 3600)
    assert est["total"]["left"] == 8  # distinct trials with something left
    assert est["total"]["left_cpu_hours"] == pytest.approx(
        est["experiments"]["fig6"]["left_cpu_hours"] + est["experiments"]["fig7"]["left_cpu_hours"])
    # a plan of fig7 alone (--only fig7) still knows that fig6 trained the done one: it charges the
    # other 7 trainings and the 8 evaluations
    est7 = estimate(make_plan(load_experiments(only=["fig7"]), "quick"), rates, tmp_path)
    assert est7["experiments"]["fig7"]["left_cpu_hours"] == pytest.approx(
        (4 * 160 - done.spec.episodes + 8 * 0.5 + 2 * 0.2) / 3600)
    # a stale result (another version of the preset) is left too
    (out / "eval.json").write_text(json.dumps({"preset_sha256": "0" * 64}))
    assert estimate(plan, rates, tmp_path)["experiments"]["fig6"]["left"] == 8


def test_estimate_charges_an_interrupted_training_only_its_episodes_left(tmp_path):
    from hdrl_planner.reproduce.compute import estimate
    from hdrl_planner.reproduce.plan import preset_sha256
    from hdrl_planner.reproduce.trial import PRESET_FILE

    plan = make_plan(load_experiments(only=["fig6"]), "quick")
    rates = {"by_key": {(p, a, 128): {"train_s_per_episode": 1.0, "eval_s_per_episode": 0.5}
                        for p in ("paper", "default") for a in ("tbh-ddpg", "tbjn-ddpg", "tbh-sac", "tdma-ddpg")},
             "reference_s_per_episode": {"greedy": 0.1, "oracle": 0.1}}
    spec = next(t.spec for t in plan.trials.values() if t.spec.training_preset == "paper")
    assert spec.episodes == 100
    runs = tmp_path / "runs"
    run = runs / spec.trial_id
    run.mkdir(parents=True)
    (run / "metrics.csv").write_text("episode,reward,wall_s\n" + "".join(f"{k},1.0,1\n" for k in range(30)))
    whole = estimate(plan, rates, tmp_path)["total"]["left_cpu_hours"]
    # 30 of its 100 episodes trained (1 s each): 30 s less.  Without a preset.sha256 (a run begun by
    # older code) the sweep resumes it as it is (trial.set_aside_stale keeps it), so it counts too
    assert estimate(plan, rates, tmp_path, runs)["total"]["left_cpu_hours"] == pytest.approx(whole - 30 / 3600)
    (run / PRESET_FILE).write_text(preset_sha256("paper") + "\n")
    assert estimate(plan, rates, tmp_path, runs)["total"]["left_cpu_hours"] == pytest.approx(whole - 30 / 3600)
    (run / PRESET_FILE).write_text("0" * 64 + "\n")  # another version of the preset: trains afresh
    assert estimate(plan, rates, tmp_path, runs)["total"]["left_cpu_hours"] == pytest.approx(whole)


def test_the_eta_follows_the_profile_of_equal_trainings_scaled_to_this_one_s_pace():
    from hdrl_planner.reproduce.plan import eta_min

    nan = float("nan")
    assert eta_min([], 20) is None and eta_min([nan, nan], 20) is None  # nothing timed yet
    # no profile: the median pace of the last 50 episodes (1 s) times the 10 episodes left
    assert eta_min([1.0] * 10, 20) == pytest.approx(10 / 60)
    # a profile whose last 10 episodes took 3 s each: at the profile's own pace, 30 s left
    profile = [1.0] * 10 + [3.0] * 10
    assert eta_min([1.0] * 10, 20, profile) == pytest.approx(30 / 60)
    # twice as slow as the profile over the same episodes: twice its rest, 60 s
    assert eta_min([2.0] * 10, 20, profile) == pytest.approx(60 / 60)
    # a resumed run times only its last 3 episodes (2 s): the profile's median over those is 1 s
    assert eta_min([nan] * 7 + [2.0] * 3, 20, profile) == pytest.approx(60 / 60)
    # an episode the profile has no time for counts at the profile's pace (1 s): 27 + 1 s
    assert eta_min([1.0] * 10, 20, [1.0] * 10 + [3.0] * 9 + [None]) == pytest.approx(28 / 60)
    # only the last 50 episodes set the pace: 60 of 1 s, then 50 of 4 s against a profile of 2 s
    # there; the 10 left are 2 s in the profile: 4 / 2 x 20 s
    assert eta_min([1.0] * 60 + [4.0] * 50, 120, [2.0] * 120) == pytest.approx(40 / 60)
    # a profile of another length is not this training's: the pace alone
    assert eta_min([1.0] * 10, 20, [3.0] * 15) == pytest.approx(10 / 60)


def test_the_pace_profile_is_the_median_of_the_done_trainings_of_the_class(tmp_path):
    from hdrl_planner.reproduce.plan import PaceProfiles, preset_sha256, results_dir, training_progress

    plan = make_plan(load_experiments(only=["fig6"]), "full")

    def tid(algo, seed):
        return next(t for t in plan.by_experiment["fig6"] if plan.trials[t].spec.training_preset == "default"
                    and plan.trials[t].spec.algo == algo and plan.trials[t].spec.seed == seed)

    episodes = plan.trials[tid("tbh-ddpg", 0)].spec.episodes
    half = episodes // 2

    def done(t, walls, sha=preset_sha256("default")):
        out = results_dir(tmp_path, "fig6", t)
        out.mkdir(parents=True)
        (out / "eval.json").write_text(json.dumps({"preset_sha256": sha}))
        (out / "metrics.csv").write_text("episode,reward,wall_s\n" + "".join(f"{k},1.0,{w}\n" for k, w in enumerate(walls)))

    done(tid("tbh-ddpg", 0), [1.0] * half + [3.0] * (episodes - half))
    done(tid("tbh-ddpg", 1), [1.0] * half + [5.0] * (episodes - half))
    done(tid("tbh-ddpg", 3), [1.0] * half + [100.0] * (episodes - half), sha="0" * 64)  # stale: not its class now
    done(tid("tbjn-ddpg", 0), [9.0] * episodes)  # another algorithm: another class
    spec = plan.trials[tid("tbh-ddpg", 2)].spec
    # per episode, the median of 3 and 5 s: the second half takes 4 s an episode
    assert PaceProfiles(plan, tmp_path).of(spec) == [1.0] * half + [4.0] * (episodes - half)
    assert PaceProfiles(plan, tmp_path, limit=1).of(spec) == [1.0] * half + [3.0] * (episodes - half)  # seed 0's
    # a run half done at 2 s an episode, twice the profile's pace there: 2 x 4 s for each episode left
    run = tmp_path / "runs" / spec.trial_id
    run.mkdir(parents=True)
    (run / "metrics.csv").write_text("episode,reward,wall_s\n" + "".join(f"{k},1.0,2\n" for k in range(half)))
    assert training_progress(run, episodes, PaceProfiles(plan, tmp_path).of(spec))["eta_min"] == pytest.approx(
        2 * 4.0 * (episodes - half) / 60)
    # the work item carries its class's profile, for the trial's own progress lines
    item = next(w for w in missing_work(plan, tmp_path) if w["trial_id"] == spec.trial_id)
    assert item["pace_profile_s"] == [1.0] * half + [4.0] * (episodes - half)
    assert next(w for w in missing_work(plan, tmp_path) if w["train"]["algo"] == "tbh-sac")["pace_profile_s"] is None


def test_observed_rates_are_each_done_trial_s_own_time_per_episode_counted_once(tmp_path):
    from hdrl_planner.reproduce.compute import observed_rates
    from hdrl_planner.reproduce.plan import preset_sha256, results_dir

    exps = load_experiments(only=["fig6", "fig8"])
    plan = make_plan(exps, "quick")

    def trial_of(algo):
        return next(t for t in plan.by_experiment["fig6"] if plan.trials[t].spec.training_preset == "default"
                    and plan.trials[t].spec.algo == algo)

    walls = {trial_of("tbh-ddpg"): 30.0, trial_of("tbjn-ddpg"): 12.0}
    for tid, wall in walls.items():
        for experiment in ("fig6", "fig8"):  # fig8 evaluates fig6's trainings: the same trial, once
            d = results_dir(tmp_path, experiment, tid)
            d.mkdir(parents=True)
            (d / "eval.json").write_text(json.dumps({"preset_sha256": preset_sha256("default"), "training_wall_s": wall}))
    stale = results_dir(tmp_path, "fig6", trial_of("tbh-sac"))  # another preset version: not counted
    stale.mkdir(parents=True)
    (stale / "eval.json").write_text(json.dumps({"preset_sha256": "0" * 64, "training_wall_s": 99.0}))
    episodes = plan.trials[trial_of("tbh-ddpg")].spec.episodes
    assert episodes == 60  # the quick default preset
    # 30 s over 60 episodes, 12 s over 60
    assert observed_rates(plan, tmp_path) == {("default", "tbh-ddpg", 128): [0.5], ("default", "tbjn-ddpg", 128): [0.2]}


def test_the_committed_rates_cover_every_planned_trial():
    from hdrl_planner.reproduce.compute import RATES_PATH, load_rates
    from hdrl_planner.reproduce.plan import rate_key

    rates = load_rates(RATES_PATH)
    assert rates is not None, "run hdrl reproduce --calibrate"
    exps = load_experiments()
    for preset in ("quick", "full"):
        for t in make_plan(exps, preset).trials.values():
            assert rate_key(t.spec) in rates["by_key"], t.trial_id


def test_the_command_is_registered():
    from hdrl_planner import cli

    assert "hdrl_planner.reproduce.cli" in cli.COMMAND_MODULES
    with pytest.raises(SystemExit) as exc:
        _main(["reproduce", "--help"])
    assert exc.value.code == 0


# ---- Ray Tune, end to end ---------------------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.timeout(300)  # a hang guard, not a speed check (Ray's start-up is ~7 s on a quiet machine)
def test_ray_tune_runs_one_trial_end_to_end(tmp_path):
    """A real local Ray Tune run of one trial of 2 episodes (default preset, TBH-DDPG) and its evaluation."""
    pytest.importorskip("ray")
    from hdrl_planner.reproduce.sweep import run_ray

    exps = load_experiments(tiny_experiments(tmp_path, names=("fig6",), episodes=2))
    plan = make_plan(exps, "quick")
    work = missing_work(plan, tmp_path)
    assert len(work) == 1
    _git_repo(tmp_path)
    failed = run_ray(work, tmp_path, tmp_path / "runs" / "reproduce", max_concurrent=1, commit=True)
    assert failed == 0
    # --commit: the driver committed the trial's results when Tune reported it complete
    assert _git(tmp_path, "log", "--format=%s") == ["reproduce: default-tbh-ddpg-s1-seed0-e2 (fig6)"]
    assert "docs/results/reproduce/fig6/default-tbh-ddpg-s1-seed0-e2/eval.json" in _git(
        tmp_path, "show", "--name-only", "--format=", "HEAD")  # written (through the sink) before the commit
    assert _totals(status(plan, tmp_path)["experiments"]["fig6"]) == {"planned": 1, "done": 1, "stale": 0, "running": 0}
    doc = json.loads((planmod.results_dir(tmp_path, "fig6", work[0]["trial_id"]) / "eval.json").read_text())
    assert doc["trial_id"] == "default-tbh-ddpg-s1-seed0-e2" and doc["settings"][0]["learned"]["episodes"] == 1
    # which version of the default preset trained it: the hash of the preset file's bytes
    import hashlib

    from hdrl_planner.learning.presets import preset_path

    assert doc["preset_sha256"] == hashlib.sha256(preset_path("default").read_bytes()).hexdigest()
    assert (tmp_path / "runs" / "reproduce" / work[0]["trial_id"] / "actors.pt").is_file()
    assert missing_work(plan, tmp_path) == []


@pytest.mark.slow
@pytest.mark.timeout(300)  # a hang guard, not a speed check
def test_the_reference_store_works_as_a_ray_actor(monkeypatch):
    # what run_ray builds: the store as a Ray actor; two trials' ReferenceResults reach it through
    # ray.get(... .remote()), and the second takes the first's result
    pytest.importorskip("ray")
    import ray

    from hdrl_interfaces.config import load_config
    from hdrl_interfaces.scenario import load_scenario
    from hdrl_planner.reproduce.sweep import init_ray

    monkeypatch.setattr(trial, "REPORT_EVERY_S", 0.0)
    cfg = load_config()
    scenario = load_scenario("1", cfg)
    seen = []
    init_ray(None, num_cpus=1)
    try:
        store = ray.remote(num_cpus=0)(trial.ReferenceStore).remote()
        first = trial.ReferenceResults(store).evaluate("greedy", scenario, cfg, 1, 0,
                                                       trial._EvalProgress(1, seen.append, "a", "fig6"))
        second = trial.ReferenceResults(store).evaluate("greedy", scenario, cfg, 1, 0,
                                                        trial._EvalProgress(1, seen.append, "b", "fig6"))
    finally:
        ray.shutdown()
    assert second == first
    assert [(m["trial_id"], m["phase"]) for m in seen] == [
        ("a", "eval fig6 greedy"), ("b", "eval fig6 greedy (shared with an earlier trial)")]


@pytest.mark.slow
def test_every_algorithm_trains_with_both_presets(tmp_path):
    """Each trial class of the plans trains (2 episodes): the default preset's expert-flown episodes
    used to store a 6-score action in TBJN-DDPG's 34-score joint buffer."""
    from hdrl_interfaces.config import load_config
    from hdrl_planner.learning.presets import preset_overrides
    from hdrl_planner.learning.train import TrainArgs, Trainer, read_metrics

    for preset in ("paper", "default"):
        for algo in ("tbh-ddpg", "tbjn-ddpg", "tbh-sac", "tdma-ddpg"):
            cfg = load_config(None, preset_overrides(preset) + ["agent.upper.learning_starts=100",
                                                                "agent.lower.learning_starts=100"])
            run = tmp_path / f"{preset}-{algo}"
            t = Trainer(TrainArgs(algo=algo, scenario="1", episodes=2, backend="direct", tensorboard=False,
                                  preset=preset), cfg, run)
            try:
                t.train(progress=False)
            finally:
                t.close()
            rows = read_metrics(run)
            assert len(rows) == 2 and (run / "actors.pt").is_file()
            assert rows[-1]["upper_updates"] > 0  # the networks updated (learning_starts 100)


def _git(root: Path, *args: str) -> list[str]:
    import subprocess

    return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                          check=True).stdout.splitlines()


def _git_repo(root: Path) -> None:
    _git(root, "init", "-q")
    _git(root, "config", "user.name", "sweep test")
    _git(root, "config", "user.email", "sweep@test.invalid")


def test_commit_puts_each_finished_trial_in_its_own_commit_and_nothing_else(tmp_path):
    d = tiny_experiments(tmp_path, names=("fig6", "fig7"), algorithms=("tbh-ddpg", "tbjn-ddpg"))
    _git_repo(tmp_path)
    (tmp_path / "notes.txt").write_text("mine")  # the user's own work: untracked ...
    (tmp_path / "staged.txt").write_text("staged")
    _git(tmp_path, "add", "staged.txt")  # ... and staged: neither goes into the sweep's commits
    rc, _ = _main(["reproduce", "--run", "--serial", "--commit", "--no-report", "--preset", "quick",
                   "--experiments-dir", str(d), "--root", str(tmp_path)])
    assert rc == 0
    # two trials (TBH-DDPG, TBJN-DDPG of the default preset), each serving fig6 and fig7: one commit each
    assert _git(tmp_path, "log", "--format=%s") == ["reproduce: default-tbjn-ddpg-s1-seed0-e2 (fig6, fig7)",
                                                   "reproduce: default-tbh-ddpg-s1-seed0-e2 (fig6, fig7)"]
    files = _git(tmp_path, "show", "--name-only", "--format=", "HEAD")
    assert files and all(f.startswith("docs/results/reproduce/fig6/default-tbjn-ddpg-s1-seed0-e2/")
                         or f.startswith("docs/results/reproduce/fig7/default-tbjn-ddpg-s1-seed0-e2/") for f in files)
    assert {"docs/results/reproduce/fig6/default-tbjn-ddpg-s1-seed0-e2/eval.json",
            "docs/results/reproduce/fig7/default-tbjn-ddpg-s1-seed0-e2/actors.pt"} <= set(files)
    assert _git(tmp_path, "status", "--porcelain") == ["A  staged.txt", "?? experiments/", "?? notes.txt", "?? runs/"]
    # with the report (no --no-report): nothing left to train, the regenerated page and its figures
    # are committed, again nothing else
    rc, _ = _main(["reproduce", "--run", "--serial", "--commit", "--preset", "quick", "--experiments-dir", str(d),
                   "--root", str(tmp_path)])
    assert rc == 0
    assert _git(tmp_path, "log", "-1", "--format=%s") == ["reproduce: REPRODUCTION.md regenerated"]
    files = _git(tmp_path, "show", "--name-only", "--format=", "HEAD")
    assert "docs/REPRODUCTION.md" in files and "docs/results/reproduce/fig6/fig6.png" in files
    assert all(f == "docs/REPRODUCTION.md" or f.endswith(".png") for f in files)
    assert _git(tmp_path, "status", "--porcelain") == ["A  staged.txt", "?? experiments/", "?? notes.txt", "?? runs/"]


def test_a_root_that_does_not_exist_is_refused_except_by_run(tmp_path, capsys):
    """A mistyped --root read as an empty study would report 0 done (and the report would create it)."""
    from hdrl_planner.cli import main

    missing = tmp_path / "my_stdy"
    for args in (["--status"], ["--estimate"], []):
        assert main(["reproduce", *args, "--root", str(missing)]) == 2
        err = capsys.readouterr().err
        assert f"reproduce --root {missing}: no such directory" in err and "Traceback" not in err
    assert not missing.exists()  # nothing written


def test_commit_is_refused_where_it_cannot_commit(tmp_path, capsys):
    from hdrl_planner.cli import main
    from hdrl_planner.reproduce.commit import repository_problem

    d = tiny_experiments(tmp_path, names=("fig6",))
    assert main(["reproduce", "--run", "--serial", "--commit", "--preset", "quick", "--experiments-dir", str(d),
                 "--root", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"reproduce --commit: {tmp_path} is not in a git work tree" in err and "Traceback" not in err
    assert not (tmp_path / "runs").exists()  # refused before anything ran
    assert main(["reproduce", "--status", "--commit", "--root", str(tmp_path)]) == 2
    assert "--commit goes with --run" in capsys.readouterr().err
    _git(tmp_path, "init", "-q")
    problem = repository_problem(tmp_path)
    assert problem is None or "git has no user." in problem  # a machine without an identity says so


def test_an_interrupted_sweep_says_so_and_exits_1(tmp_path, monkeypatch, capsys):
    # a sweep stopped with Ctrl-C returns without failures but leaves trials not done: the summary
    # counts this run's finished trials from the results on disk, not from the failures alone
    from hdrl_planner.cli import main as hdrl_main
    from hdrl_planner.reproduce import sweep

    def stopped_after_one(work, root, runs, commit=False):  # the first trial ends, then Ctrl-C
        trial.run_trial(work[0], root, runs, report=None)
        return 0

    monkeypatch.setattr(sweep, "run_serial", stopped_after_one)
    d = tiny_experiments(tmp_path, names=("fig6",), episodes=2, algorithms=("tbh-ddpg", "tdma-ddpg"))
    args = ["reproduce", "--run", "--serial", "--preset", "quick", "--root", str(tmp_path),
            "--experiments-dir", str(d), "--no-report"]
    assert hdrl_main(args) == 1
    assert ("reproduce --run: 1 of 2 trial(s) finished, 0 failed, 1 not run or interrupted (run again to "
            "resume them)") in capsys.readouterr().err
    assert hdrl_main(args) == 0  # the second run resumes the one left and ends
    assert "reproduce --run: 1 of 1 trial(s) finished, 0 failed, " in capsys.readouterr().err


def test_ctrl_c_in_a_serial_sweep_ends_it_with_the_summary(tmp_path, monkeypatch, capsys):
    # the real run_serial this time: Ctrl-C (KeyboardInterrupt) in the second of three trials ends the
    # sweep there (the third is not started); the CLI still counts what finished and what is left,
    # and exits 1
    from hdrl_planner.cli import main as hdrl_main
    from hdrl_planner.reproduce import sweep

    real = sweep.run_trial
    calls = []

    def second_interrupted(item, *args, **kwargs):
        calls.append(item["trial_id"])
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(item, *args, **kwargs)

    monkeypatch.setattr(sweep, "run_trial", second_interrupted)
    d = tiny_experiments(tmp_path, names=("fig6",), episodes=2, algorithms=("tbh-ddpg", "tdma-ddpg", "tbjn-ddpg"))
    args = ["reproduce", "--run", "--serial", "--preset", "quick", "--root", str(tmp_path),
            "--experiments-dir", str(d), "--no-report"]
    assert hdrl_main(args) == 1
    err = capsys.readouterr().err
    assert f"trial {calls[1]}: interrupted (Ctrl-C); the next --run resumes it from its last checkpoint" in err
    assert ("reproduce --run: 1 of 3 trial(s) finished, 0 failed, 2 not run or interrupted (run again to "
            "resume them)") in err
    assert len(calls) == 2  # the sweep stopped: the third trial was not started


@pytest.mark.slow
def test_a_sweep_stopped_by_sigterm_checkpoints_its_training_and_the_next_run_resumes_it(tmp_path):
    # `kill` / a scheduler's time limit on a serial sweep: the trial's training stops at the end of
    # its episode with a checkpoint, the sweep exits 143 naming the trial, and the next --run
    # resumes the training from that episode (not from the every-50 checkpoint schedule)
    import os
    import subprocess
    import sys

    import torch
    from sigterm import sigterm_when

    d = tiny_experiments(tmp_path, names=("fig6",), episodes=30)
    args = [sys.executable, "-m", "hdrl_planner.cli", "reproduce", "--run", "--serial", "--preset", "quick",
            "--root", str(tmp_path), "--experiments-dir", str(d), "--no-report"]
    tid = missing_work(make_plan(load_experiments(d), "quick"), tmp_path)[0]["trial_id"]
    run = tmp_path / "runs" / "reproduce" / tid
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    err = sigterm_when(proc, lambda: len(planmod.episode_walls_s(run)) >= 3)
    assert proc.returncode == 143, err
    stopped = len(planmod.episode_walls_s(run))
    assert 3 <= stopped < 30 and torch.load(run / "checkpoint.pt", weights_only=False)["episode"] == stopped
    assert (f"stopped: trial {tid}: stopped after episode {stopped} on SIGTERM, checkpoint written; the next "
            "--run resumes it") in err and "Traceback" not in err
    assert not (run / "actors.pt").exists() and missing_work(make_plan(load_experiments(d), "quick"), tmp_path)

    again = subprocess.run(args, env=env, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert "1 of 1 trial(s) finished" in again.stderr
    assert [int(r) for r in _metrics_episodes(run)] == list(range(30))  # every episode once


@pytest.mark.slow
@pytest.mark.timeout(300)  # a hang guard, not a speed check (Ray's start-up is ~7 s on a quiet machine)
def test_a_sigterm_to_a_ray_sweep_stops_its_training_at_an_episode_s_end_with_a_checkpoint(tmp_path):
    # `kill` of the Ray driver: Ray's own handler would exit at once (the trials lose the episodes
    # since their every-50 checkpoint); the driver instead posts the stop for its trials, the one
    # training ends its episode with a checkpoint, the one not started yet never trains, and the
    # sweep exits 143 leaving no Ray process behind
    import os
    import subprocess
    import sys

    import torch
    from sigterm import sigterm_when

    from hdrl_planner.reproduce.lock import lock_holder

    pytest.importorskip("ray")
    d = tiny_experiments(tmp_path, names=("fig6",), episodes=200, algorithms=("tbh-ddpg", "tbjn-ddpg"))
    args = [sys.executable, "-m", "hdrl_planner.cli", "reproduce", "--run", "--max-concurrent", "1",
            "--preset", "quick", "--root", str(tmp_path), "--experiments-dir", str(d), "--no-report"]
    runs = [tmp_path / "runs" / "reproduce" / w["trial_id"]
            for w in missing_work(make_plan(load_experiments(d), "quick"), tmp_path)]
    assert len(runs) == 2
    before = _ray_processes()
    proc = subprocess.Popen(args, env=dict(os.environ, MPLBACKEND="Agg"), stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    holders = []

    def training() -> bool:
        if not any(len(planmod.episode_walls_s(r)) >= 3 for r in runs):
            return False
        holders.extend(lock_holder(r.parent, r.name) for r in runs if planmod.episode_walls_s(r))
        return True

    err = sigterm_when(proc, training)
    assert proc.returncode == 143, err
    # the trial's worker held its lock, for the driver: --status names the driver as its sweep
    (holder,) = holders
    assert holder.sweep_pid == proc.pid and holder.pid != proc.pid
    trained = [r for r in runs if planmod.episode_walls_s(r)]
    assert len(trained) == 1, err  # --max-concurrent 1: the second trial never trained
    stopped = len(planmod.episode_walls_s(trained[0]))
    assert 3 <= stopped < 200 and torch.load(trained[0] / "checkpoint.pt", weights_only=False)["episode"] == stopped
    # printed once, by the driver (from the trial's last report): a worker's own stderr is forwarded
    # by Ray asynchronously, and was still behind when the sweep exited (a CI run lost the line)
    assert err.count(f"trial {trained[0].name}: stopped after episode {stopped} on SIGTERM, checkpoint written"
                     ) == 1, err
    assert "stopped: 1 trial(s) stopped at the end of an episode with a checkpoint" in err, err
    assert "Traceback" not in err
    deadline = time.monotonic() + 30  # ray.shutdown() ends its processes; they may take a moment to go
    while _ray_processes() - before and time.monotonic() < deadline:
        time.sleep(0.5)
    assert not _ray_processes() - before


def test_a_ray_trial_s_last_note_is_printed_by_the_driver(capsys):
    # the stopper runs on the driver and sees every result: a trial's note (busy, stopped) is printed
    # there, in order, and a result without one prints nothing
    pytest.importorskip("ray")
    from hdrl_planner.learning.stopping import StopFlag
    from hdrl_planner.reproduce.sweep import BUSY, STOPPED, _polite_stop

    stopper = _polite_stop(StopFlag(), board=None)
    assert stopper("a", {"phase": "train", "note": ""}) is False
    assert stopper("b", {"phase": BUSY, "note": "trial b: another process is running it"}) is False
    assert stopper("a", {"phase": STOPPED, "note": "trial a: stopped after episode 7"}) is False
    assert capsys.readouterr().err == "trial b: another process is running it\ntrial a: stopped after episode 7\n"
    assert stopper.stopped() == 1 and stopper.stop_all() is False  # no SIGTERM: nothing posted, nothing stopped


def _ray_processes() -> set[int]:
    """The pids of this machine's Ray daemons (raylet, GCS server)."""
    out = set()
    for proc in Path("/proc").iterdir():
        try:
            cmd = (proc / "cmdline").read_bytes()
        except OSError:
            continue
        if proc.name.isdigit() and (b"raylet" in cmd or b"gcs_server" in cmd):
            out.add(int(proc.name))
    return out


def _metrics_episodes(run: Path) -> list[str]:
    with (run / "metrics.csv").open() as f:
        return [r["episode"] for r in csv.DictReader(f)]


def test_a_trial_another_process_runs_is_skipped_not_trained_twice(tmp_path, capsys):
    import subprocess
    import sys

    from hdrl_planner.reproduce import sweep
    from hdrl_planner.reproduce.lock import TrialBusy

    plan = make_plan(load_experiments(tiny_experiments(tmp_path, names=("fig6",), episodes=10)), "quick")
    work = missing_work(plan, tmp_path)
    runs = tmp_path / "runs"
    runs.mkdir()
    lock = runs / f"{work[0]['trial_id']}.lock"
    # a second process holds the trial's lock (flock) until we close its stdin
    holder = subprocess.Popen(
        [sys.executable, "-c", "import fcntl, sys; f = open(sys.argv[1], 'a+'); fcntl.flock(f, fcntl.LOCK_EX); "
         "print('held', flush=True); sys.stdin.read()", str(lock)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(TrialBusy, match="another process is running it"):
            trial.run_trial(work[0], tmp_path, runs, report=None)
        # the serial sweep skips it: not a failure, not done, nothing trained
        assert sweep.run_serial(work, tmp_path, runs, report=None) == 0
        assert "another process is running it" in capsys.readouterr().err
        assert missing_work(plan, tmp_path) == work and not (runs / work[0]["trial_id"]).exists()
        # and --status counts it as running
        assert _totals(status(plan, tmp_path, runs)["experiments"]["fig6"]) == {"planned": 1, "done": 0, "stale": 0,
                                                                                "running": 1}
        # with its progress: 3 episodes of E done, taking 2, 4 and 6 s: the median pace 4 s leaves
        # (E - 3) x 4 / 60 minutes
        tid, episodes = work[0]["trial_id"], plan.trials[work[0]["trial_id"]].spec.episodes
        (runs / tid).mkdir()
        (runs / tid / "metrics.csv").write_text("episode,reward,wall_s\n0,1.0,2\n1,1.0,6\n2,1.0,4\n")
        assert status(plan, tmp_path, runs)["running"] == [
            {"trial_id": tid, "experiments": ["fig6"], "episode": 3, "episodes": episodes,
             "eta_min": pytest.approx((episodes - 3) * 4 / 60), "pid": None, "host": None, "sweep_pid": None,
             "sweep_host": None}]  # it wrote no pid
        rc, out = _main(["reproduce", "--status", "--preset", "quick", "--root", str(tmp_path), "--runs-dir", str(runs),
                         "--experiments-dir", str(tmp_path / "experiments")])
        assert rc == 0 and f"running: {tid} (fig6): training episode 3 of {episodes}, about " in out
        shutil.rmtree(runs / tid)
    finally:
        holder.communicate("", timeout=30)
    # the lock goes with its process: not running any more, and the next run trains the trial
    assert status(plan, tmp_path, runs)["experiments"]["fig6"]["running"] == 0
    assert trial.run_trial(work[0], tmp_path, runs, report=None)["training"] == "trained"
    assert missing_work(plan, tmp_path) == []


def test_the_lock_holder_writes_its_pid_and_status_shows_it(tmp_path):
    # a sweep in another terminal holds a trial's lock: --status names its process, so that the
    # user can stop it (kill PID: a polite SIGTERM)
    import socket

    from hdrl_planner.reproduce.lock import LockHolder, lock_holder

    plan = make_plan(load_experiments(tiny_experiments(tmp_path, names=("fig6",), episodes=10)), "quick")
    tid = missing_work(plan, tmp_path)[0]["trial_id"]
    runs = tmp_path / "runs"
    here = socket.gethostname()
    status_args = ["reproduce", "--status", "--preset", "quick", "--root", str(tmp_path), "--runs-dir", str(runs),
                   "--experiments-dir", str(tmp_path / "experiments")]
    with _lock_held_elsewhere(runs, tid) as pid:
        assert lock_holder(runs, tid) == LockHolder(pid, here, pid, here)  # it runs for its own sweep
        (entry,) = status(plan, tmp_path, runs)["running"]
        assert (entry["pid"], entry["host"], entry["sweep_pid"], entry["sweep_host"]) == (pid, here, pid, here)
        rc, out = _main(status_args)
        # no curve yet, so no time left is given; on this host the pid alone
        assert rc == 0 and f"running: {tid} (fig6): training episode 0 of 10 (pid {pid})\n" in out
    # a Ray trial: its worker holds the lock for the sweep's driver, maybe on another machine, and
    # --status names both (the driver is the one to signal); a lock of older code names one process
    with _lock_held_elsewhere(runs, tid, sweep=(4100, "head-node")) as pid:
        assert lock_holder(runs, tid) == LockHolder(pid, here, 4100, "head-node")
        rc, out = _main(status_args)
        assert rc == 0 and f"training episode 0 of 10 (pid {pid}; its sweep: pid 4100 on head-node)\n" in out
        (runs / f"{tid}.lock").write_text(f"{pid} {here}\n")
        assert lock_holder(runs, tid) == LockHolder(pid, here, pid, here)
    assert status(plan, tmp_path, runs)["running"] == []  # released: the pid left in the file is not shown


@contextlib.contextmanager
def _lock_held_elsewhere(runs: Path, tid: str, sweep: tuple[int, str] | None = None):
    """Another process holds the trial's lock (``trial_lock``, for ``sweep``) until the block ends;
    yields its pid."""
    import subprocess
    import sys

    code = ("import json, sys; from hdrl_planner.reproduce.lock import trial_lock\n"
            "sweep = json.loads(sys.argv[3])\n"
            "with trial_lock(sys.argv[1], sys.argv[2], tuple(sweep) if sweep else None):\n"
            " print('held', flush=True); sys.stdin.read()")
    proc = subprocess.Popen([sys.executable, "-c", code, str(runs), tid, json.dumps(sweep)],
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "held"
        yield proc.pid
    finally:
        proc.communicate("", timeout=30)


def test_a_lock_held_for_a_moment_is_waited_for(tmp_path):
    # an --status probe takes a free lock for an instant: a trial starting then waits for it
    # (up to PROBE_GRACE_S) instead of skipping itself as busy
    import fcntl
    import threading

    from hdrl_planner.reproduce.lock import PROBE_GRACE_S, TrialBusy, lock_path, trial_lock

    assert PROBE_GRACE_S >= 0.3
    path = lock_path(tmp_path, "t")
    path.touch()
    probe = open(path, "a+")  # another open file description: flock locks conflict within a process too
    fcntl.flock(probe, fcntl.LOCK_EX)
    threading.Timer(0.1, probe.close).start()  # closing drops the lock
    with trial_lock(tmp_path, "t") as held:
        assert held == path
    # held for longer than the grace: busy
    other = open(path, "a+")
    fcntl.flock(other, fcntl.LOCK_EX)
    try:
        with pytest.raises(TrialBusy):
            with trial_lock(tmp_path, "t"):
                pass
    finally:
        other.close()


def test_a_run_can_take_part_of_the_plan(tmp_path, monkeypatch, capsys):
    # --training-presets / --algorithms / --seeds select trials of the plan (two processes can split
    # a sweep by seeds); the selected trials keep their ids, so their results are the plan's
    from hdrl_planner.cli import main as hdrl_main
    from hdrl_planner.reproduce import sweep

    seen = []
    monkeypatch.setattr(sweep, "run_serial", lambda work, root, runs, commit=False: seen.extend(w["trial_id"] for w in work) or 0)
    base = ["reproduce", "--run", "--serial", "--root", str(tmp_path), "--only", "fig6", "--no-report"]
    hdrl_main(base + ["--training-presets", "default", "--algorithms", "tbh-sac,tdma-ddpg", "--seeds", "1,3"])
    assert seen == ["default-tbh-sac-s1-seed1-e1500", "default-tbh-sac-s1-seed3-e1500",
                    "default-tdma-ddpg-s1-seed1-e1500", "default-tdma-ddpg-s1-seed3-e1500"]
    # it says what it will cost: the estimate's hours left for the same subset
    from hdrl_planner.reproduce.compute import estimate, load_rates
    from hdrl_planner.reproduce.plan import TrialFilter, restrict

    sub = restrict(make_plan(load_experiments(only=["fig6"]), "full"),
                   TrialFilter(("default",), ("tbh-sac", "tdma-ddpg"), (1, 3)))
    hours = estimate(sub, load_rates(), tmp_path)["total"]["left_cpu_hours"]
    assert (f"4 trial(s) to run of 4 planned (fig6 0/4), about {hours:.1f} CPU h by reproduce/rates.yaml"
            in capsys.readouterr().err)
    # the estimate takes the same subset: 2 paper-preset TBH-DDPG trials of fig6's 40
    rc, out = _main(["reproduce", "--estimate", "--json", "--root", str(tmp_path), "--only", "fig6",
                     "--training-presets", "paper", "--algorithms", "tbh-ddpg", "--seeds", "0,4"])
    assert rc == 0 and json.loads(out)["experiments"]["fig6"]["planned"] == 2
    capsys.readouterr()
    # mistakes are named, and nothing runs
    seen.clear()
    for extra, message in (
            (["--algorithms", "tbh-dqn"], "--algorithms: tbh-dqn (choose from tbh-ddpg, tbjn-ddpg, tbh-sac, tdma-ddpg)"),
            (["--training-presets", "paper,fast"], "--training-presets: fast (choose from paper, default)"),
            (["--seeds", "1,x"], "--seeds: expected seeds like 0 or 1,2 (integers >= 0), got '1,x'"),
            (["--seeds", "9"], "no planned trial matches")):
        assert hdrl_main(base + extra) == 2
        assert message in capsys.readouterr().err
    assert seen == []
    assert hdrl_main(["reproduce", "--status", "--root", str(tmp_path), "--seeds", "1"]) == 2
    assert "go with --run or --estimate" in capsys.readouterr().err


def test_a_shared_training_keeps_its_actors_and_a_fresh_clone_evaluates_it_without_retraining(tmp_path):
    # fig6 and fig7 share the seed-0 training.  A sweep of fig6 alone (--only fig6) keeps the actors,
    # since the packaged experiments share the trial; in a fresh clone (runs/ empty) fig7 is then
    # evaluated from the committed actors and curve, not trained again.
    exps_dir = tiny_experiments(tmp_path, names=("fig6", "fig7"))
    shared = planmod.shared_trials(make_plan(load_experiments(exps_dir), "quick"))
    assert shared == {"default-tbh-ddpg-s1-seed0-e2"}
    only_fig6 = make_plan([e for e in load_experiments(exps_dir) if e.experiment == "fig6"], "quick")
    assert [w["shared"] for w in missing_work(only_fig6, tmp_path)] == [False]  # fig6 alone shares nothing
    (work,) = missing_work(only_fig6, tmp_path, shared=shared)
    assert work["shared"] is True
    runs = tmp_path / "runs"
    assert trial.run_trial(work, tmp_path, runs, report=None)["training"] == "trained"
    tid = work["trial_id"]
    committed = planmod.results_dir(tmp_path, "fig6", tid) / "actors.pt"
    assert committed.read_bytes() == (runs / tid / "actors.pt").read_bytes()

    fresh = tmp_path / "fresh-runs"  # another clone: nothing trained there
    (work,) = missing_work(make_plan(load_experiments(exps_dir), "quick"), tmp_path, shared=shared)
    assert [e["experiment"] for e in work["evals"]] == ["fig7"]
    out = trial.run_trial(work, tmp_path, fresh, report=None)
    assert out["training"] == "restored from the committed results"
    assert (fresh / tid / "actors.pt").read_bytes() == committed.read_bytes()
    doc = json.loads((planmod.results_dir(tmp_path, "fig7", tid) / "eval.json").read_text())
    assert doc["dims"] == json.loads((committed.parent / "eval.json").read_text())["dims"]
    assert doc["training_wall_s"] > 0  # the committed curve's wall_s column
    # without the committed curve there is nothing to restore from: False, and nothing written
    assert not trial.restore_committed(tmp_path, "default-tbh-ddpg-s1-seed9-e2", tmp_path / "r9", 2)
    assert not (tmp_path / "r9").exists()
