"""ROS 2 conventions: one graph description for ``hdrl bringup`` and the launch file, parameter
files found through the ament index, parameters readable (and, where honoured, writable) through the
standard parameter services, sensor_msgs semantics of uav/battery."""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from hdrl_planner.ros import graph as G

from helpers import REPO

ROS_TEST_DOMAIN = 26
LAUNCH_FILE = REPO / "src" / "hdrl_planner" / "launch" / "bringup.launch.py"
PACKAGE_PARAMS = {"uav_sim": REPO / "src/uav_sim/uav_sim/config/uav_sim.yaml",
                  "iot_field": REPO / "src/iot_field/iot_field/config/iot_field.yaml",
                  "planner": REPO / "src/hdrl_planner/hdrl_planner/config/planner.yaml"}


def load_launch_file():
    spec = importlib.util.spec_from_file_location("hdrl_bringup_launch", LAUNCH_FILE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)  # imports no `launch` (not installed here)
    return mod


# ---- one graph description ---------------------------------------------------------------------------
def test_launch_file_builds_the_graph_bringup_runs(tmp_path, monkeypatch):
    from hdrl_planner.cli import build_parser
    from hdrl_planner.ros.cli_infra import bringup_specs, bringup_values
    from hdrl_planner.ros.run import command_for

    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    launch = load_launch_file()
    assert "launch" not in sys.modules or not hasattr(launch, "LaunchDescription")
    assert set(launch.ARGUMENTS) >= {"scenario", "policy", "seed", "real_time_factor", "record"}
    for record in (True, False):
        argv = ["bringup", "--scenario", "2", "--policy", "hover", "--seed", "7", "--real-time-factor", "0.5"]
        args = build_parser().parse_args(argv + ([] if record else ["--no-record"]))
        described = launch.describe({"scenario": "2", "policy": "hover", "seed": "7", "real_time_factor": "0.5",
                                     "record": "true" if record else "false"})
        assert described == G.graph_nodes(bringup_values(args), record=record)
        assert [n.label for n in described] == ["uav_sim", "iot_field", "planner"]
        planner = described[-1]
        assert planner.parameters == {"scenario": "2", "seed": 7, "policy": "hover", "real_time_factor": 0.5,
                                      "extra_subscribers": 1 if record else 0}
        # every node waits for the recorder: the planner on the graph, the sims on their own topics
        assert described[0].parameters == described[1].parameters == {"scenario": "2",
                                                                       "extra_subscribers": 1 if record else 0}
        assert planner.params_file == PACKAGE_PARAMS["planner"]  # package data (no ament index here)
        # bringup starts exactly these nodes, with these names, files and parameters
        specs = [s for s in bringup_specs(bringup_values(args), tmp_path, record=record) if s.name != "recorder"]
        assert [(s.name, s.ros_name, s.stage) for s in specs] == [(n.label, "/" + n.name, n.stage) for n in described]
        for s, n in zip(specs, described):
            assert s.cmd == command_for(n.package, n.executable, G.ros_args(n))
        assert " ".join(specs[-1].cmd).endswith(
            f"--ros-args -r __node:=planner --params-file {PACKAGE_PARAMS['planner']} -p scenario:='2' -p seed:=7 "
            "-p policy:='hover' -p real_time_factor:=0.5 -p extra_subscribers:=" + ("1" if record else "0"))
    defaults = launch.describe({})
    assert defaults[-1].parameters == defaults[0].parameters == {"extra_subscribers": 1}
    assert launch.describe({"params_dir": str(REPO / "ros2_ws" / "config")})[0].params_file == \
        REPO / "ros2_ws" / "config" / "uav_sim.yaml"


def test_params_files_through_the_ament_index_else_package_data(tmp_path, monkeypatch):
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    for label, path in PACKAGE_PARAMS.items():
        assert G.params_file(label) == path  # no ament index: the package data
        assert (REPO / "ros2_ws" / "config" / f"{label}.yaml").resolve() == path.resolve()
    # an install space that has uav_sim (with its config) and hdrl_planner (without a planner.yaml)
    prefix = tmp_path / "install"
    index = prefix / "share" / "ament_index" / "resource_index" / "packages"
    index.mkdir(parents=True)
    for pkg in ("uav_sim", "hdrl_planner"):
        (index / pkg).write_text("")
        (prefix / "share" / pkg / "config").mkdir(parents=True)
    installed = prefix / "share" / "uav_sim" / "config" / "uav_sim.yaml"
    installed.write_text(PACKAGE_PARAMS["uav_sim"].read_text())
    env = {"AMENT_PREFIX_PATH": str(prefix)}
    assert G.ament_share_dir("uav_sim", env) == prefix / "share" / "uav_sim"
    assert G.ament_share_dir("iot_field", env) is None
    assert G.params_file("uav_sim", env=env) == installed
    assert G.params_file("iot_field", env=env) == PACKAGE_PARAMS["iot_field"]  # not in the index
    assert G.params_file("planner", env=env) == PACKAGE_PARAMS["planner"]  # in the index, no file there
    assert "AMENT_PREFIX_PATH" not in os.environ  # the lookup left our environment alone
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    assert G.graph_nodes({})[0].params_file == installed
    assert G.params_file("uav_sim", params_dir=tmp_path) is None  # --params-dir without the file


# ---- parameters through the standard services ----------------------------------------------------------
def _expected_parameters() -> dict[str, dict]:
    """Node -> {name: (ParameterType, value)} for the graph started with the packages' files."""
    from rcl_interfaces.msg import ParameterType as PT

    files = {label: yaml.safe_load(p.read_text())[label]["ros__parameters"] for label, p in PACKAGE_PARAMS.items()}
    common = {"use_sim_time": (PT.PARAMETER_BOOL, False), "start_type_description_service": (PT.PARAMETER_BOOL, True),
              "scenario": (PT.PARAMETER_STRING, "1"), "config": (PT.PARAMETER_STRING, ""),
              "overrides": (PT.PARAMETER_STRING_ARRAY, [])}
    sims = {**common, "extra_subscribers": (PT.PARAMETER_INTEGER, 1)}  # bringup records: 1
    uav = {**sims, "viewer_rate_hz": (PT.PARAMETER_DOUBLE, files["uav_sim"]["viewer_rate_hz"]),
           "path_rate_hz": (PT.PARAMETER_DOUBLE, 2.0)}
    field = {**sims, "marker_rate_hz": (PT.PARAMETER_DOUBLE, 2.0),
             "sinr_grid_range_db": (PT.PARAMETER_DOUBLE_ARRAY, [-50.0, 70.0])}
    planner = {**common, "seed": (PT.PARAMETER_INTEGER, 0), "policy": (PT.PARAMETER_STRING, "hover"),
               "model_path": (PT.PARAMETER_STRING, ""), "real_time_factor": (PT.PARAMETER_DOUBLE, 1.0),
               "step_timeout_s": (PT.PARAMETER_DOUBLE, 5.0), "startup_timeout_s": (PT.PARAMETER_DOUBLE, 30.0),
               "extra_subscribers": (PT.PARAMETER_INTEGER, 1), "linger_s": (PT.PARAMETER_DOUBLE, 3.0),
               "mirror": (PT.PARAMETER_STRING, "field")}
    recorder = {k: common[k] for k in ("use_sim_time", "start_type_description_service")}  # no parameters of its own
    for label, want in (("uav_sim", uav), ("iot_field", field)):
        for k, v in files[label].items():  # the files' values are what the nodes hold (but what bringup sets)
            assert want[k][1] == (1 if k == "extra_subscribers" else v), (label, k)
    return {"uav_sim": uav, "iot_field": field, "planner": planner, G.RECORDER_NAME: recorder}


def _value(pv):
    from rcl_interfaces.msg import ParameterType as PT

    return {PT.PARAMETER_BOOL: pv.bool_value, PT.PARAMETER_INTEGER: pv.integer_value,
            PT.PARAMETER_DOUBLE: pv.double_value, PT.PARAMETER_STRING: pv.string_value,
            PT.PARAMETER_DOUBLE_ARRAY: list(pv.double_array_value),
            PT.PARAMETER_STRING_ARRAY: list(pv.string_array_value)}.get(pv.type, "<unexpected type>")


@pytest.mark.slow
def test_parameter_services_and_runtime_changes(tmp_path, ros_env_vars):
    """Each node a real process: list_parameters + get_parameters return every parameter with its
    declared type and value; a read-only one refuses a set; real_time_factor set at runtime changes
    the planner's pace (1 -> 0: the mission then runs to its end at full speed)."""
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from rosgraph_msgs.msg import Clock

    from hdrl_planner.ros import topics as T
    from hdrl_planner.ros.supervisor import NodeSpec, Supervisor
    from hdrl_planner.ros.run import command_for

    expected = _expected_parameters()
    # linger_s 3: after real_time_factor is set to 0 the rest of the mission takes about a second, and
    # the read-back below must reach a planner that is still up (with 0 it raced the planner's exit)
    values = {"policy": "hover", "real_time_factor": 1.0, "linger_s": 3.0}
    specs = [NodeSpec("recorder", [sys.executable, *G.recorder_args(tmp_path / "bag")], ros_name="/" + G.RECORDER_NAME,
                      stage=0, stop_order=1)]  # the graph of `hdrl bringup`
    specs += [NodeSpec(n.label, command_for(n.package, n.executable, G.ros_args(n)), ros_name="/" + n.name,
                       stage=n.stage, may_exit=n.label == "planner")
              for n in G.graph_nodes(values, record=True)]
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_env_vars, signal_handler_options=SignalHandlerOptions.NO)
    client = rclpy.create_node("param_probe", context=ctx)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(client)
    clock: list[tuple[float, int]] = []
    client.create_subscription(Clock, T.CLOCK.name, lambda m: clock.append(
        (time.monotonic(), m.clock.sec * 10**9 + m.clock.nanosec)), T.CLOCK.qos)

    def call(srv_type, name, request, timeout=10.0):
        cli = client.create_client(srv_type, name)
        try:
            assert cli.wait_for_service(timeout_sec=timeout), f"no service {name}"
            fut = cli.call_async(request)
            executor.spin_until_future_complete(fut, timeout_sec=timeout)
            assert fut.done(), f"{name} did not answer"
            return fut.result()
        finally:
            client.destroy_client(cli)

    def set_param(node, name, ptype, **value):
        req = SetParameters.Request(parameters=[Parameter(name=name, value=ParameterValue(type=ptype, **value))])
        return call(SetParameters, f"/{node}/set_parameters", req).results[0]

    try:
        with Supervisor(specs, tmp_path, domain_id=ros_env_vars, echo=False, ready_timeout=30) as sup:
            for node, want in expected.items():
                names = call(ListParameters, f"/{node}/list_parameters", ListParameters.Request()).result.names
                assert sorted(names) == sorted(want), node
                got = call(GetParameters, f"/{node}/get_parameters", GetParameters.Request(names=list(names))).values
                assert len(got) == len(names), f"{node}: get_parameters answered {len(got)} of {len(names)}"
                assert {n: (v.type, _value(v)) for n, v in zip(names, got)} == want, node
            # read-only parameters refuse a set; the value stays
            res = set_param("planner", "seed", ParameterType.PARAMETER_INTEGER, integer_value=5)
            assert not res.successful and "read-only" in res.reason
            res = set_param("uav_sim", "scenario", ParameterType.PARAMETER_STRING, string_value="2")
            assert not res.successful and "read-only" in res.reason
            res = set_param("planner", "real_time_factor", ParameterType.PARAMETER_DOUBLE, double_value=-1.0)
            assert not res.successful and "real_time_factor" in res.reason  # checked like at start-up
            # writable: path_rate_hz is honoured by uav_sim, real_time_factor by the planner
            assert set_param("uav_sim", "path_rate_hz", ParameterType.PARAMETER_DOUBLE, double_value=4.0).successful
            # at real_time_factor 1 sim time runs at wall-clock pace
            deadline = time.monotonic() + 20
            while len(clock) < 2 or clock[-1][1] < 2 * 10**9:
                assert time.monotonic() < deadline and sup.alive("planner"), "no /clock from the planner"
                executor.spin_once(timeout_sec=0.05)
            t0, s0 = clock[-1]
            while time.monotonic() < t0 + 1.5:
                executor.spin_once(timeout_sec=0.05)
            t1, s1 = clock[-1]
            rate = (s1 - s0) / 1e9 / (t1 - t0)
            assert 0.3 < rate < 1.7, f"sim/wall rate {rate:.2f} at real_time_factor 1"
            assert s1 < 20 * 10**9  # a hover mission lasts 90 s of sim time
            t_set = time.monotonic()
            assert set_param("planner", "real_time_factor", ParameterType.PARAMETER_DOUBLE, double_value=0.0).successful
            got = call(GetParameters, "/planner/get_parameters", GetParameters.Request(names=["real_time_factor"]))
            assert got.values[0].double_value == 0.0
            codes = sup.wait(["planner"], timeout=40)  # the other 70+ s of sim time at full speed
            assert codes == {"planner": 0}, sup.tail("planner")
            assert time.monotonic() - t_set < 40
            log = (tmp_path / "logs" / "planner.log").read_text()
            assert "parameter real_time_factor set to 0.0" in log and "after 90 flight periods" in log
            assert "parameter path_rate_hz set to 4.0" in (tmp_path / "logs" / "uav_sim.log").read_text()
    finally:
        executor.shutdown()
        client.destroy_node()
        ctx.try_shutdown()


def test_writable_rates_are_applied_and_checked(ros_env_vars):
    """In-process: the writable rate parameters (re)create their timers; bad values are refused."""
    import rclpy
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    from iot_field.node import IoTFieldNode
    from uav_sim.node import UavSimNode

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_env_vars, signal_handler_options=SignalHandlerOptions.NO)
    nodes = []
    try:
        uav = UavSimNode(context=ctx, namespace=f"/w{os.getpid()}")
        field = IoTFieldNode(context=ctx, namespace=f"/w{os.getpid()}")
        nodes += [uav, field]
        assert uav._viewer_timer is None and uav.path_interval_s == 0.5
        assert uav.set_parameters([Parameter("viewer_rate_hz", value=4.0)])[0].successful
        assert uav._viewer_timer.timer_period_ns == 250_000_000
        assert uav.set_parameters([Parameter("path_rate_hz", value=0)])[0].successful  # an int is a number
        assert uav.path_interval_s == 0.0 and uav.get_parameter("path_rate_hz").value == 0
        res = uav.set_parameters([Parameter("viewer_rate_hz", value=-1.0)])[0]
        assert not res.successful and res.reason == "parameter viewer_rate_hz: must be >= 0, got -1"
        res = uav.set_parameters([Parameter("path_rate_hz", value="fast")])[0]
        assert not res.successful and "expected a number" in res.reason and uav.path_interval_s == 0.0
        assert uav.set_parameters([Parameter("viewer_rate_hz", value=0.0)])[0].successful
        assert uav._viewer_timer is None
        assert field._marker_timer.timer_period_ns == 500_000_000
        assert field.set_parameters([Parameter("marker_rate_hz", value=10.0)])[0].successful
        assert field._marker_timer.timer_period_ns == 100_000_000
        res = field.set_parameters([Parameter("sinr_grid_range_db", value=[0.0, 1.0])])[0]
        assert not res.successful and "read-only" in res.reason
    finally:
        for n in nodes:
            n.destroy_node()
        ctx.try_shutdown()


def test_a_signal_during_a_callback_is_a_clean_shutdown(ros_env_vars):
    """In-process: when SIGINT/SIGTERM shuts the context down while a lockstep callback is still
    publishing (uav_sim publishing its views after a flight reply, seen in CI as exit code 1 with
    RCLError "publisher's context is invalid"), the spin ends with ExternalShutdownException -- the
    clean-shutdown path of run_node -- and a callback's own error, context intact, is still raised."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions
    from std_msgs.msg import String

    from hdrl_interfaces.fastwait import spin_lockstep

    for fail in ("shutdown", "own error"):
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=ros_env_vars, signal_handler_options=SignalHandlerOptions.NO)
        node = rclpy.create_node("shutdown_probe", namespace=f"/s{os.getpid()}", context=ctx)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        pub = node.create_publisher(String, "probe", 10)
        after = node.create_publisher(String, "after", 10)

        def callback(msg, fail=fail):
            if fail == "own error":
                raise ValueError("the node's own bug")
            ctx.shutdown()  # what rclpy's signal handler does on SIGTERM
            after.publish(String(data="view"))  # raises RCLError: the context is gone

        sub = node.create_subscription(String, "probe", callback, 10)
        try:
            pub.publish(String(data="command"))
            expected = ExternalShutdownException if fail == "shutdown" else ValueError
            with pytest.raises(expected):
                spin_lockstep(node, executor, [sub])
        finally:
            executor.shutdown()
            node.destroy_node()
            ctx.try_shutdown()
