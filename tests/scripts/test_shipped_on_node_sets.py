"""scripts/shipped_on_node_sets.py: the shipped planner on Fig. 11's node sets, beside the committed trials."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).parents[2]
spec = importlib.util.spec_from_file_location("shipped_on_node_sets", ROOT / "scripts" / "shipped_on_node_sets.py")
script = importlib.util.module_from_spec(spec)
spec.loader.exec_module(script)


def test_the_row_holds_the_trial_s_references_and_the_shipped_planner_on_the_same_episodes(tmp_path, monkeypatch):
    # the 3-node set: the references come from the committed trial's eval.json as they are, and the
    # shipped planner's reward is what evaluate_policy gives on the same scenario, episodes and seed
    from hdrl_planner.config import load_config
    from hdrl_planner.layouts import builtin_scenario_dict, node_count_scenario_dict
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.learning.learned import LearnedPolicy, default_model_path
    from hdrl_planner.reproduce.plan import NODE_SET_SEED
    from hdrl_planner.scenario import scenario_from_dict

    monkeypatch.setattr(script, "COUNTS", (3,))
    out = tmp_path / "rows.json"
    assert script.main(["--json", str(out)]) == 0
    (row,) = json.loads(out.read_text())["rows"]
    ev = json.loads((ROOT / "docs/results/reproduce/fig11/default-tbh-ddpg-s1n3-seed0-e1500/eval.json").read_text())
    got = ev["settings"][0]
    assert (row["nodes"], row["episodes"], row["retrained_reward"], row["greedy_reward"], row["oracle_reward"]) == (
        3, ev["eval_episodes"], got["learned"]["reward"]["mean"], got["greedy"]["reward"]["mean"],
        got["oracle"]["reward"]["mean"])
    cfg = load_config()
    sc = scenario_from_dict(node_count_scenario_dict(builtin_scenario_dict("1"), 3, NODE_SET_SEED), "n3", cfg)
    want = evaluate_policy(LearnedPolicy.load(default_model_path(), cfg.agent), sc, cfg, ev["eval_episodes"],
                           ev["eval_seed"])
    assert row["shipped_reward"] == want["reward"]["mean"] and sc.num_nodes == 3


def test_a_missing_trial_is_named(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(script, "ROOT", tmp_path)
    assert script.main(["--json", str(tmp_path / "rows.json")]) == 1
    assert "default-tbh-ddpg-s1n3-seed0-e1500/eval.json is missing" in capsys.readouterr().err
    assert not (tmp_path / "rows.json").exists()
