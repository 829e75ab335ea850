"""The convergence rule and moving average of scripts/make_results.py, on hand-made curves."""

import importlib.util
import json
from pathlib import Path

import numpy as np

spec = importlib.util.spec_from_file_location("make_results", Path(__file__).parents[2] / "scripts" / "make_results.py")
make_results = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_results)


def test_moving_average_is_trailing_and_shorter_at_the_start():
    # window 2 over [1, 3, 5, 7]: [1/1, (1+3)/2, (3+5)/2, (5+7)/2]
    np.testing.assert_allclose(make_results.moving_average(np.array([1.0, 3, 5, 7]), 2), [1, 2, 4, 6])


def test_convergence_episode_is_the_first_after_which_the_average_stays_close():
    # window 1 (the average is the curve itself): final 100; within 5 % means 95..105.
    # Episode values: 0, 50, 96, 80, 99, 101, 100 -> the last excursion outside is episode 4 (80),
    # so convergence is at episode 5.
    r = np.array([0.0, 50, 96, 80, 99, 101, 100])
    assert make_results.convergence_episode(r, window=1, tol=0.05) == 5


def test_a_curve_inside_the_band_from_the_start_converges_at_episode_1():
    assert make_results.convergence_episode(np.full(10, -3.0), window=3) == 1


def _script(name):
    s = importlib.util.spec_from_file_location(name, Path(__file__).parents[2] / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(s)
    s.loader.exec_module(mod)
    return mod


def test_learner_report_markdown_is_computed_from_the_json():
    mod = _script("make_learner_report")
    ev = {k: {"reward": 1000.0 + int(k), "landed": 1.0, "collisions": 0.0, "ceiling": 1082.1} for k in "123"}
    ev2 = {k: {"reward": 1002.0 + int(k), "landed": 0.5, "collisions": 1.0, "ceiling": 1082.1} for k in "123"}
    report = {"episodes": 5, "seed": 1, "references": {"greedy": {"1": 1.0, "2": 2.0, "3": 3.0}},
              "presets": {"default": [
                  {"run": "a", "episodes": 600, "final_ma100": 900.0, "converged_episode": 321, "eval": ev},
                  {"run": "b", "episodes": 600, "final_ma100": 910.0, "converged_episode": None, "eval": ev2}]}}
    md = mod.markdown(report)
    # S1 mean +- std of 1001 and 1003 = 1002 +- 1; the second run's landed rate 50 %, 'not yet' converged
    assert "**1002.0 +- 1.0**" in md and "| b | 600 | 910.0 | not yet |" in md and "50%" in md
    assert "| ceiling | 1082.1 | 1082.1 | 1082.1 |" in md


def test_planner_comparison_markdown():
    mod = _script("compare_planners")
    row = {"reward_mean": 990.0, "reward_std": 1.0, "per_episode": [990.0], "landed_rate": 1.0,
           "collisions_mean": 0.0, "ceiling": 1082.1}
    md = mod.markdown({"episodes": 1, "seed": 3, "layouts": {"scenario 1": {"greedy": row, "oracle": row}}})
    assert "| scenario 1 | 1082.1 | 990.0 (100% / 0.0) | 990.0 (100% / 0.0) |" in md


def test_layout_sweep_judges_each_criterion_by_hand():
    from hdrl_planner.layouts import generalisation_misses

    mod = _script("layout_sweep")
    # 960 vs greedy 950 and oracle 1000: 960 >= 950 and 960 >= 0.95 * 1000 = 950, so nothing missed;
    # 949 misses both; a landed rate of 0.8 or one collision is a crash whatever the reward.
    assert generalisation_misses(960.0, 950.0, 1000.0, 1.0, 0.0) == []
    assert generalisation_misses(1013.6999999999989, 1013.6999999999991, 1000.0, 1.0, 0.0) == []  # a tie (summation order)
    assert generalisation_misses(949.0, 950.0, 1000.0, 1.0, 0.0) == ["below greedy", "below 95% oracle"]
    assert generalisation_misses(1200.0, 950.0, 1000.0, 0.8, 0.0) == ["crash"]
    assert generalisation_misses(1200.0, 950.0, 1000.0, 1.0, 0.2) == ["crash"]
    rows = [{"reward": 960.0, "misses": []}, {"reward": 940.0, "misses": ["below greedy", "below 95% oracle"]},
            {"reward": 1000.0, "misses": ["crash", "below greedy"]}]
    # greedy passed by row 1 only; the oracle share by rows 1 and 3; no crash in rows 1 and 2; mean 2900 / 3
    assert mod.tally(rows) == {"layouts": 3, "at_least_greedy": 1, "at_least_oracle_share": 2, "no_crash": 2,
                               "mean_reward": 2900.0 / 3}


def test_layout_sweep_of_greedy_ties_its_own_reference(tmp_path, capsys):
    # Greedy is deterministic given the seeds, so flown as the planner it scores exactly its reference:
    # never below greedy, and the proxy (greedy's options with greedy's split) is the same planner.
    mod = _script("layout_sweep")
    out = tmp_path / "sweep.json"
    assert mod.main(["--policy", "greedy", "--limit", "1", "--episodes", "1", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    row = data["rows"][0]
    assert row["layout"] == "generator 555000" and row["reward"] == row["greedy"]
    assert "below greedy" not in row["misses"] and data["counts"]["at_least_greedy"] == 1
    assert mod.main(["--policy", "nope"]) == 2 and "unknown policy 'nope'" in capsys.readouterr().err


def test_planner_comparison_only_models_keeps_the_other_columns(tmp_path, monkeypatch):
    # --only-models flies the --model planners alone and keeps every other column of --out: a fake
    # greedy row survives as it was, the model's column is what evaluate_policy gives on the same
    # seeds, and a file recorded with other episodes is refused with its name.
    import sys

    import pytest

    from hdrl_planner.config import load_config
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.learning.evaluate import evaluate_policy
    from hdrl_planner.learning.learned import default_model_path
    from hdrl_planner.scenario import load_scenario

    mod = _script("compare_planners")
    cfg = load_config()
    sc = load_scenario("3", cfg)
    monkeypatch.setattr(mod, "layouts", lambda count, cfg: [("scenario 3", sc)])
    fake = {"reward_mean": 1.0, "reward_std": 0.0, "per_episode": [1.0], "landed_rate": 1.0, "collisions_mean": 0.0,
            "ceiling": 1082.1}
    out, md = tmp_path / "cmp.json", tmp_path / "cmp.md"
    out.write_text(json.dumps({"episodes": 1, "seed": 7, "layouts": {"scenario 3": {"greedy": fake}}}))
    argv = ["compare_planners.py", "--only-models", "--model", f"M={default_model_path()}", "--episodes", "1",
            "--seed", "7", "--out", str(out), "--md", str(md)]
    monkeypatch.setattr(sys, "argv", argv)
    assert mod.main() == 0
    row = json.loads(out.read_text())["layouts"]["scenario 3"]
    assert list(row) == ["greedy", "M"] and row["greedy"] == fake
    want = evaluate_policy(LearnedPolicy.load(default_model_path()), sc, cfg, 1, 7)
    assert row["M"]["per_episode"] == want["per_episode_reward"]
    monkeypatch.setattr(sys, "argv", argv[:-6] + ["--episodes", "2", "--seed", "7", "--out", str(out), "--md", str(md)])
    with pytest.raises(SystemExit, match="cmp.json: recorded with 1 episodes and seed 7"):
        mod.main()
