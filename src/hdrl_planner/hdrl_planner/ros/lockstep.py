"""MissionSim over the ROS 2 graph, in lockstep: ``make_sim(..., backend="ros")``.

:class:`RosMissionSim` is :class:`~hdrl_planner.mission.MissionSim` with the ROS proxies as its UAV
and field (:mod:`hdrl_planner.ros.proxies`): the ``uav_sim`` and ``iot_field`` nodes hold the state,
the episode logic and the rewards stay in MissionSim.  It also publishes ``mission/episode`` (at
reset), ``mission/period`` (per flight period) and ``mission/summary`` (at the end), and, when
asked, ``/clock``.

:func:`make_ros_sim` (what ``hdrl episode --backend ros`` uses) by default *spawns* the two nodes as
separate OS processes under a private namespace, through :class:`~hdrl_planner.ros.supervisor.Supervisor`
(process groups, parent-death signal), waits for discovery, and stops them on :meth:`close`.
The scenario and config travel to the nodes as YAML files; node and client check that they agree
(fingerprint) at every reset.  How much the client waits for the nodes is ``mirror``
(:func:`make_ros_sim`): with ``"all"`` it runs the nodes' own code beside them and checks every
reply one flight period behind, so the nodes still compute every step and any difference fails
the run.
"""

from __future__ import annotations

import itertools
import json
import os
import shutil
import tempfile
import weakref
from pathlib import Path
from typing import Any, Callable

import yaml

from hdrl_interfaces.config import Config, config_from_dict, config_to_dict, load_config
from ..mission import FlightStep, MissionSim, SlotStep
from uav_sim.flight import flight_outcome
from hdrl_interfaces.scenario import Scenario, load_scenario, scenario_from_dict
from hdrl_interfaces.rosenv import ros_env
from hdrl_interfaces import topics as T
from hdrl_interfaces.records import fingerprint, mission_period_schema, scenario_to_dict
from .proxies import LockstepError, LockstepLink, RosFieldProxy, RosUavProxy

__all__ = ["LockstepError", "RosMissionSim", "make_ros_mission", "make_ros_sim"]

_graph_ids = itertools.count(1)


class RosMissionSim(MissionSim):
    """MissionSim whose UAV and field are the ROS nodes (see the module docstring)."""

    def __init__(self, scenario: Scenario, config: Config, link: LockstepLink,
                 closer: Callable[[], None] | None = None, mirror: str = "field") -> None:
        self.fingerprint = fingerprint(scenario, config)
        uav = RosUavProxy(link, scenario.world, config.uav_params(), self.fingerprint, mirror=mirror == "all")
        field = RosFieldProxy(link, scenario, config, self.fingerprint, mirror)
        super().__init__(scenario, config, uav, field)
        self.link = link
        node = link.node
        self._episode_pub = node.create_publisher(T.MISSION_EPISODE.msg_type, T.MISSION_EPISODE.name,
                                                  T.MISSION_EPISODE.qos)
        self._period_pub = node.create_publisher(T.MISSION_PERIOD.msg_type, T.MISSION_PERIOD.name,
                                                 T.MISSION_PERIOD.qos)
        self._summary_pub = node.create_publisher(T.MISSION_SUMMARY.msg_type, T.MISSION_SUMMARY.name,
                                                  T.MISSION_SUMMARY.qos)
        link.observed += [self._episode_pub, self._period_pub, self._summary_pub]
        self._period_schema = mission_period_schema()
        self._option = -1
        self._closer = closer
        self._finalizer = weakref.finalize(self, closer) if closer is not None else None
        self.supervisor = None  # make_ros_sim(spawn=True): the Supervisor of the node processes
        self.namespace, self.domain_id = "", None

    def _run_pending_work(self) -> None:
        """The work of :meth:`while_next_step` runs after the step's command is published, while its
        reply is awaited (:meth:`LockstepLink.request`)."""
        self.link.while_waiting += self._pending_work
        self._pending_work = []

    # ---- the episode, as MissionSim, plus the mission topics -----------------------------------
    def reset(self, seed: int = 0) -> None:
        super().reset(seed)
        from std_msgs.msg import String

        setup = {"scenario": scenario_to_dict(self.scenario), "config": config_to_dict(self.config),
                 "seed": self.seed, "start": list(self.cell), "fingerprint": f"{self.fingerprint:012x}",
                 "session": self.link.session, "stamp_ns": self.link.time.base_ns}
        self._episode_pub.publish(String(data=json.dumps(setup)))

    def flight_step(self, option: int) -> FlightStep:
        # mirror "field" / "none": where the flight ends is known before uav_sim answers
        # (uav_sim.flight.flight_outcome: the map alone decides it), so the period's channels are
        # asked of iot_field right after the flight command: the two nodes answer in parallel, one
        # round trip instead of two.  The node draws the same random numbers either way; begin_slot
        # checks the cell uav_sim reports.  The splits then go out without waiting
        # (RosFieldProxy.apply_split): one round trip per period.
        if self.field.mirror_mode == "all":  # nothing to ask: the mirrors fly and draw; check the nodes one period behind
            self.link.check_nodes(f"starting the flight of period {self.link.period + 2}")
            self._settle(before_period=self.link.period)
        else:
            cell, _collided, landed = flight_outcome(self.world, self.cell, self.check_option(option))
            if not landed:
                self.link.while_waiting.insert(0, lambda: self.field.begin_early(cell))
        step = super().flight_step(option)
        self._option = int(option)
        if step.terminated:
            self._period_closed()
        return step

    def slot_step(self, bandwidth_hz: Any) -> SlotStep:
        step = super().slot_step(bandwidth_hz)
        if step.period_done:
            self._period_closed()
        return step

    def _period_closed(self) -> None:
        link, t = self.link, self.totals
        if self._period_pub.get_subscription_count():  # volatile: built only when someone listens
            header = [link.session, link.seq, link.time.at(link.period, 0), link.period, 0]
            self._period_pub.publish(self._period_schema.encode(
                header, option=self._option, collided=float(self.last_collision), r_f=self._r_f,
                r_up=t.r_up_history[-1], reward_total=t.reward, energy=self.energy, cell_x=self.cell[0],
                cell_y=self.cell[1], done=float(self.done), landed=float(t.landed), crashed=float(t.crashed)))
        if self.done:
            from std_msgs.msg import String

            self._settle()  # the nodes' replies to the last commands, checked
            link.end_episode(t.flight_periods)
            self._summary_pub.publish(String(data=json.dumps(self.summary())))

    def _settle(self, before_period: int | None = None) -> None:
        """Check the nodes' replies not checked yet against the mirrors (those of periods before
        ``before_period``; None: all)."""
        self.uav.settle(before_period)
        self.field.settle(before_period)

    def flush(self, timeout_s: float = 2.0) -> bool:
        """Wait until the mission topics are acknowledged by their (reliable) subscribers."""
        from rclpy.duration import Duration

        ok = True
        for pub in (self._episode_pub, self._period_pub, self._summary_pub):
            ok = pub.wait_for_all_acked(Duration(seconds=timeout_s)) and ok
        return ok

    def close(self) -> None:
        """Stop what :func:`make_ros_sim` started (nodes, context); safe to call twice."""
        if self._finalizer is not None:
            self._finalizer()

    def __enter__(self) -> RosMissionSim:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def make_ros_mission(scenario: Scenario, config: Config, node, executor, *, step_timeout_s: float = 5.0,
                     fast_wait: bool = True, watch: Callable[[], None] | None = None, publish_clock: bool = False,
                     real_time_factor: float = 0.0, closer: Callable[[], None] | None = None,
                     mirror: str = "field") -> RosMissionSim:
    """A RosMissionSim whose proxies live on an existing ``node`` (spun by ``executor``).

    Used by the planner node and the in-process tests.  Call ``sim.link.wait_for_graph(timeout)``
    before the first reset when the nodes may still be starting.  ``mirror``: see :func:`make_ros_sim`
    (default ``"field"``: the planner node takes the channels and flights from the nodes).
    """
    link = LockstepLink(node, executor, config, step_timeout_s=step_timeout_s, fast_wait=fast_wait, watch=watch,
                        publish_clock=publish_clock, real_time_factor=real_time_factor)
    return RosMissionSim(scenario, config, link, closer, mirror)


def write_mission_files(scenario: Scenario, config: Config, directory: Path) -> tuple[Path, Path]:
    """The scenario and config as YAML files the nodes load; checked to read back identical."""
    sc_path, cfg_path = directory / "scenario.yaml", directory / "config.yaml"
    sc_data, cfg_data = scenario_to_dict(scenario), config_to_dict(config)
    sc_path.write_text(yaml.safe_dump(sc_data, sort_keys=False))
    cfg_path.write_text(yaml.safe_dump(cfg_data, sort_keys=False))
    cfg_back = config_from_dict(yaml.safe_load(cfg_path.read_text()), str(cfg_path))
    sc_back = scenario_from_dict(yaml.safe_load(sc_path.read_text()), str(sc_path), cfg_back)
    if cfg_back != config or fingerprint(sc_back, cfg_back) != fingerprint(scenario, config):
        raise LockstepError("the scenario/config did not survive the YAML round trip to the nodes")
    return sc_path, cfg_path


def make_ros_sim(scenario: Scenario | str | int = 1, config: Config | None = None, *, spawn: bool = True,
                 domain_id: int | None = None, namespace: str | None = None, step_timeout_s: float = 5.0,
                 startup_timeout_s: float = 30.0, real_time_factor: float = 0.0, publish_clock: bool = False,
                 fast_wait: bool = True, echo: bool = False, node_args: tuple[str, ...] = (),
                 mirror: str = "all") -> RosMissionSim:
    """A :class:`RosMissionSim` over ``uav_sim`` and ``iot_field`` nodes; ``close()`` it when done.

    spawn:        start the two nodes as OS processes (default); else use running nodes
    domain_id:    ROS_DOMAIN_ID of the client and spawned nodes (default: the environment's, else 0)
    namespace:    ROS namespace of the graph (default: a fresh ``/hdrl_<pid>_<n>`` when spawning, so
                  concurrent graphs on one domain cannot cross-talk; ``""`` otherwise)
    step_timeout_s:    a node that does not answer a step within this raises LockstepError
    startup_timeout_s: how long to wait for the nodes to come up (discovery)
    real_time_factor:  0 = as fast as lockstep allows; 1 = wall-clock pace of sim time
    publish_clock:     publish /clock (absolute name; off by default: several sims may share a domain)
    echo:         print the nodes' output, prefixed with their names
    node_args:    extra ``--ros-args`` for the spawned nodes (e.g. ``("--log-level", "debug")``)
    mirror:       how much of the nodes' work the planner repeats in-process, with the nodes' own
                  code, to avoid waiting for them (every reply is checked against it, bit for bit;
                  a difference raises LockstepError; :class:`~hdrl_planner.ros.proxies.RosFieldProxy`):
                  "all" (default): the UAV and the field, channels included (drawn from the
                  episode's seed as the node draws them): within an episode the planner never
                  waits, the nodes run beside it and are checked one flight period behind;
                  "field": the splits only; the channels and the flight are awaited, one round
                  trip per period (what the planner node does);
                  "none": every reply is awaited and the nodes' numbers are taken (nodes with
                  their own UAV or field model)
    """
    from .graph import mirror_problem

    if problem := mirror_problem(mirror):  # before any node is spawned
        raise ValueError(f"mirror {problem}")
    ros_env()  # discovery range (LOCALHOST when unset), for our context and (inherited) the nodes
    config = config or load_config()
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, config)
    if domain_id is None:
        domain_id = int(os.environ.get("ROS_DOMAIN_ID", "0") or 0)
    if namespace is None:
        namespace = f"/hdrl_{os.getpid()}_{next(_graph_ids)}" if spawn else ""
    if namespace and not namespace.startswith("/"):
        namespace = "/" + namespace

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    resources: dict[str, Any] = {}

    def closer() -> None:
        executor, node, ctx, sup, tmp = (resources.pop(k, None) for k in ("executor", "node", "ctx", "sup", "tmp"))
        try:
            if executor is not None:
                executor.shutdown(timeout_sec=1.0)
            if node is not None:
                node.destroy_node()
            if ctx is not None:
                ctx.try_shutdown()
        finally:
            try:
                if sup is not None:
                    sup.stop()
            finally:
                if tmp is not None:
                    shutil.rmtree(tmp, ignore_errors=True)

    try:
        watch = None
        if spawn:
            from .run import command_for
            from .supervisor import NodeSpec, Supervisor

            tmp = Path(tempfile.mkdtemp(prefix="hdrl_lockstep_"))
            resources["tmp"] = tmp
            sc_path, cfg_path = write_mission_files(scenario, config, tmp)
            ros_args = ["--ros-args", "-r", f"__ns:={namespace or '/'}", "-p", f"scenario:={sc_path}",
                        "-p", f"config:={cfg_path}", *node_args]
            specs = [NodeSpec(T.UAV_NODE, command_for("uav_sim", "uav_sim_node", ros_args),
                              ros_name=f"{namespace}/{T.UAV_NODE}"),
                     NodeSpec(T.FIELD_NODE, command_for("iot_field", "iot_field_node", ros_args),
                              ros_name=f"{namespace}/{T.FIELD_NODE}")]
            sup = Supervisor(specs, tmp, domain_id=domain_id, echo=echo,
                             ros_log_dir=os.environ.get("ROS_LOG_DIR") or tmp / "ros_log",
                             sigint_timeout=3.0, sigterm_timeout=2.0)
            resources["sup"] = sup
            sup.start()
            watch = sup.check
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=domain_id, signal_handler_options=SignalHandlerOptions.NO)
        resources["ctx"] = ctx
        node = rclpy.create_node(T.LOCKSTEP_NODE, namespace=namespace or None, context=ctx,
                                 start_parameter_services=False)
        resources["node"] = node
        executor = SingleThreadedExecutor(context=ctx)
        resources["executor"] = executor
        executor.add_node(node)
        sim = make_ros_mission(scenario, config, node, executor, step_timeout_s=step_timeout_s, fast_wait=fast_wait,
                               watch=watch, publish_clock=publish_clock, real_time_factor=real_time_factor,
                               closer=closer, mirror=mirror)
        sim.supervisor = resources.get("sup")
        sim.namespace, sim.domain_id = namespace, domain_id
        sim.link.wait_for_graph(startup_timeout_s, f" (domain {domain_id}, namespace '{namespace or '/'}')")
        return sim
    except BaseException:
        closer()
        raise
