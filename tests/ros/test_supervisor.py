"""The process supervisor: readiness in the ROS graph, early exits, clean shutdown, no orphans."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hdrl_planner.ros import ros_env
from hdrl_planner.ros.supervisor import (NodeExitedError, NodeNotReadyError, NodeSpec, Supervisor,
                                         make_run_dir)

from helpers import HELPERS, REPO, LineReader, group_members, pid_alive, talker_cmd

ROS_TEST_DOMAIN = 21
SUPERVISE = HELPERS / "supervise.py"


def assert_all_gone(pids, timeout=5.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and any(pid_alive(p) for p in pids):
        time.sleep(0.05)
    assert not [p for p in pids if pid_alive(p)], "processes left behind"


# ---- no ROS needed --------------------------------------------------------------------------
def test_ros_env_defaults_to_loopback_keeps_the_users_range_and_sets_domain(tmp_path):
    env = {"ROS_DOMAIN_ID": "7"}  # discovery range unset: LOCALHOST
    ros_env(23, tmp_path / "logs", env)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert env["ROS_DOMAIN_ID"] == "23"
    assert env["ROS_LOG_DIR"] == str(tmp_path / "logs") and (tmp_path / "logs").is_dir()
    assert ros_env(env={"ROS_AUTOMATIC_DISCOVERY_RANGE": ""})["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    # a user's setting is respected (only the env is computed here: no node runs with SUBNET)
    assert ros_env(env={"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"})["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert ros_env(env={"ROS_AUTOMATIC_DISCOVERY_RANGE": "off"})["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "OFF"
    assert ros_env(env={"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "HDRL_DISCOVERY_RANGE": "SUBNET"})[
        "ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"  # the ROS variable wins over the old opt-in
    assert ros_env(env={"HDRL_DISCOVERY_RANGE": "subnet"})["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    with pytest.raises(ValueError, match="HDRL_DISCOVERY_RANGE"):
        ros_env(env={"HDRL_DISCOVERY_RANGE": "everywhere"})
    with pytest.raises(ValueError, match="ROS_AUTOMATIC_DISCOVERY_RANGE must be one of"):
        ros_env(env={"ROS_AUTOMATIC_DISCOVERY_RANGE": "everywhere"})
    with pytest.raises(ValueError):
        ros_env(300, env={})


def test_child_env_and_specs(tmp_path, ros_env_vars, monkeypatch):
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE")  # unset: the children get LOCALHOST
    spec = NodeSpec("a", ["true"], env={"FOO": "1", "ROS_DOMAIN_ID": "99"})
    assert spec.ros_name == "/a" and NodeSpec("b", ["true"], ros_name="x").ros_name == "/x"
    assert NodeSpec("c", ["true"], ros_name=None).ros_name is None
    sup = Supervisor([spec], tmp_path, domain_id=ros_env_vars)
    env = sup.child_env(spec)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert env["ROS_DOMAIN_ID"] == str(ros_env_vars)
    assert env["ROS_LOG_DIR"] == str(tmp_path / "ros_log")
    assert env["FOO"] == "1" and env["PYTHONUNBUFFERED"] == "1"
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")  # a user's choice is kept (env only)
    assert sup.child_env(spec)["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    with pytest.raises(ValueError, match="two nodes"):
        Supervisor([spec, spec], tmp_path)
    with pytest.raises(ValueError):
        NodeSpec("bad/name", ["true"])


def test_make_run_dir_is_unique(tmp_path):
    a = make_run_dir(tmp_path, stamp="20260101-000000")
    b = make_run_dir(tmp_path, stamp="20260101-000000")
    assert a.name == "20260101-000000" and b.name == "20260101-000000-2"


def test_early_exit_while_waiting_names_the_node(tmp_path, ros_env_vars):
    specs = [NodeSpec("steady", talker_cmd("--no-ros"), ros_name=None),
             NodeSpec("crasher", talker_cmd("--no-ros", "--exit-after", "0.5", "--exit-code", "3"), ros_name=None)]
    with Supervisor(specs, tmp_path, domain_id=ros_env_vars, echo=False) as sup:
        pids = sup.pids()
        with pytest.raises(NodeExitedError) as info:
            sup.wait(["steady"], timeout=20)
    err = info.value
    assert err.name == "crasher" and err.returncode == 3
    assert "node 'crasher' exited early with exit code 3" in str(err)
    assert "exiting on purpose" in str(err)  # its last output lines are quoted
    assert str(tmp_path / "logs" / "crasher.log") in str(err)
    assert_all_gone(pids.values())


def test_exit_before_ready_is_reported(tmp_path, ros_env_vars):
    specs = [NodeSpec("crasher", talker_cmd("--no-ros", "--exit-after", "0", "--exit-code", "5"))]
    sup = Supervisor(specs, tmp_path, domain_id=ros_env_vars, echo=False, ready_timeout=20)
    t0 = time.monotonic()
    with pytest.raises(NodeExitedError, match=r"node 'crasher' exited early with exit code 5"):
        with sup:
            pass
    assert time.monotonic() - t0 < 15  # detected at once, not after the readiness timeout
    assert not pid_alive(sup.children["crasher"].pid)
    assert (tmp_path / "logs" / "crasher.log").read_text().strip().endswith("exiting on purpose")


def test_not_ready_names_the_missing_node(tmp_path, ros_env_vars):
    specs = [NodeSpec("ghost", talker_cmd("--no-ros"), ros_name="/never_there")]
    sup = Supervisor(specs, tmp_path, domain_id=ros_env_vars, echo=False, ready_timeout=1.5)
    with pytest.raises(NodeNotReadyError) as info:
        with sup:
            pass
    msg = str(info.value)
    assert "node 'ghost' did not come up within 1.5 s" in msg and "'/never_there' not in the graph" in msg
    assert "started (no ROS)" in msg
    assert not pid_alive(sup.children["ghost"].pid)


def test_stubborn_process_is_killed(tmp_path, ros_env_vars):
    specs = [NodeSpec("stubborn", talker_cmd("--no-ros", "--ignore-signals"), ros_name=None)]
    sup = Supervisor(specs, tmp_path, domain_id=ros_env_vars, echo=False, sigint_timeout=0.5,
                     sigterm_timeout=0.5)
    with sup:
        time.sleep(0.5)  # let it install its signal handlers
        pid = sup.pids()["stubborn"]
    assert sup.children["stubborn"].stop_signal == "SIGKILL"
    assert sup.returncodes["stubborn"] == -signal.SIGKILL
    assert not pid_alive(pid)


# ---- real ROS nodes -------------------------------------------------------------------------
@pytest.mark.slow
def test_two_nodes_come_up_and_stop_cleanly(tmp_path, ros_env_vars):
    specs = [NodeSpec("talker_a", talker_cmd("--name", "talker_a", "--count", "0", "--rate", "5",
                                             "--spawn-grandchild")),
             NodeSpec("talker_b", talker_cmd("--name", "talker_b", "--count", "0", "--rate", "5",
                                             "--topic", "/chatter_b", "--pose-topic", "/pose_b"))]
    with Supervisor(specs, tmp_path, domain_id=ros_env_vars, echo=False, ready_timeout=30) as sup:
        pids = sup.pids()
        assert {"/talker_a", "/talker_b"} <= sup.graph_node_names()
        # the graph shows a node once it exists, before its publishers and its "up" line: stopping
        # it then (a loaded machine) would test a half-started talker, so wait for both lines
        deadline = time.monotonic() + 30
        while not all(any(f"talker {n} up" in line for line in sup.tail(n)) for n in ("talker_a", "talker_b")):
            assert time.monotonic() < deadline, {n: sup.tail(n) for n in ("talker_a", "talker_b")}
            time.sleep(0.05)
        members = group_members(pids["talker_a"])
        assert len(members) == 2, members  # the talker and its grandchild, in the talker's own group
        assert all(os.getpgid(p) == p for p in pids.values())  # each node leads its own group
        assert os.getpgid(pids["talker_a"]) != os.getpgrp()
    assert {c.stop_signal for c in sup.children.values()} == {"SIGINT"}
    assert sup.returncodes == {"talker_a": 0, "talker_b": 0}
    assert_all_gone([*pids.values(), *members])
    assert not group_members(pids["talker_a"])
    assert "talker talker_b up" in (tmp_path / "logs" / "talker_b.log").read_text()
    assert (tmp_path / "ros_log").is_dir()


def _signal_state(pid: int) -> str:
    """SigBlk / SigIgn / SigCgt of a process (/proc/PID/status), for a failure message."""
    try:
        lines = Path(f"/proc/{pid}/status").read_text().splitlines()
    except OSError as exc:
        return str(exc)
    return ", ".join(line for line in lines if line.startswith(("SigBlk", "SigIgn", "SigCgt", "State")))


def _start_supervise(tmp_path, domain, *extra):
    proc = subprocess.Popen([sys.executable, str(SUPERVISE), str(tmp_path / "run"), str(domain), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)
    reader = LineReader(proc)
    m = reader.wait_for(r"^supervisor: up: (.*)$", timeout=40)
    if m is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        pytest.fail("supervisor did not come up:\n" + reader.text())
    return proc, {n: int(p) for n, p in re.findall(r"(\w+) \(pid (\d+)\)", m.group(1))}, reader


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_to_supervisor_stops_children_and_exits_130(tmp_path, ros_env_vars, sig):
    proc, pids, reader = _start_supervise(tmp_path, ros_env_vars, "--grandchild")
    try:
        assert set(pids) == {"talker_0", "talker_1"} and all(pid_alive(p) for p in pids.values())
        members = group_members(pids["talker_0"])
        assert len(members) == 2
        proc.send_signal(sig)
        # stop() may take sigint 3 s + sigterm 2 s + kill 5 s per stubborn child; 40 s leaves room on a loaded machine
        if not reader.wait_for("interrupted, all nodes stopped", timeout=40):
            os.kill(proc.pid, signal.SIGUSR1)  # faulthandler in supervise.py: where it is stuck
            time.sleep(1.0)
            pytest.fail(f"no stop after {sig.name}; supervisor signal state "
                        f"{_signal_state(proc.pid)}:\n" + reader.text())
        assert proc.wait(timeout=10) == 130, reader.text()
        assert_all_gone([*pids.values(), *members], timeout=2)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@pytest.mark.slow
def test_children_die_with_a_killed_supervisor(tmp_path, ros_env_vars):
    """PR_SET_PDEATHSIG: even SIGKILL on the supervisor leaves no node behind."""
    proc, pids, _ = _start_supervise(tmp_path, ros_env_vars, "--talkers", "1")
    try:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=5)
        # a hang guard, not a speed check: the child shuts rclpy down on its SIGTERM, which took over
        # 10 s once with two training processes and the suite sharing the 2 cores
        assert_all_gone(pids.values(), timeout=30)
    finally:
        for pid in pids.values():
            if pid_alive(pid):
                os.killpg(pid, signal.SIGKILL)


@pytest.mark.slow
def test_bringup_flies_one_mission_and_records_it(tmp_path, ros_env_vars):
    """`hdrl bringup`: recorder, uav_sim, iot_field, planner as processes; planner exits -> all stop."""
    from hdrl_planner.bag.reader import read_topic

    run = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "hdrl_planner.cli", "bringup", "--run-dir", str(run),
                             "--domain-id", str(ros_env_vars), "--real-time-factor", "0", "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    reader = LineReader(proc)
    try:
        m = reader.wait_for(r"^supervisor: up: (.*)$", timeout=60)
        assert m, reader.text()
        pids = [int(p) for p in re.findall(r"\(pid (\d+)\)", m.group(1))]
        assert len(pids) == 4
        assert reader.wait_for(r"^bag: ", timeout=90), reader.text()
        assert proc.wait(timeout=30) == 0, reader.text()
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert_all_gone(pids, timeout=2)
    assert {p.name for p in (run / "logs").iterdir()} == {"recorder.log", "uav_sim.log", "iot_field.log",
                                                         "planner.log"}
    assert "mission summary" in (run / "logs" / "planner.log").read_text()
    # Every node waited for the recorder (extra_subscribers 1: the planner on the graph, uav_sim and
    # iot_field on their own topics at the first reset), so the bag holds the whole mission: one
    # uav/state per period and the reset's, one uav/pose each too, and iot_field/slot records
    # (one per period with slots: the planner sends a period's splits in one command) holding every
    # slot of the summary.
    from hdrl_interfaces.records import read_record

    (_, summary), = read_topic(run, "/mission/summary")
    summary = json.loads(summary.data)
    assert len(read_topic(run, "/uav/state")) == len(read_topic(run, "/uav/pose")) == summary["flight_periods"] + 1
    assert sum(read_record(m)[1]["slots"] for _, m in read_topic(run, "/iot_field/slot")) == summary["slots"]
