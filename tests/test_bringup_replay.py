"""``hdrl bringup`` end to end, and ``hdrl bag replay`` of what it recorded.

* a full-speed greedy mission (recorder, uav_sim, iot_field, planner: four processes) exits 0, prints
  the summary, and its bag holds every topic of the graph with counts that fit the mission -- the
  planner's own /clock, mission/*, uav/cmd/* and iot_field/cmd/* included (the planner waits for the
  recorder: ``extra_subscribers`` = 1);
* ``hdrl bag replay RUN --json`` recomputes exactly the JSON of ``hdrl episode --json`` (direct
  backend) from the recorded topics alone, ``--plot`` draws the Fig. 7 row (PNG) from them, and the
  trajectory / per-slot data equal the in-process EpisodeTrace;
* Ctrl-C during a real-time mission: exit 130 within a bound, bag closed, no process left;
* the shipped learned policy flies a mission through the graph, bit for bit the direct run.

ROS_DOMAIN_ID 33..35 (this file's share of 31..39), loopback-only discovery, temporary ROS_LOG_DIR,
every process in its own group and killed at teardown.
"""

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
from ros_helpers.fixtures import LineReader, group_members, pid_alive

from hdrl_planner.cli import fmt_summary
from hdrl_planner.learning.default_model import DEFAULT_MODEL
from hdrl_planner.cli import main as hdrl_main

pytestmark = [pytest.mark.slow, pytest.mark.ros]

HDRL = [sys.executable, "-c", "import sys; from hdrl_planner.cli import main; sys.exit(main())"]
DOMAIN_GREEDY, DOMAIN_SIGINT, DOMAIN_LEARNED = 33, 34, 35
MODEL = Path(__file__).resolve().parents[1] / "src/hdrl_planner/hdrl_planner/models" / DEFAULT_MODEL
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
BRINGUP_TIMEOUT = 120  # s; a full-speed mission takes ~15 s on the loaded 2-core machine


def ros_environ(domain: int, log_dir: Path) -> dict[str, str]:
    assert domain in range(31, 40), "this file's tests use ROS_DOMAIN_ID 31..39"
    log_dir.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k != "HDRL_DISCOVERY_RANGE"}
    env.update(ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", ROS_DOMAIN_ID=str(domain), ROS_LOG_DIR=str(log_dir),
               MPLBACKEND="Agg", PYTHONUNBUFFERED="1")
    return env


def supervised_pids(text: str) -> dict[str, int]:
    """{label: pid} from bringup's "supervisor: up: recorder (pid 1), uav_sim (pid 2), ..." line."""
    m = re.search(r"supervisor: up: (.*?); logs in", text)
    assert m, text
    return {name: int(pid) for name, pid in re.findall(r"(\w+) \(pid (\d+)\)", m.group(1))}


def assert_no_orphans(pids, timeout: float = 5.0) -> None:
    """None of ``pids`` alive, and nothing left in their process groups (each child leads its own)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and any(pid_alive(p) or group_members(p) for p in pids):
        time.sleep(0.05)
    left = {p: group_members(p) for p in pids if pid_alive(p) or group_members(p)}
    assert not left, f"processes left behind: {left}"


def kill_group(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def bringup(run_dir: Path, domain: int, *args: str) -> subprocess.CompletedProcess:
    """``hdrl bringup ... --run-dir RUN_DIR --quiet`` as a subprocess in its own process group."""
    cmd = [*HDRL, "bringup", *args, "--run-dir", str(run_dir), "--quiet", "--domain-id", str(domain)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            env=ros_environ(domain, run_dir.parent / "ros_log_bringup"))
    try:
        out, err = proc.communicate(timeout=BRINGUP_TIMEOUT)
    except subprocess.TimeoutExpired:
        kill_group(proc)
        out, err = proc.communicate()
        pytest.fail(f"hdrl bringup did not finish within {BRINGUP_TIMEOUT} s:\n{out}\n{err}")
    finally:
        kill_group(proc)
    result = subprocess.CompletedProcess(cmd, proc.returncode, out, err)
    assert_no_orphans([proc.pid, *supervised_pids(err).values()])
    return result


def direct_summary(policy: str, seed: int = 0) -> dict:
    from hdrl_planner.config import load_config
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.policies import make_policy
    from hdrl_planner.runner import run_episode
    from hdrl_planner.scenario import load_scenario

    cfg = load_config()
    return run_episode(MissionSim(load_scenario(1, cfg), cfg), make_policy(policy), seed)


def expected_counts(summary: dict, slots_per_period: int = 4) -> dict[str, int]:
    """Messages per topic of one episode of ``summary`` (every command, reply, view and tick)."""
    p, s = summary["flight_periods"], summary["slots"]
    return {
        "/uav/cmd/reset": 1, "/uav/cmd/fly": p, "/uav/state": 1 + p, "/uav/error": 0,
        "/uav/pose": 1 + p, "/uav/battery": 1 + p, "/uav/status": 1 + p,
        "/iot_field/cmd/reset": 1, "/iot_field/episode": 1, "/iot_field/cmd/split": s, "/iot_field/slot": s,
        "/iot_field/slot_channel": s, "/iot_field/error": 0,
        "/iot_field/remaining_mb": 1 + s, "/iot_field/collected_mb": 1 + s, "/iot_field/lost_mb": 1 + s,
        "/iot_field/jammer_map": 1, "/iot_field/jammer_layer": 1, "/iot_field/sinr_map": 1, "/iot_field/sinr_db": 1,
        "/mission/episode": 1, "/mission/period": p, "/mission/summary": 1,
        # reset, the start of every period, every further slot, the end
        "/clock": 2 + p + s - s // slots_per_period,
    }


# ---- the greedy mission -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def greedy_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("bringup") / "run"
    t0 = time.monotonic()
    result = bringup(run, DOMAIN_GREEDY, "--scenario", "1", "--policy", "greedy", "--seed", "0",
                     "--real-time-factor", "0")
    return run, result, time.monotonic() - t0


def test_bringup_exits_0_and_prints_the_summary(greedy_run):
    run, result, elapsed = greedy_run
    assert result.returncode == 0, result.stderr
    assert result.stdout == fmt_summary(direct_summary("greedy")) + "\n"
    assert f"bag: {run / 'bag'}" in result.stderr
    assert elapsed < BRINGUP_TIMEOUT


def test_bag_holds_the_whole_mission(greedy_run, capsys):
    from hdrl_planner.ros import topics as T

    run, result, _ = greedy_run
    assert result.returncode == 0, result.stderr
    assert hdrl_main(["bag", "info", str(run), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    counts = {t["name"]: t["message_count"] for t in info["topics"]}
    assert set(counts) == {"/" + t.name.lstrip("/") for t in T.TOPICS}
    want = direct_summary("greedy")
    expected = expected_counts(want)
    got = {k: counts[k] for k in expected}
    assert got == expected
    assert counts["/uav/cmd/fly"] == want["flight_periods"] and counts["/iot_field/slot"] == want["slots"]
    # greedy reads the first slot's channel of every period: one begin_slot per period with slots
    assert counts["/iot_field/cmd/begin_slot"] == want["slots"] // 4
    assert counts["/uav/path"] >= 1 and counts["/iot_field/markers"] >= 1


def test_bringup_makes_the_planner_wait_for_the_recorder(tmp_path):
    from hdrl_planner.cli import build_parser
    from hdrl_planner.ros.cli_infra import bringup_specs, bringup_values

    def planner_params(*extra: str) -> str:
        args = build_parser().parse_args(["bringup", "--run-dir", str(tmp_path), *extra])
        specs = bringup_specs(bringup_values(args), tmp_path, record=not args.no_record)
        assert [s.name for s in specs][-1] == "planner" and ("recorder" in [s.name for s in specs]) != args.no_record
        return " ".join(specs[-1].cmd)

    assert "-p extra_subscribers:=1" in planner_params()
    assert "-p extra_subscribers:=0" in planner_params("--no-record")
    assert "-p linger_s:=2.5" in planner_params("--linger-s", "2.5")
    assert "linger_s" not in planner_params()  # the params file's value (planner.yaml) applies


def test_bag_replay_json_equals_hdrl_episode(greedy_run, capsys):
    run, result, _ = greedy_run
    assert result.returncode == 0, result.stderr
    assert hdrl_main(["episode", "--scenario", "1", "--policy", "greedy", "--seed", "0", "--json"]) == 0
    direct = json.loads(capsys.readouterr().out)
    # `hdrl episode` annotates the mission summary with the scenario's ceiling; the bag holds the summary
    assert direct.pop("ceiling") > direct["reward"] and direct.pop("reward_fraction_of_ceiling") < 1.0
    assert hdrl_main(["bag", "replay", str(run), "--json"]) == 0
    replayed = capsys.readouterr()
    assert replayed.out == json.dumps(direct) + "\n"  # exactly one JSON object, bit for bit
    assert "matches the recorded mission/summary exactly" in replayed.err


def test_bag_replay_plot_from_recorded_topics(greedy_run, tmp_path, capsys):
    import numpy as np

    from hdrl_planner.bag.replay import replay_trace
    from hdrl_planner.config import load_config
    from hdrl_planner.mission import MissionSim
    from hdrl_planner.policies import make_policy
    from hdrl_planner.runner import EpisodeTrace, run_episode
    from hdrl_planner.scenario import load_scenario

    run, result, _ = greedy_run
    assert result.returncode == 0, result.stderr
    out = tmp_path / "replay.png"
    assert hdrl_main(["bag", "replay", str(run), "--plot", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith(fmt_summary(direct_summary("greedy")) + "\n")
    assert "replay: recomputed summary matches the recorded mission/summary exactly" in text
    assert f"wrote {out}" in text
    assert out.read_bytes()[:8] == PNG_MAGIC and out.stat().st_size > 10_000
    # what was drawn is exactly the in-process episode's trace
    cfg = load_config()
    trace = EpisodeTrace()
    run_episode(MissionSim(load_scenario(1, cfg), cfg), make_policy("greedy"), 0, trace)
    want, got = trace.arrays(), replay_trace(run).arrays()
    for key in ("cells", "cumulative_collected_mb", "bandwidth_ratio"):
        assert got[key].shape == want[key].shape and np.array_equal(got[key], want[key]), key


def test_bag_replay_of_a_bag_without_a_mission_fails_clearly(tmp_path, capsys):
    from rosbags.rosbag2 import StoragePlugin, Writer

    with Writer(tmp_path / "bag", version=9, storage_plugin=StoragePlugin.MCAP):
        pass
    assert hdrl_main(["bag", "replay", str(tmp_path), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "no recorded mission" in captured.err and "mission/episode" in captured.err


# ---- Ctrl-C --------------------------------------------------------------------------------------
def test_ctrl_c_stops_everything_with_130(tmp_path):
    run = tmp_path / "run"
    cmd = [*HDRL, "bringup", "--scenario", "1", "--policy", "greedy", "--seed", "0", "--real-time-factor", "1",
           "--run-dir", str(run), "--quiet", "--domain-id", str(DOMAIN_SIGINT)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
                            env=ros_environ(DOMAIN_SIGINT, tmp_path / "ros_log"))
    reader = LineReader(proc)
    pids: dict[str, int] = {}
    try:
        up = reader.wait_for(r"supervisor: up: .*planner \(pid \d+\)", timeout=60)
        assert up, reader.text()
        pids = supervised_pids(up.string)
        assert set(pids) == {"recorder", "uav_sim", "iot_field", "planner"}
        log = run / "logs" / "planner.log"
        deadline = time.monotonic() + 30
        while not (log.is_file() and "mission: scenario-1" in log.read_text()):  # past the discovery wait
            assert time.monotonic() < deadline and proc.poll() is None, reader.text()
            time.sleep(0.1)
        time.sleep(1.5)  # the mission is flying (real time: ~85 s)
        assert proc.poll() is None, reader.text()
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)  # what Ctrl-C does: the terminal signals bringup's group only
        rc = proc.wait(timeout=30)
        elapsed = time.monotonic() - t0
        reader.wait_for(r"$^", timeout=2)  # drain the rest of the output
    finally:
        kill_group(proc)
    assert rc == 130, reader.text()
    assert elapsed < 20, f"bringup took {elapsed:.1f} s to stop"
    assert "supervisor: interrupted, all nodes stopped" in reader.text()
    assert_no_orphans([proc.pid, *pids.values()])
    # the recorder was stopped cleanly: the bag is readable and holds the mission's start
    from hdrl_planner.bag.info import bag_info

    counts = {t["name"]: t["message_count"] for t in bag_info(run)["topics"]}
    assert counts["/mission/episode"] == 1 and counts["/mission/summary"] == 0 and counts["/uav/cmd/fly"] >= 1


# ---- the learned policy --------------------------------------------------------------------------
def test_learned_policy_mission_through_the_graph_equals_direct(tmp_path, capsys):
    if not MODEL.is_file():
        pytest.skip(f"the shipped model {MODEL} is not there (yet)")
    from hdrl_planner.envs import make_sim
    from hdrl_planner.learning.agents import LearnedPolicy
    from hdrl_planner.runner import run_episode

    run = tmp_path / "run"
    result = bringup(run, DOMAIN_LEARNED, "--scenario", "1", "--policy", "learned", "--seed", "0",
                     "--real-time-factor", "0")
    assert result.returncode == 0, result.stderr
    want = run_episode(make_sim(1), LearnedPolicy.load(MODEL), 0)
    assert want["landed"] or want["crashed"]
    assert result.stdout == fmt_summary(want) + "\n"
    assert hdrl_main(["bag", "replay", str(run), "--json"]) == 0
    replayed = capsys.readouterr()
    assert replayed.out == json.dumps(want) + "\n"  # the recomputed summary, bit for bit
    assert "matches the recorded mission/summary exactly" in replayed.err  # and the planner's own
