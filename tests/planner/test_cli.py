"""The ``hdrl`` command line: the main contracts run as a user would (subprocess, ``.venv/bin/hdrl``);
further cases call :func:`hdrl_planner.cli.main` in-process (each subprocess pays the CLI's start-up)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from hdrl_planner.cli import main

HDRL = Path(sys.executable).with_name("hdrl")
REQUIRED = {"reward": float, "collected_mb": float, "lost_mb": float, "remaining_mb": float, "initial_mb": float,
            "generated_mb": float, "collisions": int, "landed": bool, "crashed": bool, "flight_periods": int,
            "slots": int, "energy_left": float, "per_node_collected_mb": list}


def hdrl(*args, timeout=120):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([str(HDRL), *map(str, args)], capture_output=True, text=True, timeout=timeout, env=env)


def run_main(capsys, *args):
    """In-process: (exit status, stdout, stderr).  An uncaught exception fails the test (no traceback rule)."""
    code = main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


def _check_summary(s, nodes):
    assert set(REQUIRED) <= set(s)
    for key, typ in REQUIRED.items():
        if typ is float:
            assert isinstance(s[key], (int, float)) and not isinstance(s[key], bool), key
        else:
            assert type(s[key]) is typ, key
    assert len(s["per_node_collected_mb"]) == nodes
    assert all(isinstance(v, (int, float)) for v in s["per_node_collected_mb"])
    assert math.isclose(sum(s["per_node_collected_mb"]), s["collected_mb"], rel_tol=1e-9)
    assert math.isclose(s["initial_mb"] + s["generated_mb"], s["collected_mb"] + s["remaining_mb"] + s["lost_mb"],
                        rel_tol=1e-9)


def test_episode_json_greedy():
    r = hdrl("episode", "--scenario", 1, "--policy", "greedy", "--seed", 0, "--json")
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stdout.splitlines() if ln.strip()]
    assert len(lines) == 1  # exactly one JSON object, nothing else on stdout
    s = json.loads(lines[0])
    assert isinstance(s, dict)
    _check_summary(s, 7)
    assert s["initial_mb"] == 230.0 and s["seed"] == 0 and s["scenario"] == "scenario-1"
    assert s["landed"] and not s["crashed"] and s["collisions"] == 0


def test_episode_scenario_path(write_yaml, small_data):
    path = write_yaml(small_data, "mine.yaml")
    r = hdrl("episode", "--scenario", path, "--policy", "hover", "--seed", 1, "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    _check_summary(s, 2)
    assert s["scenario"] == "small" and s["initial_mb"] == 30.0  # 10 + 20 Mb
    assert s["crashed"] and s["flight_periods"] == 90


def test_episode_text_output(capsys, write_yaml, small_data):
    code, out, _ = run_main(capsys, "episode", "--scenario", write_yaml(small_data, "mine.yaml"), "--policy", "hover")
    assert code == 0 and "mission summary: small seed 0" in out and "CRASHED" in out


def test_episode_set_override_changes_the_run(capsys):
    # E_max 40 with hover: 40 periods of cost 1, 160 slots
    code, out, _ = run_main(capsys, "episode", "--policy", "hover", "--set", "uav.energy_max=40", "--json")
    assert code == 0
    s = json.loads(out)
    assert s["flight_periods"] == 40 and s["slots"] == 160


def test_validate_good_scenario(write_yaml, small_data):
    r = hdrl("validate", write_yaml(small_data, "good.yaml"))
    assert r.returncode == 0 and r.stdout.strip() == "ok"


def test_validate_good_config(capsys, write_yaml):
    code, out, _ = run_main(capsys, "validate", write_yaml({"uav": {"energy_max": 80}}, "cfg.yaml"))
    assert code == 0 and out.strip() == "ok"


def test_validate_bad_scenario_prints_each_problem(write_yaml, small_data):
    small_data["iot_nodes"][0]["cell"] = [2, 2]  # on the C cell
    small_data["iot_nodes"][1]["data_mb"] = -3
    path = write_yaml(small_data, "bad.yaml")
    r = hdrl("validate", path)
    assert r.returncode == 1
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 2
    assert any(str(path) in ln and "iot_nodes[0].cell" in ln and "not a free" in ln for ln in lines)
    assert any(str(path) in ln and "iot_nodes[1].data_mb" in ln and "negative" in ln for ln in lines)
    assert "Traceback" not in r.stderr


def test_validate_a_folder_checks_each_file_by_its_kind(capsys, tmp_path, small_data):
    import yaml

    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "a.yaml").write_text(yaml.safe_dump(small_data))
    (folder / "cfg.yml").write_text(yaml.safe_dump({"uav": {"energy_max": 80}}))
    (folder / "notes.txt").write_text("not YAML: not looked at")
    code, out, _ = run_main(capsys, "validate", str(folder))
    assert code == 0 and out.strip() == "ok: 2 files"
    bad = dict(small_data, iot_nodes=[{"cell": [2, 2], "data_mb": 1}])  # on the C cell
    (folder / "b.yaml").write_text(yaml.safe_dump(bad))
    (folder / "c.yaml").write_text("uav: {energy_max: -1}\n")
    code, out, _ = run_main(capsys, "validate", str(folder))
    lines = out.strip().splitlines()
    assert code == 1 and len(lines) == 2
    assert lines[0].startswith(f"{folder / 'b.yaml'}: iot_nodes[0].cell") and "not a free" in lines[0]
    assert lines[1].startswith(f"{folder / 'c.yaml'}: uav.energy_max") and "negative" in lines[1]
    empty = tmp_path / "empty"
    empty.mkdir()
    code, out, _ = run_main(capsys, "validate", str(empty))
    assert code == 1 and out.strip() == f"{empty}: no YAML files (*.yaml, *.yml) in this folder"


def test_validate_bad_config(capsys, write_yaml):
    path = write_yaml({"uav": {"energy_max": -1, "typo": 2}}, "badcfg.yaml")
    code, out, _ = run_main(capsys, "validate", path)
    assert code == 1
    assert any(str(path) in ln and "uav.energy_max" in ln and "negative" in ln for ln in out.splitlines())
    assert any(str(path) in ln and "uav.typo" in ln and "unknown key" in ln for ln in out.splitlines())


def test_validate_an_experiment_file(capsys, tmp_path):
    import yaml

    from hdrl_planner.reproduce.spec import EXPERIMENTS_DIR

    data = yaml.safe_load((EXPERIMENTS_DIR / "fig9.yaml").read_text())
    good = tmp_path / "fig9.yaml"
    good.write_text(yaml.safe_dump(data))
    code, out, _ = run_main(capsys, "validate", str(good))
    assert code == 0 and out.strip() == "ok"
    # checked as an experiment, not as a config: its own problems, each naming the file and the field
    data["train"]["scenarios"] = ["layouts/missing.yaml"]
    data["train"]["typo"] = 1
    good.write_text(yaml.safe_dump(data))
    code, out, _ = run_main(capsys, "validate", str(good))
    assert code == 1
    assert f"{good}: train.typo: unknown key" in out
    assert out.count(str(good)) == len(out.splitlines())  # every line names the file


def test_bad_set_value_exits_2_without_traceback():
    r = hdrl("episode", "--policy", "hover", "--set", "uav.energy_max=-5")
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert r.stderr.startswith("error:") and "uav.energy_max" in r.stderr and "negative" in r.stderr
    assert r.stdout == ""


@pytest.mark.parametrize("args,words", [
    (["--set", "uav.energy_max=abc"], ["uav.energy_max", "expected a number"]),
    (["--set", "uav.energy_max"], ["KEY=VALUE"]),
    (["--set", "channel.bandwith_hz=1"], ["channel.bandwith_hz", "unknown key"]),
    (["--scenario", "/nonexistent/s.yaml"], ["/nonexistent/s.yaml", "cannot read"]),
])
def test_user_mistakes_exit_2(capsys, args, words):
    code, out, err = run_main(capsys, "episode", "--policy", "hover", *args)
    assert code == 2
    assert err.startswith("error:")
    assert all(w in err for w in words), err


def test_plot_episode_writes_png(tmp_path):
    out = tmp_path / "plots" / "ep.png"
    r = hdrl("plot-episode", "--scenario", 2, "--policy", "hover", "--seed", 0, "--out", out)
    assert r.returncode == 0, r.stderr
    assert str(out) in r.stdout
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(data) > 20_000  # a 16 x 5 inch figure at 110 dpi with three panels


@pytest.mark.parametrize("args,message", [
    (["episode", "--seed", "-1"], "--seed: must be at least 0, got -1"),
    (["eval", "--episodes", "0"], "--episodes: must be at least 1, got 0"),
    (["train", "--episodes", "-3"], "--episodes: must be at least 1, got -3"),
    (["train", "--checkpoint-every", "0"], "--checkpoint-every: must be at least 1, got 0"),
    (["train", "--seed", "x"], "--seed: expected an integer, got 'x'"),
])
def test_bad_counts_are_usage_errors(capsys, tmp_path, args, message):
    from hdrl_planner.cli import main

    with pytest.raises(SystemExit) as exc:
        main(args + (["--out", str(tmp_path / "run")] if args[0] == "train" else []))
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_json_output_never_holds_nan_or_infinity(capsys):
    # growth 1e308 overflowed the generated and lost totals to inf ('"lost_mb": Infinity' is not
    # JSON, issue 8): the CLI writes null for any non-finite number, and the config range of
    # field.growth_mb now refuses the value before an episode runs
    from hdrl_planner.cli import json_text, main

    assert json_text({"a": float("inf"), "b": [1.5, float("nan")], "c": {"d": -float("inf")}}) == (
        '{"a": null, "b": [1.5, null], "c": {"d": null}}')
    assert main(["episode", "--policy", "hover", "--set", "field.growth_mb=1.0e+308", "--json"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == ("error: --set field.growth_mb=1.0e+308: field.growth_mb: out of range [0, 10000] Mb per slot, "
                   "got 1e+308\n")
