"""A sweep runs the code it started with: the first trial of a process imports every module a
trial may run (``reproduce.trial.load_trial_code``), so that an edit of the working tree during a
sweep of many hours cannot reach it through a module imported late (its evaluation, after training)."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap


def _in_a_fresh_process(code: str) -> dict:
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.splitlines()[-1])


def test_the_evaluation_s_modules_are_loaded_before_the_first_trial_runs():
    got = _in_a_fresh_process("""
        import json, sys
        from hdrl_planner.reproduce.trial import load_trial_code
        before = set(sys.modules)
        loaded = load_trial_code()
        print(json.dumps({"loaded": loaded, "new": sorted(set(sys.modules) - before), "again": load_trial_code()}))
    """)
    # what a trial imports only at its evaluation, hours into the sweep: the evaluation, the
    # reference policies (greedy, oracle), the reward ceiling, the layouts
    for module in ("hdrl_planner.learning.evaluate", "hdrl_planner.policies", "hdrl_planner.oracle",
                   "hdrl_planner.bounds", "hdrl_planner.learning.learned", "hdrl_planner.learning.actors_file",
                   "hdrl_planner.learning.train", "iot_field.reward_split"):
        assert module in got["new"], module
    assert set(got["loaded"]) <= set(got["new"])
    # the ROS side is no trial's code, and a second call loads nothing
    ours = [m for m in got["new"] if m.split(".")[0] in ("hdrl_planner", "hdrl_interfaces", "uav_sim", "iot_field")]
    assert not [m for m in ours if ".ros." in m or m.endswith(".node")]
    assert got["again"] == []


def test_a_module_edited_after_the_load_is_not_read_again(tmp_path):
    # the process keeps the module it loaded: a later import of it (as a trial's evaluation does)
    # gets the loaded one, even though the file now says something else
    pkg = tmp_path / "edited_pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "late.py").write_text("VERSION = 1\n")
    got = _in_a_fresh_process(f"""
        import importlib, json, pathlib, sys
        sys.path.insert(0, {str(tmp_path)!r})
        from hdrl_planner.reproduce import trial
        trial.TRIAL_PACKAGES = ("edited_pkg",)
        trial.load_trial_code()
        pathlib.Path({str(pkg / "late.py")!r}).write_text("VERSION = 2\\n")
        from edited_pkg.late import VERSION
        print(json.dumps({{"version": VERSION}}))
    """)
    assert got == {"version": 1}
