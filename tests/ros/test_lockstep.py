"""Lockstep through real node processes: uav_sim and iot_field as separate OS processes.

* whole episodes through the ROS graph equal the in-process MissionSim bit for bit (3 scenarios x
  3 seeds x hover/random, one greedy, one step-by-step trace);
* ``hdrl episode --backend ros --json`` prints exactly what ``--backend direct`` prints;
* the planner node flies a mission (3 processes), publishes /clock at the real_time_factor pace and
  the mission summary, and exits 0;
* a node that dies or stops answering fails the step within step_timeout_s, naming it, and leaves
  no process behind.

ROS_DOMAIN_ID 12, loopback-only discovery, a temporary ROS_LOG_DIR (fixture ``lockstep_env``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hdrl_planner.config import load_config
from hdrl_planner.mission import MissionSim
from hdrl_planner.policies import make_policy
from hdrl_planner.runner import run_episode
from hdrl_planner.scenario import load_scenario

ROS_DOMAIN = 12  # this file's ROS_DOMAIN_ID (the lockstep/node tests own 11..19)
REPO = Path(__file__).resolve().parents[2]
HDRL = [sys.executable, "-c", "import sys; from hdrl_planner.cli import main; sys.exit(main())"]

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def lockstep_env(tmp_path_factory):
    """Module-wide: ROS_DOMAIN_ID 12, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, a temporary ROS_LOG_DIR."""
    log_dir = tmp_path_factory.mktemp("ros_log")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        mp.delenv("HDRL_DISCOVERY_RANGE", raising=False)
        mp.setenv("ROS_DOMAIN_ID", str(ROS_DOMAIN))
        mp.setenv("ROS_LOG_DIR", str(log_dir))
        yield {"domain": ROS_DOMAIN, "log_dir": log_dir}


def pid_alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


def group_alive(pgid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[2]) == pgid and fields[0] != "Z":
                out.append(int(entry.name))
    return out


def assert_no_orphans(pids, timeout=5.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and any(pid_alive(p) or group_alive(p) for p in pids):
        time.sleep(0.05)
    left = [p for p in pids if pid_alive(p) or group_alive(p)]
    assert not left, f"processes left behind: {left}"


@pytest.fixture
def spawned(lockstep_env):
    """spawned(scenario, **options) -> a RosMissionSim over node processes; all closed at teardown."""
    from hdrl_planner.ros.lockstep import make_ros_sim

    sims = []

    def make(scenario=1, **options):
        sim = make_ros_sim(scenario, load_config(), domain_id=lockstep_env["domain"], **options)
        sims.append(sim)
        return sim

    try:
        yield make
    finally:
        pids = []
        for sim in sims:
            if sim.supervisor is not None:
                pids += list(sim.supervisor.pids().values())
            sim.close()
        assert_no_orphans(pids)


def direct_summary(scenario, policy, seed):
    cfg = load_config()
    return run_episode(MissionSim(load_scenario(scenario, cfg), cfg), make_policy(policy), seed)


# ---- bit for bit ---------------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", [1, 2, 3])
def test_lockstep_equals_in_process_bit_for_bit(spawned, scenario):
    sim = spawned(scenario)
    assert sim.supervisor.alive("uav_sim") and sim.supervisor.alive("iot_field")
    for seed in (0, 1, 2):
        for policy in ("hover", "random"):
            got = run_episode(sim, make_policy(policy), seed)
            want = direct_summary(scenario, policy, seed)
            assert json.dumps(got) == json.dumps(want), (scenario, policy, seed)
    assert got["slots"] > 0


def test_lockstep_trace_and_greedy_equal_in_process(spawned):
    from test_ros_nodes import assert_identical, trace_episode

    sim = spawned(1)
    cfg = load_config()
    direct = MissionSim(load_scenario(1, cfg), cfg)
    assert_identical(trace_episode(sim, make_policy("random"), 7), trace_episode(direct, make_policy("random"), 7))
    got = run_episode(sim, make_policy("greedy"), 4)
    assert json.dumps(got) == json.dumps(direct_summary(1, "greedy", 4))
    assert got["landed"] and got["collected_mb"] > 0


def test_training_over_ros_equals_direct_training_bit_for_bit(lockstep_env, tmp_path):
    # The default preset with updates from the second episode on: over ROS the lower update and the
    # reward-aware labels run while the nodes answer (MissionSim.while_next_step); the episode rows
    # (rewards, update counts, mean critic losses) and the trained actors must equal the in-process run.
    import torch

    from hdrl_planner.learning.presets import preset_overrides
    from hdrl_planner.learning.train import TrainArgs, Trainer

    overrides = preset_overrides("default") + ["agent.upper.learning_starts=128", "agent.lower.learning_starts=128",
                                               "agent.expert_episodes=1", "agent.hidden_size=32"]
    rows, actors = {}, {}
    for backend in ("direct", "ros"):
        t = Trainer(TrainArgs(algo="tbh-ddpg", scenario="1", episodes=3, backend=backend, tensorboard=False),
                    load_config(overrides=overrides), tmp_path / backend)
        try:
            rows[backend] = [t.run_episode(e) for e in range(3)]
        finally:
            t.close()
        actors[backend] = [p.detach().clone() for p in list(t.agent.upper.actor.parameters())
                           + list(t.agent.lower.actor.parameters())]
    assert rows["ros"][-1]["lower_updates"] > 0 and rows["ros"][-1]["upper_updates"] > 0
    assert json.dumps(rows["ros"]) == json.dumps(rows["direct"])
    assert all(torch.equal(a, b) for a, b in zip(actors["ros"], actors["direct"]))


def test_cli_episode_ros_json_equals_direct(lockstep_env):
    # with config overrides (they reach the nodes as a config file) and the robustness variant on, so
    # that the CSI errors and residual interference are drawn in the node too
    args = ["episode", "--scenario", "2", "--policy", "greedy", "--seed", "5", "--json",
            "--set", "channel.delta_csi_db=2.0", "--set", "channel.delta_inf=0.5"]
    assert _episode_json_through_the_nodes_and_directly(args)["scenario"] == "scenario-2"


def _episode_json_through_the_nodes_and_directly(args: list[str]) -> dict:
    """``hdrl <args> --backend ros`` and ``--backend direct``: both exit 0 and print the same JSON (returned)."""
    ros = subprocess.run([*HDRL, *args, "--backend", "ros"], capture_output=True, text=True, timeout=120,
                         start_new_session=True)
    direct = subprocess.run([*HDRL, *args, "--backend", "direct"], capture_output=True, text=True, timeout=60)
    assert ros.returncode == 0, ros.stderr
    assert direct.returncode == 0, direct.stderr
    assert ros.stdout == direct.stdout
    return json.loads(ros.stdout)


def test_the_shipped_planner_flies_another_node_count_through_the_nodes_as_directly(lockstep_env, tmp_path):
    # the shipped model pools the nodes (models/README.md): on a 4-node generator layout it is
    # retargeted at the episode's reset, and the lockstep nodes' mission equals the in-process one
    import yaml

    from hdrl_planner.layouts import random_scenario_dict

    path = tmp_path / "four.yaml"
    path.write_text(yaml.safe_dump(random_scenario_dict(563001, num_nodes=4)))
    summary = _episode_json_through_the_nodes_and_directly(
        ["episode", "--scenario", str(path), "--policy", "learned", "--seed", "2", "--json"])
    assert len(summary["per_node_collected_mb"]) == 4 and summary["landed"]


# ---- the planner node ----------------------------------------------------------------------------
def test_planner_node_flies_a_mission_and_exits_0(lockstep_env, tmp_path):
    """uav_sim, iot_field and planner as three processes, and a listener subscribed to every lockstep
    and mission topic (like a bag recorder; the planner waits for it: extra_subscribers 1).

    The planner's summary equals the direct one, the listener got every command and reply (what a
    bag needs to recompute the summary), /clock advances 0.25 s per slot at the real_time_factor
    pace, and the planner exits 0."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from hdrl_planner.ros import topics as T
    from hdrl_planner.ros.protocol import read_record
    from hdrl_planner.ros.run import command_for
    from hdrl_planner.ros.supervisor import NodeSpec, Supervisor

    ns = f"/plan{os.getpid()}"
    common = ["--ros-args", "-r", f"__ns:={ns}", "-p", "scenario:=3"]
    sim_time = [*common, "-p", "use_sim_time:=true"]  # the simulator nodes follow the planner's /clock
    rtf = 30.0  # hover: 90 periods = 90 s sim time -> 3 s
    specs = [NodeSpec("uav_sim", command_for("uav_sim", "uav_sim_node", sim_time), ros_name=f"{ns}/uav_sim"),
             NodeSpec("iot_field", command_for("iot_field", "iot_field_node", sim_time), ros_name=f"{ns}/iot_field"),
             NodeSpec("planner", command_for("hdrl_planner", "planner", [
                 *common, "-p", "policy:=hover", "-p", "seed:=1", "-p", f"real_time_factor:={rtf}",
                 "-p", "extra_subscribers:=1"]), ros_name=f"{ns}/planner", may_exit=True)]
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ROS_DOMAIN, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("test_listener", namespace=ns, context=ctx)
    got: dict[str, list] = {}
    subs = {}
    for spec in T.TOPICS:
        if spec.role in ("command", "reply", "mission"):
            qos = T.EVENT_QOS if spec is T.CLOCK else spec.qos
            subs[spec.name] = node.create_subscription(
                spec.msg_type, spec.name, lambda m, k=spec.name: got.setdefault(k, []).append((time.monotonic(), m)),
                qos)
    sup = Supervisor(specs, tmp_path / "run", domain_id=ROS_DOMAIN, echo=False, sigint_timeout=3.0,
                     sigterm_timeout=2.0)
    try:
        sup.start(["uav_sim", "iot_field"])  # like bringup: recorder (here: the listener), sims, then planner
        deadline = time.monotonic() + 30
        while not all(subs[t.name].get_publisher_count() for t in T.TOPICS if t.role == "reply"):
            assert time.monotonic() < deadline, "the simulator nodes did not come up"
            _spin(node, 0.05)
            sup.check()
        _spin(node, 0.5)  # let the nodes' writers match our readers too (discovery is per direction)
        sup.start(["planner"])
        deadline = time.monotonic() + 60
        while not got.get(T.MISSION_SUMMARY.name):
            assert time.monotonic() < deadline, f"no mission/summary; planner: {sup.tail('planner')}"
            _spin(node, 0.05)
            sup.check()
        codes = sup.wait(["planner"], timeout=10)
        assert codes["planner"] == 0, sup.tail("planner")
        want = direct_summary(3, "hover", 1)
        summary = got[T.MISSION_SUMMARY.name][0][1].data
        assert summary == json.dumps(want)
        _spin(node, 0.3)
        # every command and reply of the mission was received, in order
        assert len(got[T.UAV_CMD_FLY.name]) == len(got[T.UAV_STATE.name]) - 1 == want["flight_periods"]
        assert len(got[T.FIELD_CMD_SPLIT.name]) == len(got[T.FIELD_SLOT.name]) == want["slots"]
        assert len(got[T.MISSION_PERIOD.name]) == want["flight_periods"]
        last = read_record(got[T.FIELD_SLOT.name][-1][1])[1]
        assert float(last["collected_total_mb"].sum()) == want["collected_mb"]
        assert read_record(got[T.MISSION_PERIOD.name][-1][1])[1]["reward_total"] == want["reward"]
        setup = json.loads(got[T.MISSION_EPISODE.name][0][1].data)
        assert setup["seed"] == 1 and setup["scenario"]["name"] == "scenario-3"
        from hdrl_planner.ros.replay_summary import summaries_from_messages

        recorded = sorted(((t, f"{ns}/{k}", m) for k, v in got.items() for t, m in v), key=lambda x: x[0])
        assert summaries_from_messages([(k, m) for _, k, m in recorded]) == [want]
        # /clock: every slot start, in order, paced
        clocks = [(t, m.clock.sec * 10**9 + m.clock.nanosec) for t, m in got[T.CLOCK.name]]
        wall, sim_ns = np.array([c[0] for c in clocks]), np.array([c[1] for c in clocks])
        assert np.all(np.diff(sim_ns) >= 0) and sim_ns[0] == 0 and sim_ns[-1] == want["flight_periods"] * 10**9
        assert set(np.diff(np.unique(sim_ns))) == {250_000_000}
        assert wall[-1] - wall[0] >= 0.9 * want["flight_periods"] / rtf, "not paced at the real_time_factor"
    finally:
        pids = list(sup.pids().values())
        codes = sup.stop()
        ex = _executors.pop(id(node), None)
        if ex is not None:
            ex.shutdown()
        node.destroy_node()
        ctx.try_shutdown()
        assert_no_orphans(pids)
    assert codes == {"uav_sim": 0, "iot_field": 0, "planner": 0}  # SIGINT: a clean shutdown


_executors = {}


def _spin(node, seconds):
    from rclpy.executors import SingleThreadedExecutor

    ex = _executors.get(id(node))
    if ex is None:
        ex = _executors[id(node)] = SingleThreadedExecutor(context=node.context)
        ex.add_node(node)
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        ex.spin_once(timeout_sec=min(left, 0.05))


# ---- failures ------------------------------------------------------------------------------------
@pytest.mark.parametrize("mirror", ["field", "all"])
def test_killed_iot_field_fails_the_step_naming_it_and_leaves_no_orphans(spawned, mirror):
    """mirror "field": the next flight waits for the splits' replies and names their slot;
    mirror "all" (nothing awaited): the next flight checks the node processes and names itself."""
    from hdrl_planner.ros.proxies import LockstepError

    sim = spawned(1, step_timeout_s=2.0, mirror=mirror)
    pids = sim.supervisor.pids()
    sim.reset(0)
    policy = make_policy("random")
    policy.reset(sim, 0)
    for _ in range(10):  # ten flight periods, then kill the field node mid-period
        sim.flight_step(policy.option(sim))
        for _m in range(2 if _ == 9 else 4):
            sim.slot_step(policy.split(sim))
    sim._settle()  # the replies so far are in
    os.kill(pids["iot_field"], signal.SIGKILL)
    t0 = time.monotonic()
    while sim.supervisor.alive("iot_field"):  # gone (mirror "all" looks at the processes once per period)
        assert time.monotonic() - t0 < 2.0
        time.sleep(0.005)
    with pytest.raises(LockstepError) as err:  # the splits go out unanswered; the next flight waits for them
        for _m in range(2):
            sim.slot_step(policy.split(sim))
        sim.flight_step(policy.option(sim))
    elapsed = time.monotonic() - t0
    msg = str(err.value)
    assert "iot_field" in msg and ("SIGKILL" in msg or "did not answer" in msg), msg
    assert ("slot 3 of period 10" if mirror == "field" else "starting the flight of period 11") in msg, msg
    assert elapsed < 2.0 + 1.0, f"took {elapsed:.2f} s"
    sim.close()
    assert_no_orphans(list(pids.values()))


def test_nodes_shut_down_cleanly_on_sigint_and_sigterm(spawned):
    """close() stops the nodes with SIGINT (exit 0, no escalation); SIGTERM also ends a node with 0,
    and the next step then fails naming it."""
    from hdrl_planner.ros.proxies import LockstepError

    sim = spawned(3, step_timeout_s=3.0)
    run_episode(sim, make_policy("random"), 0)
    pid = sim.supervisor.pids()["uav_sim"]
    os.kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + 5
    while sim.supervisor.alive("uav_sim"):
        assert time.monotonic() < deadline, "uav_sim ignored SIGTERM"
        time.sleep(0.02)
    assert sim.supervisor.children["uav_sim"].popen.returncode == 0
    with pytest.raises(LockstepError, match=r"node 'uav_sim' exited early with exit code 0"):
        sim.reset(1)
    sup = sim.supervisor
    sim.close()
    assert sup.children["iot_field"].stop_signal == "SIGINT" and sup.returncodes["iot_field"] == 0


@pytest.mark.parametrize("mirror", ["field", "all"])
def test_stopped_uav_sim_times_out_naming_it(spawned, mirror):
    """mirror "field" waits for the flight of period 2 at once; "all" flies it with the mirror and
    checks its reply at the flight of period 4 (one period behind)."""
    from hdrl_planner.ros.proxies import LockstepError

    sim = spawned(2, step_timeout_s=1.0, mirror=mirror)
    pid = sim.supervisor.pids()["uav_sim"]
    sim.reset(3)
    sim.flight_step(4)
    for _ in range(4):
        sim.slot_step(np.full(sim.num_nodes, sim.bandwidth_hz / sim.num_nodes))
    sim._settle()  # the replies so far are in (mirror "all" does not wait for them by itself)
    os.kill(pid, signal.SIGSTOP)  # alive but silent
    try:
        if mirror == "all":
            for _ in range(2):  # periods 2 and 3: not waited for
                sim.flight_step(4)
                for _m in range(4):
                    sim.slot_step(np.full(sim.num_nodes, sim.bandwidth_hz / sim.num_nodes))
        t0 = time.monotonic()
        with pytest.raises(LockstepError, match=r"uav_sim did not answer the flight of period 2 within 1 s"):
            sim.flight_step(4)
        assert 0.9 <= time.monotonic() - t0 < 2.0
    finally:
        os.kill(pid, signal.SIGCONT)


def test_no_nodes_fails_startup_with_a_clear_error(lockstep_env):
    from hdrl_planner.ros.lockstep import make_ros_sim
    from hdrl_planner.ros.proxies import LockstepError

    t0 = time.monotonic()
    with pytest.raises(LockstepError, match=r"iot_field, uav_sim not up after 0.5 s"):
        make_ros_sim(1, load_config(), spawn=False, namespace="/nobody_here", domain_id=ROS_DOMAIN,
                     startup_timeout_s=0.5)
    assert time.monotonic() - t0 < 5.0
