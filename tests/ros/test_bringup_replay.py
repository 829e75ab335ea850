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

from hdrl_planner.cli import fmt_summary
from hdrl_planner.learning.default_model import DEFAULT_MODEL
from hdrl_planner.cli import main as hdrl_main

from helpers import LineReader, group_members, pid_alive

pytestmark = pytest.mark.slow

HDRL = [sys.executable, "-c", "import sys; from hdrl_planner.cli import main; sys.exit(main())"]
DOMAIN_GREEDY, DOMAIN_SIGINT, DOMAIN_LEARNED, DOMAIN_MIRROR = 33, 34, 35, 36
MODEL = Path(__file__).resolve().parents[2] / "src/hdrl_planner/hdrl_planner/models" / DEFAULT_MODEL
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
    """Messages per topic of one episode of ``summary`` (every command, reply, view and tick), flown
    as fast as possible: one begin_slot, one split record and their replies per period with slots."""
    p, s = summary["flight_periods"], summary["slots"]
    periods_with_slots = s // slots_per_period
    return {
        "/uav/cmd/reset": 1, "/uav/cmd/fly": p, "/uav/state": 1 + p, "/uav/error": 0,
        "/uav/pose": 1 + p, "/uav/battery": 1 + p, "/uav/status": 1 + p,
        "/iot_field/cmd/reset": 1, "/iot_field/episode": 1, "/iot_field/cmd/split": periods_with_slots,
        "/iot_field/slot": periods_with_slots, "/iot_field/slot_channel": periods_with_slots, "/iot_field/error": 0,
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
    assert counts["/uav/cmd/fly"] == want["flight_periods"] and counts["/iot_field/slot"] == want["slots"] // 4
    # one begin_slot per period with slots (its channels come in one record)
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
    assert "-p mirror:='none'" in planner_params("--mirror", "none") and "mirror" not in planner_params()


@pytest.mark.parametrize("mirror", ["none", "all"])
def test_bringup_with_another_mirror_flies_the_same_mission(tmp_path, mirror):
    """The planner node's other mirror modes (every reply awaited and taken; the nodes run beside
    the planner and are checked one period behind) fly the same greedy mission, bit for bit."""
    result = bringup(tmp_path / "run", DOMAIN_MIRROR, "--scenario", "1", "--policy", "greedy", "--seed", "0",
                     "--real-time-factor", "0", "--mirror", mirror)
    assert result.returncode == 0, result.stderr
    assert result.stdout == fmt_summary(direct_summary("greedy")) + "\n"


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


def _bringup_in_flight(tmp_path, run, domain: int, real_time_factor: str):
    """Start ``hdrl bringup`` (greedy, scenario 1, seed 0) and return (proc, reader, pids) once the
    supervisor is up and the planner has started the mission (past the discovery wait); the process
    group is killed if it never gets there."""
    cmd = [*HDRL, "bringup", "--scenario", "1", "--policy", "greedy", "--seed", "0", "--real-time-factor",
           real_time_factor, "--run-dir", str(run), "--quiet", "--domain-id", str(domain)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
                            env=ros_environ(domain, tmp_path / "ros_log"))
    reader = LineReader(proc)
    try:
        up = reader.wait_for(r"supervisor: up: .*planner \(pid \d+\)", timeout=60)
        assert up, reader.text()
        log = run / "logs" / "planner.log"
        deadline = time.monotonic() + 30
        while not (log.is_file() and "mission: scenario-1" in log.read_text()):
            assert time.monotonic() < deadline and proc.poll() is None, reader.text()
            time.sleep(0.1)
    except BaseException:
        kill_group(proc)
        raise
    return proc, reader, supervised_pids(up.string)


# ---- Ctrl-C --------------------------------------------------------------------------------------
def test_ctrl_c_stops_everything_with_130(tmp_path):
    run = tmp_path / "run"
    proc, reader, pids = _bringup_in_flight(tmp_path, run, DOMAIN_SIGINT, "1")
    try:
        assert set(pids) == {"recorder", "uav_sim", "iot_field", "planner"}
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
    # the planner's log names the model the shipped planner picked for scenario 1's 7 nodes
    assert f"mission: scenario-1, policy learned ({MODEL}), seed 0" in (run / "logs" / "planner.log").read_text()


# ---- several and aborted episodes in one bag -------------------------------------------------------
def test_replay_of_several_and_aborted_episodes_says_what_is_there(greedy_run, tmp_path, capsys):
    """The greedy bag's mission, then the same mission again as another session's, cut before its
    11th flight: the replay gives the first episode's summary and names the aborted one exactly."""
    from dataclasses import replace

    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from hdrl_planner.bag.reader import iter_messages
    from hdrl_planner.bag.replay import mission_topics
    from hdrl_planner.ros.replay_summary import ReplayError, summaries_from_messages

    run, result, _ = greedy_run
    assert result.returncode == 0, result.stderr
    ts = get_typestore(Stores.ROS2_JAZZY)
    first = list(iter_messages(run, ["/" + t for t in mission_topics()]))

    def as_session(m, session: int):
        if m.topic == "/mission/episode":
            return replace(m.msg, data=json.dumps({**json.loads(m.msg.data), "session": session}))
        if m.topic == "/mission/summary":
            return m.msg
        data = m.msg.data.copy()
        data[0] = session
        return replace(m.msg, data=data)

    fly_index = [i for i, m in enumerate(first) if m.topic == "/uav/cmd/fly"]
    # everything the graph did before the 11th flight command: the commands and their replies (the
    # replies to the 10th period's splits may be recorded after that command: the planner sends the
    # splits without waiting and the next flight before it awaits their replies)
    eleventh = int(first[fly_index[10]].msg.data[1])
    before = first[:fly_index[10]] + [m for m in first[fly_index[10]:] if m.topic == "/iot_field/slot"
                                      and int(m.msg.data[1]) < eleventh]
    second = [(m.topic, as_session(m, 7)) for m in before if m.topic != "/mission/summary"]
    want = direct_summary("greedy")
    whole_again = [(m.topic, as_session(m, 7)) for m in first]
    assert summaries_from_messages([(m.topic, m.msg) for m in first] + whole_again) == [want, want]

    # a recording that stops while the 10th period's split reply is on the way: it holds the 10th
    # period's split command (its four slots) and the 11th flight (command and reply), not the reply
    def period(m) -> int:  # the record header's 0-based flight period (-1: reset, mission/episode)
        return -1 if m.topic == "/mission/episode" else int(m.msg.data[3])

    in_flight = [(m.topic, as_session(m, 9)) for m in first if m.topic != "/mission/summary" and (
        period(m) < 9 or (period(m) == 9 and m.topic != "/iot_field/slot")
        or (period(m) == 10 and m.topic in ("/uav/cmd/fly", "/uav/state")))]
    cut: list = []
    assert summaries_from_messages(in_flight, cut) == []
    assert [(c.flight_periods, c.reason) for c in cut] == [
        (9, "the recording ends in flight period 10, after 0 of its 4 slots")]
    # ... but a later split answered (the 11th period's first), recorded after those missing ones, is a gap
    later = [m for m in first if m.topic in ("/iot_field/cmd/split", "/iot_field/slot") and period(m) == 10]
    gap = in_flight + [(m.topic, as_session(m, 9)) for m in later if int(m.msg.data[4]) == 0]
    with pytest.raises(ReplayError, match=r"episode seed 0: split seq \[\d+\] has no recorded iot_field/slot"):
        summaries_from_messages(gap, [])

    bag = tmp_path / "bag"
    offset = first[-1].timestamp - first[0].timestamp + 1_000_000_000
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {t: w.add_connection(t, m.msgtype, typestore=ts) for t, m in {m.topic: m for m in first}.items()}
        for m in first:
            w.write(conns[m.topic], m.timestamp, m.raw)
        for (topic, msg), m in zip(second, first):
            w.write(conns[topic], m.timestamp + offset, bytes(ts.serialize_cdr(msg, m.msgtype)))
    direct = json.loads(json.dumps(want))
    assert hdrl_main(["bag", "replay", str(bag), "--json"]) == 0
    out, err = capsys.readouterr()
    assert out == json.dumps(direct) + "\n"
    assert err.splitlines() == [
        "replay: episode 1 (seed 0) is incomplete: the recording ends after 10 flight periods, before the mission does",
        "replay: the bag holds 2 episodes, 1 complete; this is complete episode 0",
        "replay: recomputed summary matches the recorded mission/summary exactly"]


# ---- two graphs on one domain ----------------------------------------------------------------------
DOMAIN_TWO, DOMAIN_KILL, DOMAIN_FULL = 36, 38, 39


def test_two_bringups_on_one_domain_both_complete_with_their_own_bags(tmp_path, capsys):
    """Started together on one ROS_DOMAIN_ID: one keeps it, the other moves to a free domain; both
    missions finish and each bag replays exactly to its own in-process result."""
    seeds = (0, 5)
    runs = [tmp_path / f"run{s}" for s in seeds]
    procs = []
    try:
        for run, seed in zip(runs, seeds):
            cmd = [*HDRL, "bringup", "--scenario", "1", "--policy", "greedy", "--seed", str(seed), "--real-time-factor",
                   "0", "--run-dir", str(run), "--quiet", "--domain-id", str(DOMAIN_TWO)]
            procs.append(subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                          start_new_session=True, env=ros_environ(DOMAIN_TWO, tmp_path / "ros_log")))
        outs = [p.communicate(timeout=BRINGUP_TIMEOUT) for p in procs]
    finally:
        for p in procs:
            kill_group(p)
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0, err
        assert_no_orphans([p.pid, *supervised_pids(err).values()])
    moved = [err for _, err in outs if "is in use by another hdrl bringup" in err]
    assert len(moved) == 1, [err for _, err in outs]
    assert re.search(rf"bringup: ROS_DOMAIN_ID {DOMAIN_TWO} is in use by another hdrl bringup \(pid \d+\) on this "
                     r"machine; this graph runs on ROS_DOMAIN_ID (\d+)", moved[0])
    assert sum(f"(ROS_DOMAIN_ID {DOMAIN_TWO}," in err for _, err in outs) == 1
    for run, seed, (out, err) in zip(runs, seeds, outs):
        want = direct_summary("greedy", seed)
        assert out == fmt_summary(want) + "\n"
        assert hdrl_main(["bag", "replay", str(run), "--json"]) == 0
        replayed = capsys.readouterr()
        assert replayed.out == json.dumps(want) + "\n"
        assert "matches the recorded mission/summary exactly" in replayed.err
        assert hdrl_main(["bag", "info", str(run), "--json"]) == 0
        info = json.loads(capsys.readouterr().out)
        counts = {t["name"]: t["message_count"] for t in info["topics"]}
        assert {k: counts[k] for k in expected_counts(want)} == expected_counts(want)  # nothing of the other graph
        assert info["problems"] == []
    assert direct_summary("greedy", 0) != direct_summary("greedy", 5)


# ---- the recorder dies or cannot write ----------------------------------------------------------
def test_killing_the_recorder_mid_mission_fails_bringup_and_leaves_a_readable_bag(tmp_path, capsys):
    run = tmp_path / "run"
    proc, reader, pids = _bringup_in_flight(tmp_path, run, DOMAIN_KILL, "4")
    try:
        time.sleep(3.0)  # ~12 flight periods at 4x real time
        assert proc.poll() is None, reader.text()
        os.kill(pids["recorder"], signal.SIGKILL)
        rc = proc.wait(timeout=30)
        reader.wait_for(r"$^", timeout=2)
    finally:
        kill_group(proc)
    text = reader.text()
    assert rc == 1, text
    assert "supervisor: error: node 'recorder' exited early with signal SIGKILL" in text
    assert f"bag: {run / 'bag'} is incomplete: the recorder did not close it" in text
    assert_no_orphans([proc.pid, *pids.values()])
    assert hdrl_main(["bag", "info", str(run), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    counts = {t["name"]: t["message_count"] for t in info["topics"]}
    assert info["problems"][0].endswith("no metadata.yaml (the recorder did not stop cleanly); read bag.mcap directly")
    assert counts["/mission/episode"] == 1 and counts["/mission/summary"] == 0
    assert counts["/uav/cmd/fly"] >= 4 and counts["/uav/state"] - counts["/uav/cmd/fly"] in (0, 1)
    assert counts["/uav/cmd/fly"] < direct_summary("greedy")["flight_periods"]
    assert hdrl_main(["bag", "replay", str(run), "--json"]) == 2
    err = capsys.readouterr().err
    assert re.search(r"error: .*: no complete episode recorded: episode 0 \(seed 0\) is incomplete: the recording "
                     r"ends (after \d+ flight periods|in flight period \d+)", err), err


def test_a_recorder_that_cannot_write_fails_bringup(tmp_path, monkeypatch, capsys):
    from hdrl_planner.ros import cli_infra

    real_specs = cli_infra.bringup_specs
    limit = ("import os, resource, sys; resource.setrlimit(resource.RLIMIT_FSIZE, (32768, 32768)); "
             "os.execv(sys.argv[1], sys.argv[1:])")

    def small_disk_for_the_recorder(*a, **k):  # files of at most 32 KiB: a full disk, as the recorder sees it
        specs = real_specs(*a, **k)
        specs[0].cmd = [sys.executable, "-c", limit, *specs[0].cmd]
        return specs

    monkeypatch.setattr(cli_infra, "bringup_specs", small_disk_for_the_recorder)
    for k, v in ros_environ(DOMAIN_FULL, tmp_path / "ros_log").items():
        monkeypatch.setenv(k, v)
    run = tmp_path / "run"
    rc = hdrl_main(["bringup", "--scenario", "1", "--policy", "greedy", "--seed", "0", "--real-time-factor", "0",
                    "--run-dir", str(run), "--quiet", "--domain-id", str(DOMAIN_FULL)])
    out, err = capsys.readouterr()
    assert rc == 1, err
    assert out == ""  # no mission summary: there is no complete bag
    assert "node 'recorder' exited early with exit code 1" in err
    assert f"recorder: error: cannot write the bag {run / 'bag'}: File too large; stopping" in err
    assert f"bag: {run / 'bag'} is incomplete" in err
    if "supervisor: up:" in err:
        assert_no_orphans(supervised_pids(err).values())
    assert hdrl_main(["bag", "info", str(run)]) == 0
    assert "damaged:   " in capsys.readouterr().out
