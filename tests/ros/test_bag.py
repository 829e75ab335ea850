"""The bag recorder (MCAP, rosbag2 metadata v9), ``hdrl bag info``, the readers and republish."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest
import yaml
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from hdrl_planner.bag.info import bag_info, format_info
from hdrl_planner.bag.reader import BagError, iter_messages, read_topic, resolve_bag_dir, topic_types
from hdrl_planner.cli import main as hdrl_main
from hdrl_planner.ros.supervisor import NodeSpec, Supervisor

from helpers import LineReader, pid_alive, talker_cmd

ROS_TEST_DOMAIN = 23
N = 25  # messages per topic the talker publishes
TS = get_typestore(Stores.ROS2_JAZZY)


def recorder_cmd(*args: str) -> list[str]:
    return [sys.executable, "-m", "hdrl_planner.bag.recorder", *args]


def recorder_spec(name: str, out, *args: str, stage: int = 1) -> NodeSpec:
    return NodeSpec(name, recorder_cmd("--out", str(out), "--node-name", name, *args), stage=stage, stop_order=1)


# ---- a synthetic bag (no ROS) ---------------------------------------------------------------
def write_bag(path, n_strings=3, n_poses=2):
    String = TS.types["std_msgs/msg/String"]
    Pose = TS.types["geometry_msgs/msg/PoseStamped"]
    Header, Time = TS.types["std_msgs/msg/Header"], TS.types["builtin_interfaces/msg/Time"]
    P = TS.types["geometry_msgs/msg/Pose"]
    Point, Quat = TS.types["geometry_msgs/msg/Point"], TS.types["geometry_msgs/msg/Quaternion"]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        cs = w.add_connection("/chatter", "std_msgs/msg/String", typestore=TS)
        cp = w.add_connection("/pose", "geometry_msgs/msg/PoseStamped", typestore=TS)
        for i in range(n_strings):
            w.write(cs, 1_000_000_000 + i * 100_000_000, bytes(TS.serialize_cdr(String(data=f"s{i}"), String.__msgtype__)))
        for i in range(n_poses):
            msg = Pose(Header(Time(i, 0), "map"), P(Point(float(i), 0.0, 30.0), Quat(0.0, 0.0, 0.0, 1.0)))
            w.write(cp, 1_050_000_000 + i * 100_000_000, bytes(TS.serialize_cdr(msg, Pose.__msgtype__)))
    return path


def test_info_and_readers_on_a_synthetic_bag(tmp_path, capsys):
    run = tmp_path / "run"
    write_bag(run / "bag")
    assert resolve_bag_dir(run) == resolve_bag_dir(run / "bag") == run / "bag"
    info = bag_info(run)
    assert info["storage"] == "mcap" and info["version"] == 9 and info["message_count"] == 5
    assert {t["name"]: t["message_count"] for t in info["topics"]} == {"/chatter": 3, "/pose": 2}
    assert info["start_ns"] == 1_000_000_000 and info["end_ns"] == 1_200_000_000
    assert info["duration_s"] == pytest.approx(0.2)
    text = format_info(info)
    assert "/chatter" in text and "std_msgs/msg/String" in text and "duration:  0.200 s" in text

    assert [m.msg.data for m in iter_messages(run, ["/chatter"])] == ["s0", "s1", "s2"]
    stamps = [m.timestamp for m in iter_messages(run)]
    assert stamps == sorted(stamps) and len(stamps) == 5
    poses = read_topic(run / "bag", "/pose")
    assert [(t, p.pose.position.x, p.header.frame_id) for t, p in poses] == [
        (1_050_000_000, 0.0, "map"), (1_150_000_000, 1.0, "map")]
    assert topic_types(run) == {"/chatter": "std_msgs/msg/String", "/pose": "geometry_msgs/msg/PoseStamped"}
    with pytest.raises(BagError, match="no topic"):
        list(iter_messages(run, ["/nope"]))

    assert hdrl_main(["bag", "info", str(run), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["message_count"] == 5


def test_bag_info_errors(tmp_path, capsys):
    assert hdrl_main(["bag", "info", str(tmp_path / "missing")]) == 2
    assert "no such run or bag directory" in capsys.readouterr().err
    (tmp_path / "half" / "bag").mkdir(parents=True)
    assert hdrl_main(["bag", "info", str(tmp_path / "half")]) == 2
    assert "no metadata.yaml" in capsys.readouterr().err
    assert hdrl_main(["bag", "replay", str(write_bag(tmp_path / "b")), "--plot", str(tmp_path / "x.png")]) == 2
    assert "no recorded mission" in capsys.readouterr().err


def test_empty_bag_info(tmp_path):
    with Writer(tmp_path / "bag", version=9, storage_plugin=StoragePlugin.MCAP):
        pass
    info = bag_info(tmp_path / "bag")
    assert info["message_count"] == 0 and info["start_ns"] is None and info["topics"] == []
    assert "topics:    none" in format_info(info)


def test_qos_conversions_and_cdr_stamp():
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    from hdrl_planner.bag.qos import publisher_qos, rclpy_to_rosbags, subscription_qos
    from hdrl_planner.bag.recorder import _cdr_stamp

    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    q = rclpy_to_rosbags(latched)
    assert q.durability.name == "TRANSIENT_LOCAL" and q.reliability.name == "RELIABLE"
    assert publisher_qos([q]).durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert subscription_qos([latched]).durability == DurabilityPolicy.TRANSIENT_LOCAL
    mixed = [latched, QoSProfile(depth=5, reliability=ReliabilityPolicy.BEST_EFFORT)]
    sq = subscription_qos(mixed)
    assert sq.durability == DurabilityPolicy.VOLATILE and sq.reliability == ReliabilityPolicy.BEST_EFFORT

    Header, Time = TS.types["std_msgs/msg/Header"], TS.types["builtin_interfaces/msg/Time"]
    raw = bytes(TS.serialize_cdr(Header(Time(12, 345), "map"), "std_msgs/msg/Header"))
    assert _cdr_stamp(raw) == 12_000_000_345


# ---- recording a live talker ------------------------------------------------------------------
@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """One run: a talker (latched topic first, then N String + N PoseStamped) and two recorders
    (receive time and sim time) that join after the latched message was published."""
    run = tmp_path_factory.mktemp("bagrun")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        mp.setenv("ROS_DOMAIN_ID", str(ROS_TEST_DOMAIN))
        mp.setenv("ROS_LOG_DIR", str(run / "ros_log"))
        specs = [
            NodeSpec("talker", talker_cmd("--count", str(N), "--rate", "50", "--wait-subscribers", "2",
                                          "--wait-timeout", "40", "--latched-topic", "/latched"), stage=0),
            recorder_spec("hdrl_recorder", run / "bag"),
            recorder_spec("recorder_sim", run / "bag_sim", "--stamp", "sim"),
        ]
        t_before = time.time_ns()
        with Supervisor(specs, run, domain_id=ROS_TEST_DOMAIN, echo=False, ready_timeout=40) as sup:
            deadline = time.monotonic() + 60
            while not any(f"published {N}" in line for line in sup.tail("talker")):
                sup.check()
                assert time.monotonic() < deadline, sup.tail("talker")
                time.sleep(0.05)
            time.sleep(0.5)  # the last messages reach the recorders
        t_after = time.time_ns()
    assert sup.returncodes == {"talker": 0, "hdrl_recorder": 0, "recorder_sim": 0}, sup.returncodes
    return run, t_before, t_after


@pytest.mark.slow
def test_recorded_metadata_is_rosbag2_v9_mcap(recorded):
    run, _, _ = recorded
    meta = yaml.safe_load((run / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["relative_file_paths"][0].endswith(".mcap")
    counts = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    assert counts == {"/chatter": N, "/pose": N, "/latched": 1}
    latched = next(t for t in meta["topics_with_message_count"] if t["topic_metadata"]["name"] == "/latched")
    assert latched["topic_metadata"]["offered_qos_profiles"][0]["durability"] == "transient_local"
    assert "recorded 51 messages on 3 topics" in (run / "logs" / "hdrl_recorder.log").read_text()


@pytest.mark.slow
def test_bag_info_counts_match_what_was_published(recorded, capsys):
    run, t_before, t_after = recorded
    assert hdrl_main(["bag", "info", str(run), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert {t["name"]: t["message_count"] for t in info["topics"]} == {"/chatter": N, "/pose": N, "/latched": 1}
    assert {t["name"]: t["type"] for t in info["topics"]} == {
        "/chatter": "std_msgs/msg/String", "/pose": "geometry_msgs/msg/PoseStamped", "/latched": "std_msgs/msg/String"}
    assert info["message_count"] == 2 * N + 1
    assert t_before <= info["start_ns"] <= info["end_ns"] <= t_after
    assert 0 < info["duration_s"] < 30
    assert hdrl_main(["bag", "info", str(run / "bag")]) == 0
    text = capsys.readouterr().out
    assert "messages:  51" in text and "(transient_local)" in text


@pytest.mark.slow
def test_decoded_messages_match_what_was_published(recorded):
    run, _, _ = recorded
    chatter = read_topic(run, "/chatter")
    assert [m.data for _, m in chatter] == [f"msg {i}" for i in range(N)]
    poses = read_topic(run, "/pose")
    for i, (_, p) in enumerate(poses):
        assert p.header.frame_id == "map"
        assert (p.header.stamp.sec, p.header.stamp.nanosec) == divmod(i * 250_000_000, 1_000_000_000)
        assert (p.pose.position.x, p.pose.position.y, p.pose.position.z) == (float(i), 2.0 * i, 30.0)
        assert p.pose.orientation.w == 1.0
    assert len(poses) == N
    assert [m.data for _, m in read_topic(run, "/latched")] == ["latched talker"]
    for topic in ("/chatter", "/pose"):
        stamps = [t for t, _ in read_topic(run, topic)]
        assert stamps == sorted(stamps)


@pytest.mark.slow
def test_sim_stamp_mode_uses_header_stamps(recorded):
    run, _, _ = recorded
    assert [t for t, _ in read_topic(run / "bag_sim", "/pose")] == [i * 250_000_000 for i in range(N)]
    assert {t for t, _ in read_topic(run / "bag_sim", "/chatter")} == {0}  # no header, no /clock yet
    info = bag_info(run / "bag_sim")
    assert info["custom_data"]["hdrl.stamp"] == "sim" and "(sim time)" in format_info(info)


@pytest.mark.slow
def test_republish_round_trip(recorded, tmp_path, ros_env_vars):
    import rclpy

    from hdrl_planner.bag.replay import republish

    src, _, _ = recorded
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_env_vars)
    node = rclpy.create_node("replay_test", context=ctx)
    try:
        specs = [recorder_spec("hdrl_recorder", tmp_path / "bag", stage=0)]
        with Supervisor(specs, tmp_path, domain_id=ros_env_vars, echo=False, ready_timeout=40):
            t0 = time.monotonic()
            counts = republish(src, rate=1.0, node=node, wait_for_subscribers=40)
            assert counts == {"/chatter": N, "/pose": N, "/latched": 1}
            time.sleep(0.5)
        assert time.monotonic() - t0 < 45
    finally:
        node.destroy_node()
        ctx.try_shutdown()
    for topic in ("/chatter", "/pose", "/latched"):
        original = [m.msg for m in iter_messages(src, [topic])]
        replayed = [m.msg for m in iter_messages(tmp_path / "bag", [topic])]
        assert replayed == original, topic  # decoded messages compared, not CDR bytes
    # paced by the recorded timestamps: the replayed span is the recorded one (rate 1)
    spans = []
    for bag in (src, tmp_path / "bag"):
        stamps = [t for t, _ in read_topic(bag, "/chatter")]
        spans.append((stamps[-1] - stamps[0]) / 1e9)
    assert spans[1] == pytest.approx(spans[0], abs=0.25)
    assert bag_info(tmp_path)["topics"][1]["durability"] == ["transient_local"]  # /latched stays latched


def test_recorder_sigterm_closes_the_bag(tmp_path, ros_env_vars):
    proc = subprocess.Popen(recorder_cmd("--out", str(tmp_path / "bag")), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    reader = LineReader(proc)
    try:
        assert reader.wait_for("recording to", timeout=30), reader.text()
        proc.send_signal(signal.SIGTERM)
        assert reader.wait_for("recorded 0 messages on 0 topics", timeout=15), reader.text()
        assert proc.wait(timeout=10) == 0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] == 0 and meta["storage_identifier"] == "mcap"
    # never overwrites
    assert subprocess.run(recorder_cmd("--out", str(tmp_path / "bag")), capture_output=True,
                          text=True).returncode == 2
    assert not pid_alive(proc.pid)


# ---- a recorder that dies: the bag up to its last flush ----------------------------------------------
def _chatter_prefix(bag) -> tuple[int, int]:
    """How many /chatter and /pose messages the bag holds; they must be exactly "msg 0", "msg 1", ...
    and poses 0.0, 1.0, ...: nothing lost before the cut, nothing out of order.  The talker publishes
    each /chatter message and its /pose twin together, but the two topics reach the recorder
    separately, so a flush (or the kill) may fall between a message and its twin: the counts may
    differ by one (CI once kept 212 strings and 211 poses)."""
    strings = [m.msg.data for m in iter_messages(bag, ["/chatter"])]
    poses = [m.msg.pose.position.x for m in iter_messages(bag, ["/pose"])]
    assert strings == [f"msg {i}" for i in range(len(strings))]
    assert poses == [float(i) for i in range(len(poses))]
    assert abs(len(strings) - len(poses)) <= 1, (len(strings), len(poses))
    return len(strings), len(poses)


def _talker_and_recorder(tmp_path, recorder_cmd_line):
    return [NodeSpec("hdrl_recorder", recorder_cmd_line, stage=0),
            NodeSpec("talker", talker_cmd("--count", "0", "--rate", "50", "--wait-subscribers", "1",
                                          "--wait-timeout", "40"), stage=1)]


def _wait_for_line(sup, name, text, timeout):
    deadline = time.monotonic() + timeout
    while not any(text in line for line in sup.tail(name)):
        assert time.monotonic() < deadline, (name, sup.tail(name))
        time.sleep(0.05)


@pytest.mark.slow
def test_a_killed_recorder_leaves_a_bag_up_to_its_last_flush(tmp_path, ros_env_vars, capsys):
    bag = tmp_path / "bag"
    cmd = recorder_cmd("--out", str(bag), "--topics", "/chatter", "/pose", "--flush-period", "0.2")
    sup = Supervisor(_talker_and_recorder(tmp_path, cmd), tmp_path, domain_id=ros_env_vars, echo=False,
                     ready_timeout=40)
    try:
        sup.start_all()
        _wait_for_line(sup, "talker", "subscribers matched", 40)
        time.sleep(2.0)  # ~100 messages per topic, ~10 flushes
        os.killpg(sup.pids()["hdrl_recorder"], signal.SIGKILL)
        sup.wait(["hdrl_recorder"], timeout=10)
    finally:
        sup.stop()
    assert sup.returncodes["hdrl_recorder"] == -signal.SIGKILL
    assert sorted(p.name for p in bag.iterdir()) == ["bag.mcap"]  # no metadata.yaml: it never closed
    n, n_poses = _chatter_prefix(bag)
    assert n >= 25, n  # at least 0.5 s of the 2 s made it to disk
    info = bag_info(bag)
    assert info["message_count"] == n + n_poses and len(info["problems"]) == 2
    assert hdrl_main(["bag", "info", str(bag)]) == 0
    out = capsys.readouterr().out
    assert re.search(rf"\n  /chatter\s+std_msgs/msg/String\s+{n} msgs\n", out) and "damaged:   " in out, out


RLIMIT_EXEC = ("import os, resource, sys; resource.setrlimit(resource.RLIMIT_FSIZE, (24576, 24576)); "
               "os.execv(sys.executable, [sys.executable, *sys.argv[1:]])")


@pytest.mark.slow
def test_a_recorder_that_cannot_write_exits_1_and_keeps_what_it_flushed(tmp_path, ros_env_vars):
    bag = tmp_path / "bag"
    # files of at most 24 KiB: a full disk as far as the recorder can tell (EFBIG instead of ENOSPC)
    cmd = [sys.executable, "-c", RLIMIT_EXEC, "-m", "hdrl_planner.bag.recorder", "--out", str(bag),
           "--topics", "/chatter", "/pose", "--flush-period", "0.1"]
    sup = Supervisor(_talker_and_recorder(tmp_path, cmd), tmp_path, domain_id=ros_env_vars, echo=False,
                     ready_timeout=40)
    try:  # (Fast DDS cannot create its shared-memory segments under the limit either: it uses UDP loopback)
        sup.start(["hdrl_recorder"])
        sup.wait_ready(["hdrl_recorder"])
        sup.start(["talker"])  # the recorder may fail before the talker counts as up: no wait_ready here
        codes = sup.wait(["hdrl_recorder"], timeout=60)
    finally:
        sup.stop()
    assert codes == {"hdrl_recorder": 1}
    log = (tmp_path / "logs" / "hdrl_recorder.log").read_text()
    assert f"recorder: error: cannot write the bag {bag}: File too large; stopping" in log
    assert "Traceback" not in log and "recorded " not in log
    assert sorted(p.name for p in bag.iterdir()) == ["bag.mcap"]  # no metadata.yaml, no .tmp
    assert (bag / "bag.mcap").stat().st_size <= 24576
    n, _ = _chatter_prefix(bag)
    assert n >= 1
