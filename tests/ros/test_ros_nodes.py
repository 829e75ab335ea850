"""The uav_sim and iot_field nodes and the lockstep proxies, all in one process and one executor.

Every test here runs the real node classes (UavSimNode, IoTFieldNode) and the client
(RosMissionSim over RosUavProxy / RosFieldProxy) in one SingleThreadedExecutor of a private rclpy
context: no processes, but real DDS topics (domain 11, loopback only).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from hdrl_planner.config import ConfigError, load_config
from hdrl_planner.mission import MissionSim
from hdrl_planner.policies import make_policy
from hdrl_planner.scenario import load_scenario

ROS_DOMAIN = 11  # this file's ROS_DOMAIN_ID (the lockstep/node tests own 11..19)
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def ros_ctx(tmp_path, monkeypatch):
    """A private rclpy context on domain 11, loopback-only discovery, a temporary ROS_LOG_DIR."""
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # before rclpy.init
    monkeypatch.delenv("HDRL_DISCOVERY_RANGE", raising=False)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(ROS_DOMAIN))
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "ros_log"))
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ROS_DOMAIN, signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()


class Graph:
    """uav_sim + iot_field + a client node in one executor; ``sim`` is the RosMissionSim."""

    def __init__(self, ctx, scenario_ref="1", overrides=(), client_config=None, namespace=None,
                 step_timeout_s=5.0, mirror="field"):
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter

        from hdrl_planner.ros.lockstep import make_ros_mission
        from iot_field.node import IoTFieldNode
        from uav_sim.node import UavSimNode

        self.namespace = namespace or f"/t{os.getpid()}_{id(self) % 100000}"
        params = [Parameter("scenario", value=str(scenario_ref))]
        if overrides:
            params.append(Parameter("overrides", value=list(overrides)))
        kw = dict(context=ctx, namespace=self.namespace, parameter_overrides=params)
        self.uav = UavSimNode(**kw)
        self.field = IoTFieldNode(**kw)
        import rclpy

        self.client = rclpy.create_node("client", context=ctx, namespace=self.namespace)
        self.executor = SingleThreadedExecutor(context=ctx)
        for n in (self.uav, self.field, self.client):
            self.executor.add_node(n)
        self.config = client_config or load_config(None, list(overrides))
        self.scenario = load_scenario(scenario_ref, self.config)
        self.sim = make_ros_mission(self.scenario, self.config, self.client, self.executor, fast_wait=False,
                                    step_timeout_s=step_timeout_s, mirror=mirror)
        self.sim.link.wait_for_graph(10.0)

    def spin_until(self, cond, timeout=5.0):
        import time

        deadline = time.monotonic() + timeout
        while not cond():
            assert time.monotonic() < deadline, "timed out"
            self.executor.spin_once(timeout_sec=0.02)

    def close(self):
        self.executor.shutdown()
        for n in (self.uav, self.field, self.client):
            n.destroy_node()


@pytest.fixture
def graph(ros_ctx):
    g = Graph(ros_ctx)
    try:
        yield g
    finally:
        g.close()


# ---- comparing episodes step by step -------------------------------------------------------------
def trace_episode(sim, policy, seed):
    """Every observable of an episode, step by step (what the policies and learners see)."""
    out = []
    sim.reset(seed)
    policy.reset(sim, seed)
    out.append(("reset", sim.info(), sim.upper_features()[0], sim.field.jammer_layer()))
    while not sim.done:
        step = sim.flight_step(policy.option(sim))
        out.append(("flight", step.r_f, step.terminated, step.info))
        if step.terminated:
            break
        done = False
        while not done:
            ch = sim.slot_channel
            out.append(("channel", ch.signal_w, ch.interference_w, ch.noise_factor))
            s = sim.slot_step(policy.split(sim))
            out.append(("slot", s.r_lo, s.period_done, s.terminated, s.r_f, s.r_up, s.info))
            done = s.period_done
    out.append(("summary", sim.summary()))
    return out


def assert_identical(a, b, path="trace"):
    """Exact (bit for bit) equality of nested tuples/lists/dicts of floats and arrays."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        assert a.shape == b.shape and a.dtype == b.dtype, f"{path}: {a.shape}/{a.dtype} vs {b.shape}/{b.dtype}"
        assert a.tobytes() == b.tobytes(), f"{path}: {a} != {b}"
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), f"{path}: keys {a.keys()} vs {b.keys()}"
        for k in a:
            assert_identical(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), f"{path}: length {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_identical(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert type(a) is type(b) or {type(a), type(b)} <= {float, np.float64}, f"{path}: {type(a)} vs {type(b)}"
        assert float(a).hex() == float(b).hex(), f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


# ---- protocol ------------------------------------------------------------------------------------
def test_records_round_trip_exactly():
    from hdrl_planner.ros.protocol import ProtocolError, Schema, SlotBatch, field_schemas, read_record, vec

    rng = np.random.default_rng(0)
    schema = Schema("T", ["a", vec("v", 3), vec("one", 1)])
    v = rng.standard_normal(3) * 1e-17
    msg = schema.encode([7, 2**52, 123456789012, -1, 3], a=math.pi, v=v, one=[1e300])
    rec = schema.decode(msg)
    assert rec["seq"] == 2**52 and rec["period"] == -1 and rec["a"] == math.pi
    assert rec["v"].tobytes() == v.tobytes() and rec["one"].shape == (1,)
    assert msg.layout.dim[0].label == "T: session seq stamp_ns period slot a v[3] one[1]"
    name, generic = read_record(msg)
    assert name == "T" and generic["a"] == math.pi and generic["v"].tobytes() == v.tobytes()
    with pytest.raises(ProtocolError):
        schema.encode([0] * 5, a=1.0, v=[1, 2], one=[0])
    with pytest.raises(ProtocolError):
        field_schemas(7, 2, 16)["slot"].decode(msg)
    for s in field_schemas(7, 2, 16).values():  # every label parses back to the same layout
        s = s.schema(3) if isinstance(s, SlotBatch) else s
        m = s.encode([0] * 5, **{f.name: np.zeros(f.size) if f.vector else 0.0 for f in s.fields[5:]})
        assert read_record(m)[0] == s.name


def test_a_slot_batch_record_carries_its_slots_one_after_another():
    from hdrl_planner.ros.protocol import ProtocolError, SlotBatch, read_record, vec

    kind = SlotBatch("B", ["cell_x"], [vec("v", 2), "c"])
    rows = [{"v": [1.0, 2.0], "c": 5.0}, {"v": [3.0, 4.0], "c": 6.0}]
    msg = kind.encode([9, 4, 100, 2, 1], rows, cell_x=7)
    # header (5), cell_x, slots = 2, then v of slot 1 then of slot 2, then c of both
    assert msg.layout.dim[0].label == "B: session seq stamp_ns period slot cell_x slots v[4] c[2]"
    assert list(msg.data) == [9, 4, 100, 2, 1, 7, 2, 1, 2, 3, 4, 5, 6]
    rec, got = kind.decode(msg)
    assert rec["slots"] == 2 and rec["cell_x"] == 7
    assert [r["slot"] for r in got] == [1, 2]  # the header's slot is the first one carried
    assert [r["v"].tolist() for r in got] == [[1, 2], [3, 4]] and [r["c"] for r in got] == [5.0, 6.0]
    assert [r["v"].tolist() for r in kind.rows(read_record(msg)[1])] == [[1, 2], [3, 4]]  # by label alone
    msg.data[6] = 0.0  # no slot carried
    with pytest.raises(ProtocolError, match="'slots' must be a whole number >= 1"):
        kind.decode(msg)
    msg.data[6] = 3.0  # more slots than the record holds
    with pytest.raises(ProtocolError, match="expected 16 values, got 13"):
        kind.decode(msg)


def test_sim_time_and_fingerprint():
    from hdrl_planner.ros.protocol import SimTime, fingerprint

    cfg = load_config()
    t = SimTime(cfg)
    assert (t.slot_ns, t.period_ns) == (250_000_000, 1_000_000_000)
    t.base_ns = 5 * 10**9
    assert t.at(2, 3) == 7_750_000_000 and t.end_of(4) == 9 * 10**9
    sc = load_scenario(1, cfg)
    assert fingerprint(sc, cfg) == fingerprint(load_scenario(1, load_config()), load_config())
    other = load_config(None, ["channel.bandwidth_hz=350000"])
    assert fingerprint(sc, other) != fingerprint(sc, cfg)
    assert 0 <= fingerprint(sc, cfg) < 2**48


def test_topics_module_and_graph_doc():
    from hdrl_planner.ros import topics as T

    names = [t.name for t in T.TOPICS]
    assert len(names) == len(set(names))
    assert all(not n.startswith("/") for n in names if n != "/clock")
    doc = (REPO / "docs" / "ROS_GRAPH.md").read_text()
    for t in T.TOPICS:
        assert f"`{t.name}`" in doc, f"docs/ROS_GRAPH.md does not list {t.name}"
    assert T.markdown_table() in doc, "docs/ROS_GRAPH.md topic table is stale: paste `hdrl ros-graph --markdown`"
    assert T.by_name("/uav/pose") is T.UAV_POSE and T.UAV_PATH.latched and not T.UAV_POSE.latched


# ---- whole episodes through the nodes ------------------------------------------------------------
@pytest.mark.parametrize("policy,mirror", [("random", "field"), ("greedy", "field"), ("random", "all"),
                                           ("greedy", "all"), ("greedy", "none")])
def test_inprocess_episode_equals_direct_bit_for_bit(ros_ctx, policy, mirror):
    g = Graph(ros_ctx, mirror=mirror)
    try:
        direct = MissionSim(g.scenario, g.config)
        a = trace_episode(g.sim, make_policy(policy), 3)
        b = trace_episode(direct, make_policy(policy), 3)
        assert_identical(a, b)
        assert json.dumps(a[-1][1]) == json.dumps(b[-1][1])
        assert a[-1][1]["slots"] > 100
        assert g.sim.uav._unsettled == [] and g.sim.field._unsettled == []  # every reply checked at the end
    finally:
        g.close()


def test_consecutive_episodes_and_sim_time(graph):
    sim = graph.sim
    from hdrl_planner.runner import run_episode

    s1 = run_episode(sim, make_policy("hover"), 0)
    assert s1["flight_periods"] == 90 and s1["crashed"]
    assert sim.link.time.base_ns == 0
    s2 = run_episode(sim, make_policy("random"), 1)
    assert sim.link.time.base_ns == 90 * 10**9  # the second episode starts where the first ended
    assert json.dumps(s2) == json.dumps(run_episode(MissionSim(graph.scenario, graph.config),
                                                    make_policy("random"), 1))


def test_views_published_by_the_nodes(graph):
    """pose, battery, status, path, per-node data, maps and markers: frames, units, exact values."""
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import OccupancyGrid, Path
    from sensor_msgs.msg import BatteryState
    from std_msgs.msg import Float64MultiArray, String
    from visualization_msgs.msg import MarkerArray

    from hdrl_planner.ros import topics as T

    got: dict[str, list] = {}

    def sub(spec, typ):
        graph.client.create_subscription(typ, spec.name, lambda m, k=spec.name: got.setdefault(k, []).append(m),
                                         spec.qos)

    for spec, typ in ((T.UAV_POSE, PoseStamped), (T.UAV_BATTERY, BatteryState), (T.UAV_STATUS, String),
                      (T.UAV_PATH, Path), (T.FIELD_REMAINING, Float64MultiArray),
                      (T.FIELD_COLLECTED, Float64MultiArray), (T.FIELD_LOST, Float64MultiArray),
                      (T.FIELD_JAMMER_MAP, OccupancyGrid), (T.FIELD_JAMMER_LAYER, Float64MultiArray),
                      (T.FIELD_SINR_MAP, OccupancyGrid), (T.FIELD_SINR_DB, Float64MultiArray),
                      (T.FIELD_MARKERS, MarkerArray), (T.MISSION_SUMMARY, String), (T.MISSION_PERIOD,
                                                                                    Float64MultiArray),
                      (T.MISSION_EPISODE, String)):
        sub(spec, typ)
    graph.spin_until(lambda: graph.client.count_publishers(T.FIELD_MARKERS.name) > 0)
    sim = graph.sim
    sim.reset(2)
    sim.flight_step(1)  # east
    for _ in range(4):
        sim.slot_step(np.full(sim.num_nodes, sim.bandwidth_hz / sim.num_nodes))
    graph.spin_until(lambda: len(got.get(T.UAV_POSE.name, [])) >= 2 and len(got.get(T.FIELD_REMAINING.name, [])) >= 5
                     and len(got.get(T.FIELD_COLLECTED.name, [])) >= 5 and len(got.get(T.FIELD_LOST.name, [])) >= 5
                     and T.FIELD_MARKERS.name in got and T.FIELD_SINR_DB.name in got
                     and len(got.get(T.MISSION_PERIOD.name, [])) >= 1 and T.MISSION_EPISODE.name in got)

    pose = got[T.UAV_POSE.name][-1]
    x, y = sim.cell
    assert pose.header.frame_id == "map"
    assert (pose.pose.position.x, pose.pose.position.y, pose.pose.position.z) == ((x + 0.5) * 20, (y + 0.5) * 20, 30.0)
    assert (pose.header.stamp.sec, pose.header.stamp.nanosec) == (1, 0)  # the pose after period 0 holds at its end
    assert (got[T.UAV_POSE.name][0].header.stamp.sec, got[T.UAV_POSE.name][0].header.stamp.nanosec) == (0, 0)  # reset
    assert pose.pose.orientation.w == pytest.approx(1.0)  # heading east: yaw 0
    bat = got[T.UAV_BATTERY.name][-1]
    # sensor_msgs semantics: E / E_max in [0, 1]; the model's energy has no Ah: charge etc. unknown (NaN)
    assert bat.percentage == pytest.approx(sim.energy / 90.0) and 0.0 < bat.percentage < 1.0
    assert all(math.isnan(v) for v in (bat.charge, bat.capacity, bat.design_capacity, bat.voltage, bat.current,
                                       bat.temperature))
    assert bat.header.frame_id == "base_link" and bat.present and bat.header.stamp == pose.header.stamp
    assert bat.power_supply_status == BatteryState.POWER_SUPPLY_STATUS_DISCHARGING
    assert bat.power_supply_health == BatteryState.POWER_SUPPLY_HEALTH_GOOD
    status = json.loads(got[T.UAV_STATUS.name][-1].data)
    assert status["cell"] == list(sim.cell) and status["energy"] == sim.energy and status["option"] == "east"
    assert status["collision"] is False and status["crashed"] is False and status["landed"] is False
    assert len(got[T.UAV_PATH.name][-1].poses) >= 1

    rem = got[T.FIELD_REMAINING.name][-1]
    assert rem.layout.dim[0].label == "node" and rem.layout.dim[0].size == sim.num_nodes
    assert np.asarray(rem.data).tobytes() == sim.field.remaining_mb.tobytes()
    assert np.asarray(got[T.FIELD_COLLECTED.name][-1].data).tobytes() == sim.field.collected_total_mb.tobytes()
    assert np.asarray(got[T.FIELD_LOST.name][-1].data).tobytes() == sim.field.lost_total_mb.tobytes()

    layer = got[T.FIELD_JAMMER_LAYER.name][-1]
    assert [d.label for d in layer.layout.dim] == ["y", "x"]
    assert np.asarray(layer.data).reshape(16, 16).tobytes() == sim.field.jammer_layer().tobytes()
    grid = got[T.FIELD_JAMMER_MAP.name][-1]
    assert (grid.info.width, grid.info.height, grid.info.resolution) == (16, 16, 20.0)
    assert grid.header.frame_id == "map"
    expect = np.clip(np.rint(sim.field.jammer_layer() * 100), 0, 100).astype(int).ravel()
    assert list(grid.data) == expect.tolist()
    sinr = np.asarray(got[T.FIELD_SINR_DB.name][-1].data)
    assert sinr.size == 256 and np.all(np.isfinite(sinr))
    assert all(0 <= v <= 100 for v in got[T.FIELD_SINR_MAP.name][-1].data)
    markers = got[T.FIELD_MARKERS.name][-1].markers
    assert {m.ns for m in markers} == {"iot_nodes", "iot_labels", "jammers", "jammer_lobes", "jammer_labels"}
    assert all(m.header.frame_id == "map" for m in markers)
    assert sum(m.ns == "iot_nodes" for m in markers) == sim.num_nodes

    from hdrl_planner.ros.protocol import read_record

    name, period = read_record(got[T.MISSION_PERIOD.name][-1])
    assert name == "MISSION_PERIOD" and period["option"] == 1.0 and period["r_up"] == sim.totals.r_up_history[-1]
    setup = json.loads(got[T.MISSION_EPISODE.name][-1].data)
    assert setup["seed"] == 2 and setup["scenario"]["map"] == list(sim.world.rows)


@pytest.mark.parametrize("mirror", ["field", "all"])
def test_recorded_topics_recompute_the_summaries(ros_ctx, mirror):
    """What a bag of REPLAY_TOPICS holds is enough to recompute every episode's summary exactly."""
    g = Graph(ros_ctx, mirror=mirror)
    try:
        _recorded_topics_recompute_the_summaries(g)
    finally:
        g.close()


def _recorded_topics_recompute_the_summaries(graph):
    from hdrl_planner.ros import topics as T
    from hdrl_planner.ros.replay_summary import ReplayError, summaries_from_messages
    from hdrl_planner.runner import run_episode

    recorded = []
    for spec in T.REPLAY_TOPICS:
        graph.client.create_subscription(spec.msg_type, spec.name, lambda m, k=spec.name: recorded.append((k, m)),
                                         spec.qos)
    graph.spin_until(lambda: graph.client.count_subscribers(T.FIELD_SLOT.name) >= 2)
    want = [run_episode(graph.sim, make_policy(p), s) for p, s in (("random", 4), ("greedy", 5), ("hover", 6))]
    graph.spin_until(lambda: sum(k == T.MISSION_SUMMARY.name for k, _ in recorded) == 3)
    ns = graph.namespace  # as a bag names them: absolute and namespaced
    got = summaries_from_messages([(f"{ns}/{k}", m) for k, m in recorded])
    assert [json.dumps(g) for g in got] == [json.dumps(w) for w in want]
    summaries = [json.loads(m.data) for k, m in recorded if k == T.MISSION_SUMMARY.name]
    assert summaries == want
    with pytest.raises(ReplayError, match="no recorded iot_field/slot"):
        summaries_from_messages([(k, m) for k, m in recorded if k != T.FIELD_SLOT.name])


# ---- the protocol's guards -----------------------------------------------------------------------
def test_node_answers_retransmissions_from_cache_and_ignores_stale(graph):
    from hdrl_planner.ros import topics as T

    sim, link = graph.sim, graph.sim.link
    sim.reset(0)
    uav = sim.uav
    replies = []
    graph.client.create_subscription(T.UAV_STATE.msg_type, T.UAV_STATE.name, replies.append, T.UAV_STATE.qos)
    graph.spin_until(lambda: graph.client.count_subscribers(T.UAV_STATE.name) >= 2)
    stamp = link.begin_period()
    msg = uav.schemas["fly"].encode(link.header(stamp), option=1)
    uav._fly_pub.publish(msg)
    uav._fly_pub.publish(msg)  # a retransmission: answered again, not flown twice
    graph.spin_until(lambda: len(replies) >= 2)
    a, b = (uav.schemas["state"].decode(r) for r in replies[:2])
    assert a == b and a["seq"] == link.seq
    assert graph.uav.sim.energy == pytest.approx(90 - uav.move_cost)  # one move, not two
    stale = uav.schemas["fly"].encode([link.session, link.seq - 5, stamp, 0, 0], option=1)
    uav._fly_pub.publish(stale)
    for _ in range(20):
        graph.executor.spin_once(timeout_sec=0.01)
    assert len(replies) == 2 and graph.uav.sim.energy == pytest.approx(90 - uav.move_cost)


def test_nodes_refuse_bad_commands_with_a_clear_error(graph):
    from hdrl_planner.ros.proxies import LockstepError

    sim, link = graph.sim, graph.sim.link
    field = sim.field
    # a command of a new session that is not a reset
    msg = field.schemas["begin"].encode([12345, 1, 0, 0, 0], cell_x=1, cell_y=1, slots=4)
    with pytest.raises(LockstepError, match="iot_field refused .*send a reset first"):
        link._errors.clear()
        link.session, saved = 12345, link.session
        try:
            link.request("iot_field", field._begin_pub, msg, field._channel_key, "a test begin")
        finally:
            link.session = saved
    sim.reset(0)
    sim.flight_step(4)
    assert sim.slot_channel.signal_w.shape == (7,)  # the period's channels came with the flight
    before = graph.field.sim.remaining_mb.copy()
    # more slots than the period has left (4 slots, 0-based slot 1: 3 can be begun)
    link.slot = 1
    too_many = field.schemas["begin"].encode(link.header(link.slot_stamp()), cell_x=1, cell_y=1, slots=4)
    with pytest.raises(LockstepError, match=r"iot_field refused .*begin_slot for 4.0 slots from slot 1.0: a flight "
                                            r"period has 4 slots \(0-based\), so 1 to 3 can be begun"):
        link.request("iot_field", field._begin_pub, too_many, field._channel_key, "a test begin")
    link.slot = 0
    # a split for another cell than the one the slot was begun at
    header = link.header(link.slot_stamp())
    equal = {"bandwidth_hz": np.full(7, sim.bandwidth_hz / 7)}
    bad = field.schemas["split"].encode(header, [equal], cell_x=0, cell_y=0)
    with pytest.raises(LockstepError, match=r"iot_field refused .*split for UAV cell \[0, 0\] but the slot was begun"):
        link.request("iot_field", field._split_pub, bad, field._slot, "a test split")
    # more splits than slots begun (the flight began 4)
    five = field.schemas["split"].encode(link.header(link.slot_stamp()), [equal] * 5, cell_x=1, cell_y=1)
    with pytest.raises(LockstepError, match=r"iot_field refused .*5 splits but only 4 slot\(s\) begun"):
        link.request("iot_field", field._split_pub, five, field._slot, "a test split")
    # a negative band in the second split of two
    negative = field.schemas["split"].encode(link.header(link.slot_stamp()), [equal, {"bandwidth_hz": -equal[
        "bandwidth_hz"]}], cell_x=1, cell_y=1)
    with pytest.raises(LockstepError, match=r"iot_field refused .*bandwidth split must be finite and non-negative"):
        link.request("iot_field", field._split_pub, negative, field._slot, "a test split")
    assert np.array_equal(before, graph.field.sim.remaining_mb)  # nothing changed in the node
    # records of another layout (a client of another version): refused, and the nodes keep running
    from hdrl_planner.ros.protocol import Schema

    odd_fly = Schema("UAV_FLY", ["option", "extra"]).encode(link.header(0), option=1, extra=0)
    with pytest.raises(LockstepError, match=r"uav_sim refused .*malformed command: UAV_FLY: expected 6 values, "
                                            r"got 7"):  # header (5) + option
        link.request("uav_sim", sim.uav._fly_pub, odd_fly, sim.uav._state, "a test flight")
    odd_begin = Schema("FIELD_BEGIN", ["cell_x", "cell_y"]).encode(link.header(0), cell_x=1, cell_y=1)
    with pytest.raises(LockstepError, match=r"iot_field refused .*malformed command: FIELD_BEGIN: expected 8 "
                                            r"values, got 7"):  # header (5) + cell_x, cell_y, slots
        link.request("iot_field", field._begin_pub, odd_begin, field._channel_key, "a test begin")
    # an option out of range, sent behind MissionSim's back
    bad_fly = sim.uav.schemas["fly"].encode(link.header(0), option=9)
    with pytest.raises(LockstepError, match="uav_sim refused .*option must be an integer in 0..5"):
        link.request("uav_sim", sim.uav._fly_pub, bad_fly, sim.uav._state, "a test flight")


def test_fingerprint_mismatch_is_refused(ros_ctx):
    from hdrl_planner.ros.proxies import LockstepError

    g = Graph(ros_ctx, overrides=["channel.bandwidth_hz=350000"], client_config=load_config())
    try:
        with pytest.raises(LockstepError, match="uav_sim runs another scenario or config than the planner"):
            g.sim.reset(0)
    finally:
        g.close()


def test_a_silent_node_times_out_naming_it(ros_ctx):
    """Destroy the field node: the next slot fails within step_timeout_s, naming iot_field."""
    import time

    from hdrl_planner.ros.proxies import LockstepError

    g = Graph(ros_ctx, step_timeout_s=0.5)
    try:
        g.sim.reset(0)
        g.sim.flight_step(4)
        g.executor.remove_node(g.field)  # it no longer runs: it stops answering
        t0 = time.monotonic()
        # the splits go out without waiting; the period's next command to the node (the next
        # flight's begin) waits for their replies first
        with pytest.raises(LockstepError, match=r"iot_field did not answer the splits of slot 1 of period 1 and the 3 after it within 0.5 s"):
            for _ in range(4):
                g.sim.slot_step(np.full(7, g.sim.bandwidth_hz / 7))
            g.sim.flight_step(4)
        assert time.monotonic() - t0 < 2.0
    finally:
        g.close()


def test_a_period_waits_once_and_checks_its_splits_at_the_next_flight(graph):
    """One round trip per flight period: the flight, with the period's channels asked for beside it.
    The M = 4 splits are held until the period's last slot and go out in one record, unanswered;
    its reply is awaited and checked at the next flight, before its begin goes out."""
    from hdrl_planner.ros import topics as T

    sim, link = graph.sim, graph.sim.link
    splits = []
    graph.client.create_subscription(T.FIELD_CMD_SPLIT.msg_type, T.FIELD_CMD_SPLIT.name, splits.append,
                                     T.FIELD_CMD_SPLIT.qos)
    sim.reset(0)
    link.round_trips = []
    sim.flight_step(4)
    for m in range(4):
        sim.slot_step(np.full(7, sim.bandwidth_hz / 7))
        assert (len(sim.field._unsent), len(sim.field._unsettled)) == ((m + 1, 0) if m < 3 else (0, 1))
    waits = [T.UAV_STATE.name, T.FIELD_SLOT_CHANNEL.name + " (awaited)"]
    assert [k for k, _ in link.round_trips] == waits
    sim.flight_step(4)
    assert sim.field._unsettled == []
    assert [k for k, _ in link.round_trips] == waits + [T.FIELD_SLOT.name + " (awaited)"] + waits
    assert np.array_equal(graph.field.sim.remaining_mb, sim.field.remaining_mb)  # node and mirror agree
    graph.spin_until(lambda: len(splits) >= 1)
    rec, rows = sim.field.schemas["split"].decode(splits[0])  # one command: slots 0-3 of period 0
    assert len(splits) == 1 and (rec["period"], rec["slot"], rec["slots"]) == (0, 0, 4)
    assert [r["slot"] for r in rows] == [0, 1, 2, 3]


def test_in_real_time_each_split_goes_out_at_its_slot(graph):
    """A link pacing real time sends each split in its own record (a recording shows it at its slot)."""
    sim, link = graph.sim, graph.sim.link
    sim.reset(0)
    sim.flight_step(4)
    link.set_real_time_factor(1000.0)  # 1 s periods in 1 ms: paced, but fast
    for m in range(4):
        sim.slot_step(np.full(7, sim.bandwidth_hz / 7))
        assert (len(sim.field._unsent), len(sim.field._unsettled)) == (0, m + 1)
    link.set_real_time_factor(0.0)
    sim.flight_step(4)
    assert sim.field._unsettled == []
    assert np.array_equal(graph.field.sim.remaining_mb, sim.field.remaining_mb)  # node and mirror agree


def test_in_real_time_with_the_mirror_all_the_node_begins_each_split_slot(ros_ctx):
    """mirror="all" pacing real time: each split goes out at its slot, so the node draws one channel
    per split record (slots 0, 1, 2, 3 of the period); the episode still equals the direct one."""
    g = Graph(ros_ctx, mirror="all")
    try:
        g.sim.link.set_real_time_factor(1000.0)  # 1 s periods in 1 ms: paced, but fast
        a = trace_episode(g.sim, make_policy("greedy"), 4)
        b = trace_episode(MissionSim(g.scenario, g.config), make_policy("greedy"), 4)
        assert_identical(a, b)
        assert g.sim.field._unsettled == [] and a[-1][1]["slots"] > 100
    finally:
        g.close()


def test_a_reply_that_differs_from_the_mirror_fails_naming_the_slot(ros_ctx):
    """The splits go out without waiting and the planner reads the next state from its mirror of
    the field; the node's replies are checked against the mirror at the next begin.  A mirror whose
    data grows by 1 Mb more per slot than the node's (a planner with another field model) fails
    there, naming the first slot that differs and the fields: remaining and generated data (slot 1
    collects the same from the same channel and split, and no node reaches D_max)."""
    import dataclasses

    from hdrl_planner.ros.proxies import LockstepError

    g = Graph(ros_ctx, step_timeout_s=2.0)
    try:
        g.sim.reset(0)
        g.sim.flight_step(4)
        mirror = g.sim.field.mirror
        mirror.params = dataclasses.replace(mirror.params, growth_mb=mirror.params.growth_mb + 1.0)
        for _ in range(4):
            g.sim.slot_step(np.full(7, g.sim.bandwidth_hz / 7))
        with pytest.raises(LockstepError, match=r"iot_field's slot 1 of period 1 differs from the planner's mirror "
                                                r"of the field in remaining_mb, generated_total_mb \(node .*mirror='none'\)\)"):
            g.sim.flight_step(4)
    finally:
        g.close()


def test_without_the_mirror_every_slot_takes_the_nodes_numbers(ros_ctx):
    """mirror="none" (a node with its own field model): each split waits for its reply and the
    planner's state is the node's, even where the mirror's model differs (1 Mb more growth)."""
    import dataclasses

    g = Graph(ros_ctx, step_timeout_s=2.0, mirror="none")
    try:
        g.sim.reset(0)
        mirror = g.sim.field.mirror
        mirror.params = dataclasses.replace(mirror.params, growth_mb=mirror.params.growth_mb + 1.0)
        for _ in range(2):
            g.sim.flight_step(4)
            for _m in range(4):
                g.sim.slot_step(np.full(7, g.sim.bandwidth_hz / 7))
                assert g.sim.field._unsettled == [] and g.sim.field._unsent == []
                assert np.array_equal(g.sim.field.remaining_mb, g.field.sim.remaining_mb)
        assert np.array_equal(g.sim.field.generated_total_mb, g.field.sim.generated_total_mb)
        assert g.sim.field.generated_total_mb == pytest.approx(np.full(7, 8 * 0.2))  # the node's growth, not 8 x 1.2
    finally:
        g.close()


def field_model(graph, seed):
    """The field's model (what the node runs), reset for episode ``seed``."""
    from iot_field.field import IoTFieldSim

    sc, cfg = graph.scenario, graph.config
    field = IoTFieldSim(sc.world, list(sc.node_cells), list(sc.initial_data_mb), list(sc.jammer_cells),
                        cfg.uav.altitude_m, cfg.channel, cfg.field_params())
    field.reset(seed)
    return field


def test_with_the_mirror_all_the_planner_never_waits_and_checks_one_period_behind(ros_ctx):
    """mirror="all": the UAV and the field (channels too) are mirrored, so within an episode the
    planner awaits nothing.  No begin goes out: the node draws each split's channels at the
    split's cell and answers with a channel and a slot record.  The replies of period p are checked
    at the flight of period p + 2 (one period behind), and all of them at the episode's end."""
    from hdrl_planner.ros import topics as T

    g = Graph(ros_ctx, mirror="all")
    try:
        sim, link = g.sim, g.sim.link
        begins, channels = [], []
        g.client.create_subscription(T.FIELD_CMD_BEGIN.msg_type, T.FIELD_CMD_BEGIN.name, begins.append,
                                     T.FIELD_CMD_BEGIN.qos)
        g.client.create_subscription(T.FIELD_SLOT_CHANNEL.msg_type, T.FIELD_SLOT_CHANNEL.name, channels.append,
                                     T.FIELD_SLOT_CHANNEL.qos)
        g.spin_until(lambda: g.client.count_subscribers(T.FIELD_SLOT_CHANNEL.name) >= 2)
        sim.reset(0)
        link.round_trips = []
        pending = []
        for p in range(3):
            sim.flight_step(4)
            for _ in range(4):
                sim.slot_step(np.full(7, sim.bandwidth_hz / 7))
            pending.append(([e[0] for e in sim.uav._unsettled], [e.period for e in sim.field._unsettled]))
        # nothing awaited but the checks of period 0 at the flight of period 2 (the in-process nodes
        # run only while the client spins, so the checks spin them; in separate processes the
        # replies are in by then)
        assert [k for k, _ in link.round_trips] == [f"{T.UAV_STATE.name} (awaited)",
                                                   f"{T.FIELD_SLOT_CHANNEL.name} (awaited)",
                                                   f"{T.FIELD_SLOT.name} (awaited)"]
        # after period p's slots: its own flight and splits, and period p - 1's, are unchecked
        assert pending == [([0], [0]), ([0, 1], [0, 1]), ([1, 2], [1, 2])]
        g.spin_until(lambda: len(channels) >= 3)
        assert begins == []
        rec, rows = sim.field.schemas["channel"].decode(channels[0])  # drawn by the node at period 0's split
        # scenario 1 starts at (1, 14) and option 4 hovers
        assert (rec["period"], rec["slot"], rec["slots"], rec["cell_x"], rec["cell_y"]) == (0, 0, 4, 1, 14)
        # the same channels a direct field draws at that cell from the same seed
        want = field_model(g, 0).draw_slots((1, 14), 4)
        assert [r["signal_w"].tobytes() for r in rows] == [c.signal_w.tobytes() for c in want]
        sim._settle()
        assert sim.uav._unsettled == [] and sim.field._unsettled == []
        assert np.array_equal(g.field.sim.remaining_mb, sim.field.remaining_mb)
        assert g.uav.sim.energy == sim.energy and tuple(g.uav.sim.cell) == tuple(sim.cell)
    finally:
        g.close()


def test_with_the_mirror_all_a_differing_node_fails_one_period_later(ros_ctx):
    """A UAV mirror that pays 0.5 more per hover than uav_sim fails at the flight after next, naming
    the flight and the fields (energy left and used, hover cost); a field mirror that draws residual
    interference (delta_inf = 1, the node 0) fails naming the channel's noise factor: the slot's
    shadowing is drawn first, so its signal still agrees."""
    import dataclasses

    from hdrl_planner.ros.proxies import LockstepError

    g = Graph(ros_ctx, mirror="all", step_timeout_s=2.0)
    try:
        g.sim.reset(0)
        g.sim.uav.mirror.hover_cost += 0.5
        for _ in range(2):  # periods 1 and 2 (1-based): no flight checked yet
            g.sim.flight_step(4)
            for _ in range(4):
                g.sim.slot_step(np.full(7, g.sim.bandwidth_hz / 7))
        # the hover of period 1 left E = 90 - 1 in uav_sim, 90 - 1.5 in the mirror
        with pytest.raises(LockstepError, match=r"uav_sim's flight of period 1 differs from the planner's "
                                                r"mirror of the UAV in energy, energy_used, hover_cost \(node 89.0, "
                                                r"mirror 88.5\)"):
            g.sim.flight_step(4)  # period 3 checks period 1
        g.sim.uav.mirror.hover_cost -= 0.5
        g.sim.reset(1)  # the failed episode's unchecked replies are dropped: the next one starts clean
        ch = g.sim.field.mirror.channel
        ch.params = dataclasses.replace(ch.params, delta_inf=1.0)
        g.sim.flight_step(4)
        for _ in range(4):
            g.sim.slot_step(np.full(7, g.sim.bandwidth_hz / 7))
        with pytest.raises(LockstepError, match=r"iot_field's slot 1 of period 1 differs from the planner's "
                                                r"mirror of the field in noise_factor"):
            g.sim._settle()
    finally:
        g.close()


def test_a_split_with_no_slot_begun_begins_its_slots(graph):
    from hdrl_interfaces.records import header_of

    """The node takes a split with no begin before it as the begin of its slots at its cell: it
    draws their channels (published before the slot record) and applies the splits.  Splits past the
    period's last slot are refused, and nothing changes."""
    from hdrl_planner.ros.proxies import LockstepError

    sim, link, field = graph.sim, graph.sim.link, graph.sim.field
    sim.reset(2)
    graph.sim.uav.fly(4)  # hover at scenario 1's start cell (1, 14), no begin sent
    equal = {"bandwidth_hz": np.full(7, sim.bandwidth_hz / 7)}
    before = graph.field.sim.remaining_mb.copy()
    link.slot = 3
    two = field.schemas["split"].encode(link.header(link.slot_stamp()), [equal] * 2, cell_x=1, cell_y=14)
    with pytest.raises(LockstepError, match=r"iot_field refused .*2 splits from slot 3.0: a flight period has 4 "
                                            r"slots \(0-based\)"):
        link.request("iot_field", field._split_pub, two, field._slot, "a test split")
    assert np.array_equal(before, graph.field.sim.remaining_mb)
    link.slot = 0
    msg = field.schemas["split"].encode(link.header(link.slot_stamp()), [equal] * 2, cell_x=1, cell_y=14)
    slot = link.request("iot_field", field._split_pub, msg, field._slot, "a test split")
    (channel,) = link.wait_replies("iot_field", field._channel_key, header_of(msg)[1], 1, "its channels")
    _, rows = field.schemas["channel"].decode(channel)
    _, outcomes = field.schemas["slot"].decode(slot)
    # by hand, with the field's own model: draw two slots at (1, 14) from seed 2, apply the splits
    mine = field_model(graph, 2)
    drawn = mine.draw_slots((1, 14), 2)
    assert [r["signal_w"].tobytes() for r in rows] == [c.signal_w.tobytes() for c in drawn]
    for c, out in zip(drawn, outcomes):
        assert mine.apply_split(equal["bandwidth_hz"], channel=c).collected_mb.tobytes() == out["collected_mb"].tobytes()


def test_bad_node_parameters_are_config_errors(ros_ctx):
    from rclpy.parameter import Parameter

    from uav_sim.node import UavSimNode

    with pytest.raises(ConfigError, match="cannot read"):
        UavSimNode(context=ros_ctx, parameter_overrides=[Parameter("scenario", value="/nonexistent.yaml")])
    with pytest.raises(ConfigError, match="unknown key"):
        UavSimNode(context=ros_ctx, parameter_overrides=[Parameter("overrides", value=["uav.nope=1"])])


# ---- policies for the planner node ---------------------------------------------------------------
def test_load_policy():
    from hdrl_planner.policies import GreedyPolicy, HoverPolicy
    from hdrl_planner.ros.policy import load_policy, policy_names, register_policy_loader

    assert isinstance(load_policy("hover"), HoverPolicy) and isinstance(load_policy("greedy"), GreedyPolicy)
    assert {"hover", "random", "greedy", "learned"} <= set(policy_names())
    with pytest.raises(ConfigError, match="unknown"):
        load_policy("nope")
    with pytest.raises(ConfigError, match="takes no model_path"):
        load_policy("greedy", "x.pt")
    with pytest.raises(ConfigError, match="cannot load"):
        load_policy("no_such_module:factory")
    register_policy_loader("test-hover", lambda path, cfg: HoverPolicy())
    assert isinstance(load_policy("test-hover"), HoverPolicy)
    assert isinstance(load_policy(f"{__name__}:hover_factory", "some/path"), HoverPolicy)
    with pytest.raises(ConfigError):
        load_policy("learned", "/nonexistent/model.pt")


def hover_factory(model_path, config):
    """A ``package.module:factory`` policy plug-in for test_load_policy."""
    from hdrl_planner.policies import HoverPolicy

    assert model_path == "some/path" and config is not None
    return HoverPolicy()


def test_no_command_record_kills_a_node(graph):
    """Any float64 vector under any label, in the current session or not, sent to any command
    handler: the node refuses or ignores it (or runs it if it is a valid command) and keeps running;
    a real episode afterwards equals the in-process one."""
    from hypothesis import HealthCheck, example, given, settings
    from hypothesis import strategies as st

    from hdrl_planner.ros.protocol import Schema

    handlers = {"uav reset": graph.uav.on_reset, "fly": graph.uav.on_fly, "field reset": graph.field.on_reset,
                "begin": graph.field.on_begin, "split": graph.field.on_split}
    names = ["UAV_RESET", "UAV_FLY", "FIELD_RESET", "FIELD_BEGIN", "FIELD_SPLIT", "OTHER"]
    graph.sim.reset(0)  # a session with an episode, so that commands get past the session check
    session, seq = graph.sim.link.session, [10**6]

    @example(handler="uav reset", name="UAV_RESET", ours=False, values=[0.0, float("inf")],
             stamp_period_slot=[0.0, 0.0, 0.0])  # int(inf) raised
    @example(handler="begin", name="FIELD_BEGIN", ours=True, values=[float("nan"), 1.0, 4.0],
             stamp_period_slot=[0.0, 0.0, 0.0])  # int(nan) too
    @example(handler="fly", name="UAV_FLY", ours=True, values=[1.0], stamp_period_slot=[float("inf"), 0.0, 0.0])
    @example(handler="field reset", name="FIELD_RESET", ours=True, values=[0.0],
             stamp_period_slot=[1e30, 0.0, 0.0])  # a valid reset stamped beyond int32 seconds: publishing raised
    @settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(handler=st.sampled_from(sorted(handlers)), name=st.sampled_from(names), ours=st.booleans(),
           values=st.lists(st.floats(width=64), max_size=40),
           stamp_period_slot=st.one_of(st.just([0.0, 0.0, 0.0]), st.lists(st.floats(width=64), min_size=3, max_size=3)))
    def send(handler, name, ours, values, stamp_period_slot):
        seq[0] += 1  # a new command each time (a repeated seq is answered from the cache)
        header = [float(session if ours else 7), float(seq[0]), *stamp_period_slot]
        fields = [f"f{k}" for k in range(len(values))]
        msg = Schema(name, fields).encode(header, **dict(zip(fields, values)))
        handlers[handler](msg)  # must not raise

    send()
    from hdrl_planner.runner import run_episode

    graph.sim.link.session += 1  # the nodes took seqs beyond the client's: a new session starts over

    cfg = load_config()
    want = run_episode(MissionSim(load_scenario(1, cfg), cfg), make_policy("greedy"), 0)
    assert run_episode(graph.sim, make_policy("greedy"), 0) == want
