"""``hdrl eval`` flies greedy and the oracle on the same evaluation episodes as the planner it
evaluates (``--references``), and says by how much and in how many episodes the planner beats them."""

from __future__ import annotations

import json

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
