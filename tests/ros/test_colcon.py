"""The colcon workspace (ros2_ws over ../src), the parameter files, and ``hdrl run`` resolution."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from hdrl_planner.cli import main as hdrl_main
from hdrl_planner.ros.run import EXECUTABLES, RunError, command_for, resolve

from helpers import REPO

ROS_TEST_DOMAIN = 25
PACKAGES = ("hdrl_interfaces", "uav_sim", "iot_field", "hdrl_planner")
VENV_BIN = Path(sys.executable).parent
WS = REPO / "ros2_ws"


def setup_py_console_scripts() -> dict[tuple[str, str], str]:
    """(package, executable) -> module:function from every src/<pkg>/setup.py (parsed, not run)."""
    out = {}
    for pkg in PACKAGES:
        tree = ast.parse((REPO / "src" / pkg / "setup.py").read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.keyword) and node.arg == "entry_points":
                scripts = ast.literal_eval(node.value)["console_scripts"]
                for line in scripts:
                    exe, target = (x.strip() for x in line.split("="))
                    out[(pkg, exe)] = target
    return out


def test_run_table_equals_setup_py_console_scripts():
    assert dict(EXECUTABLES) == setup_py_console_scripts()


def test_run_resolves_python_targets_without_an_install_space(monkeypatch, capsys):
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    r = resolve("uav_sim", "uav_sim_node")
    assert r.kind == "python" and r.target == "uav_sim.node:main"
    argv = command_for("hdrl_planner", "planner", ["--ros-args", "-p", "seed:=3"])
    assert argv[0] == sys.executable and argv[-3:] == ["--ros-args", "-p", "seed:=3"]
    assert "from hdrl_planner.ros.planner_node import main" in argv[2]

    assert hdrl_main(["run", "nope", "x"]) == 2
    err = capsys.readouterr().err
    assert "package 'nope' not found" in err and "uav_sim: uav_sim_node" in err and "hdrl_planner: planner" in err
    assert hdrl_main(["run", "uav_sim", "nope"]) == 2
    assert "no executable 'nope' in package 'uav_sim'; available: uav_sim_node" in capsys.readouterr().err
    with pytest.raises(RunError):
        resolve("iot_field", "planner")
    assert hdrl_main(["run", "--list"]) == 0
    assert "iot_field: iot_field_node" in capsys.readouterr().out


def test_run_prefers_the_ament_install_space_and_forwards_args(tmp_path):
    prefix = tmp_path / "install" / "uav_sim"
    (prefix / "share" / "ament_index" / "resource_index" / "packages").mkdir(parents=True)
    (prefix / "share" / "ament_index" / "resource_index" / "packages" / "uav_sim").write_text("")
    exe = prefix / "lib" / "uav_sim" / "uav_sim_node"
    exe.parent.mkdir(parents=True)
    exe.write_text('#!/bin/sh\necho "fake node: $0 $* range=$ROS_AUTOMATIC_DISCOVERY_RANGE"\n')
    exe.chmod(0o755)
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "HDRL_DISCOVERY_RANGE")}
    env["AMENT_PREFIX_PATH"] = str(prefix)  # discovery range unset: `hdrl run` gives the node LOCALHOST
    r = resolve("uav_sim", "uav_sim_node", env)
    assert r.kind == "ament" and r.target == str(exe)
    assert resolve("iot_field", "iot_field_node", env).kind == "python"  # not in that prefix
    out = subprocess.run([str(VENV_BIN / "hdrl"), "run", "uav_sim", "uav_sim_node", "--ros-args", "-p",
                          "scenario:='2'", "--", "extra"], env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == (f"fake node: {exe} --ros-args -p scenario:='2' -- extra range=LOCALHOST")


def test_ros2_ws_layout_and_parameter_files():
    assert (WS / "src").resolve() == (REPO / "src").resolve()
    files = {name: yaml.safe_load((WS / "config" / f"{name}.yaml").read_text())
             for name in ("uav_sim", "iot_field", "planner")}
    params = {}
    for name, data in files.items():
        assert list(data) == [name], f"{name}.yaml must hold exactly the node '{name}'"
        params[name] = data[name]["ros__parameters"]
    shared = ("scenario", "config")
    assert len({tuple(p.get(k) for k in shared) for p in params.values()}) == 1, "shared keys differ"
    assert isinstance(params["planner"]["scenario"], str)  # "1", a string parameter
    # every key is a parameter the node declares (read from the node sources)
    sources = {"uav_sim": REPO / "src/uav_sim/uav_sim/node.py",
               "iot_field": REPO / "src/iot_field/iot_field/node.py",
               "planner": REPO / "src/hdrl_planner/hdrl_planner/ros/planner_node.py"}
    common = (REPO / "src/hdrl_interfaces/hdrl_interfaces/runtime.py").read_text()
    mission = set(re.findall(r'declare(?:_string_array)?\(node, "(\w+)"', common))
    assert {"scenario", "config", "overrides"} <= mission
    for name, src in sources.items():
        if not src.exists():
            continue
        declared = mission | set(re.findall(r'declare\(self, "(\w+)"', src.read_text()))
        assert set(params[name]) <= declared, (name, set(params[name]) - declared)


def test_package_lint_files_are_identical():
    """src/<pkg>/test/test_package_lint.py (what `colcon test` runs) is one file in four copies."""
    copies = {pkg: (REPO / "src" / pkg / "test" / "test_package_lint.py").read_text() for pkg in PACKAGES}
    assert len(set(copies.values())) == 1, "edit src/hdrl_planner/test/test_package_lint.py and copy it"


def sourced_env(install: Path) -> dict[str, str]:
    out = subprocess.run(["bash", "-c", f"source '{install}/setup.bash' && env -0"], capture_output=True,
                         check=True, env={**os.environ, "PATH": f"{VENV_BIN}{os.pathsep}{os.environ['PATH']}"})
    return dict(item.split("=", 1) for item in out.stdout.decode().split("\0") if "=" in item)


@pytest.mark.slow
def test_colcon_build_and_run_the_built_graph(tmp_path, ros_env_vars):
    from hdrl_planner.ros.cli_infra import bringup_specs
    from hdrl_planner.ros.supervisor import Supervisor

    build, install, log = tmp_path / "build", tmp_path / "install", tmp_path / "log"
    env = {**os.environ, "PATH": f"{VENV_BIN}{os.pathsep}{os.environ['PATH']}"}
    env.pop("AMENT_PREFIX_PATH", None)
    in_ws_before = {d: (WS / d).exists() for d in ("build", "install", "log")}
    res = subprocess.run([str(VENV_BIN / "colcon"), "--log-base", str(log), "build", "--base-paths", "src",
                          "--build-base", str(build), "--install-base", str(install)],
                         cwd=WS, env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Summary: 4 packages finished" in res.stdout
    assert {d: (WS / d).exists() for d in in_ws_before} == in_ws_before  # nothing written into ros2_ws
    assert not list((REPO / "src").glob("*/build")) and not list((REPO / "src").glob("*/*.egg-info"))
    for (pkg, exe) in EXECUTABLES:
        path = install / pkg / "lib" / pkg / exe
        assert path.is_file() and os.access(path, os.X_OK), path
    for pkg in PACKAGES:
        assert (install / pkg / "share" / "ament_index" / "resource_index" / "packages" / pkg).is_file()
        assert (install / pkg / "share" / pkg / "package.xml").is_file()
    assert (install / "hdrl_interfaces" / "share" / "hdrl_interfaces" / "scenarios" / "scenario_1.yaml").is_file()
    assert (install / "hdrl_interfaces" / "share" / "hdrl_interfaces" / "config" / "default.yaml").is_file()
    assert (install / "hdrl_planner" / "share" / "hdrl_planner" / "launch" / "bringup.launch.py").is_file()
    for label, pkg in (("uav_sim", "uav_sim"), ("iot_field", "iot_field"), ("planner", "hdrl_planner")):
        installed = install / pkg / "share" / pkg / "config" / f"{label}.yaml"
        assert installed.read_text() == (WS / "config" / f"{label}.yaml").read_text(), installed

    # colcon test runs every package's test/ (the ament-style lint), 3 tests each, 4 packages
    res = subprocess.run([str(VENV_BIN / "colcon"), "--log-base", str(log), "test", "--base-paths", "src",
                          "--build-base", str(build), "--install-base", str(install)],
                         cwd=WS, env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    res = subprocess.run([str(VENV_BIN / "colcon"), "test-result", "--test-result-base", str(build)],
                         cwd=WS, env=env, capture_output=True, text=True, timeout=60)
    assert "Summary: 12 tests, 0 errors, 0 failures, 0 skipped" in res.stdout, res.stdout + res.stderr

    senv = sourced_env(install)
    for pkg in PACKAGES:
        assert str(install / pkg) in senv["AMENT_PREFIX_PATH"].split(os.pathsep)
    where = subprocess.run([sys.executable, "-c", "import hdrl_planner, uav_sim, iot_field, hdrl_interfaces; "
                            "print(hdrl_planner.__file__, uav_sim.__file__, iot_field.__file__, "
                            "hdrl_interfaces.__file__)"],
                           env=senv, capture_output=True, text=True, check=True).stdout.split()
    assert all(p.startswith(str(install)) for p in where), where  # the built code, not the source tree
    for (pkg, exe) in EXECUTABLES:  # `hdrl run` now resolves to the install space, like `ros2 run`
        r = resolve(pkg, exe, senv)
        assert r.kind == "ament" and r.target == str(install / pkg / "lib" / pkg / exe)
    from hdrl_planner.ros.graph import params_file  # and the parameter files to share/<pkg>/config

    assert params_file("planner", env=senv) == install / "hdrl_planner" / "share" / "hdrl_planner" / "config" / "planner.yaml"

    # run the built executables: the whole graph, as `hdrl bringup` does, one mission
    present = [(pkg, exe) for (pkg, exe), target in EXECUTABLES.items()
               if (REPO / "src" / pkg / (target.split(":")[0].replace(".", "/") + ".py")).exists()]
    if len(present) < 3:
        pytest.skip(f"node modules not written yet: built ones present {present}")
    values = {"scenario": "1", "seed": 0, "policy": "greedy", "real_time_factor": 0.0}
    with pytest.MonkeyPatch.context() as mp:  # as if install/setup.bash were sourced
        mp.setenv("AMENT_PREFIX_PATH", senv["AMENT_PREFIX_PATH"])
        specs = bringup_specs(values, tmp_path / "run", record=True, params_dir=WS / "config")
    nodes = [s for s in specs if s.name != "recorder"]
    assert all(s.cmd[0].startswith(str(install)) for s in nodes), [s.cmd for s in nodes]
    for s in specs:
        s.env = {"AMENT_PREFIX_PATH": senv["AMENT_PREFIX_PATH"], "PYTHONPATH": senv.get("PYTHONPATH", "")}
    with Supervisor(specs, tmp_path / "run", domain_id=ros_env_vars, echo=False, ready_timeout=40) as sup:
        codes = sup.wait(["planner"], timeout=60)
    assert codes == {"planner": 0}, sup.tail("planner")
    assert "mission summary" in (tmp_path / "run" / "logs" / "planner.log").read_text()
    # the recorder (python -m, PYTHONPATH of the install space) recorded the nodes' topics (the
    # planner's own ones only if it matched the planner in time: see test_supervisor's bringup test)
    from hdrl_planner.bag.info import bag_info

    counts = {t["name"]: t["message_count"] for t in bag_info(tmp_path / "run")["topics"]}
    assert counts["/uav/pose"] > 0 and counts["/iot_field/slot"] > 0 and "/mission/summary" in counts
