"""The ``planner`` ROS 2 node: runs one mission over the ``uav_sim`` and ``iot_field`` nodes.

Once per flight period the upper policy picks a flight option (published on ``uav/cmd/fly``),
once per slot the lower policy picks a bandwidth split (``iot_field/cmd/split``); the observation
and state come from the nodes' replies (:class:`~hdrl_planner.ros.lockstep.RosMissionSim`, i.e.
MissionSim over the ROS proxies).  It publishes ``/clock`` as sim time advances (flight period =
1 s, M = 4 slots of 0.25 s), paced by ``real_time_factor`` (1 = wall-clock pace, 2 = twice as
fast, 0 = as fast as lockstep allows), ``mission/period`` per period and, at the end,
``mission/summary`` (JSON of ``MissionSim.summary()``); then it exits with status 0.

Parameters: ``scenario``, ``config``, ``overrides`` (as the other nodes), ``seed``, ``policy``
(hover, random, greedy, learned, or package.module:factory; see :mod:`hdrl_planner.policies`),
``model_path``, ``real_time_factor``, ``step_timeout_s`` (a node that does not answer a step within
it ends the mission with an error naming it, exit status 1), ``startup_timeout_s``,
``extra_subscribers`` (wait for e.g. a bag recorder on every mission topic before starting),
``linger_s`` (stay up after the summary so that late subscribers of the latched summary get it),
``mirror`` (``field``, the default: the flight and the channels come from the nodes' replies, the
splits are applied by the planner's mirror of the field and checked against the node's replies;
``none``: every reply is awaited and taken as it is, for nodes with their own UAV or field model;
``all``: the planner runs the nodes' code beside them and checks them one period behind; see
docs/ROS_GRAPH.md).
Writable at runtime (``ros2 param set``; an on-set callback checks and applies them):
``real_time_factor``, ``step_timeout_s``, ``linger_s``; the others are read-only.

Run: ``hdrl run hdrl_planner planner --ros-args -p scenario:=1 -p policy:=greedy -p real_time_factor:=0.0``
with ``uav_sim_node`` and ``iot_field_node`` running (``hdrl bringup`` starts all three).
"""

from __future__ import annotations

import sys
import time

from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

from hdrl_interfaces.config import ConfigError
from ..runner import format_summary, run_episode
from hdrl_interfaces import topics as T
from .lockstep import make_ros_mission
from hdrl_interfaces.fastwait import shutdown_ends
from hdrl_interfaces.runtime import declare, declare_mission, node_session, nonnegative, positive, print_problems
from ..policies import load_policy, scenario_note
from .graph import mirror_problem
from .proxies import LockstepError


class PlannerNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__(T.PLANNER_NODE, **kwargs)
        # read-only: scenario, config, overrides, seed, policy, model_path, startup_timeout_s,
        # extra_subscribers, mirror (they are used once, at start-up); writable: real_time_factor,
        # step_timeout_s, linger_s
        self.setup = declare_mission(self)
        self.link = None  # the LockstepLink of the mission, once it runs (fly_mission)
        self.seed = int(declare(self, "seed", 0, "episode seed (jammer draw, shadowing, random policy)"))
        self.policy_name = declare(self, "policy", "greedy", "hover, random, greedy, learned or package.module:factory")
        self.model_path = declare(self, "model_path", "", "trained actors file for policy 'learned', or a "
                                  "shipped model's name (many_nodes); '' = the shipped planner for the scenario's node count")
        # writable at runtime (checked and applied by node_common's on-set callback)
        self.real_time_factor = declare(self, "real_time_factor", 1.0,
                                        "sim time speed: 1 = wall clock, larger = faster, 0 = as fast as possible "
                                        "(writable: applies from the next sim time step)",
                                        check=nonnegative, on_set=self._set_real_time_factor)
        self.step_timeout_s = declare(self, "step_timeout_s", 5.0, "max wait for a node's answer to one step, s "
                                      "(writable: applies from the next request)", check=positive,
                                      on_set=self._set_step_timeout)
        self.startup_timeout_s = declare(self, "startup_timeout_s", 30.0, "max wait for the nodes to come up, s",
                                         check=positive)
        self.extra_subscribers = int(declare(self, "extra_subscribers", 0,  # one line: test_colcon greps it
                                             "before starting, wait until every topic of the mission has this "
                                             "many subscribers besides the planner and the simulator nodes "
                                             "(1 with a bag recorder)", check=nonnegative))
        self.linger_s = declare(self, "linger_s", 1.0, "stay up this long after the summary, s (late subscribers "
                                "of the latched mission/summary still get it; writable)", check=nonnegative,
                                on_set=lambda v: setattr(self, "linger_s", v))
        self.mirror = declare(self, "mirror", "field", "what the planner mirrors instead of waiting for the "
                              "nodes: field (default), none (nodes with their own models) or all",
                              check=mirror_problem)
        self.policy = load_policy(self.policy_name, self.model_path, self.setup.config, self.setup.scenario)
        note = scenario_note(self.policy, self.setup.scenario)
        if note:
            self.get_logger().warning(note)

    def _set_real_time_factor(self, value: float) -> None:
        self.real_time_factor = value
        if self.link is not None:
            self.link.set_real_time_factor(value)

    def _set_step_timeout(self, value: float) -> None:
        self.step_timeout_s = value
        if self.link is not None:
            self.link.step_timeout_s = value


def fly_mission(node: PlannerNode, executor) -> int:
    """One mission through the graph: wait for the nodes (and recorder), fly, publish the summary."""
    log = node.get_logger()
    sc, cfg = node.setup.scenario, node.setup.config
    sim = make_ros_mission(sc, cfg, node, executor, step_timeout_s=node.step_timeout_s, publish_clock=True,
                           real_time_factor=node.real_time_factor, mirror=node.mirror)
    node.link = sim.link  # runtime changes of real_time_factor / step_timeout_s now reach it
    sim.link.wait_for_graph(node.startup_timeout_s, extra_subscribers=node.extra_subscribers)
    model = getattr(node.policy, "source", None)  # trained actors: which file (the shipped planner picks by count)
    log.info(f"mission: {sc.name}, policy {node.policy_name}" + (f" ({model})" if model else "")
             + f", seed {node.seed}, real_time_factor {node.real_time_factor:g}")
    summary = run_episode(sim, node.policy, node.seed)
    for line in format_summary(summary).splitlines():
        log.info(line)
    if not sim.flush(2.0):
        log.warning("mission/summary was not acknowledged by every subscriber within 2 s")
    end = time.monotonic() + node.linger_s
    while (left := end - time.monotonic()) > 0:
        executor.spin_once(timeout_sec=min(left, 0.1))
    return 0


def main(args: list[str] | None = None) -> int:
    try:
        with node_session(PlannerNode, args) as (node, executor):
            try:
                with shutdown_ends(node.context):  # Ctrl-C while a step publishes: a clean stop
                    return fly_mission(node, executor)
            except LockstepError as exc:
                node.get_logger().error(f"mission aborted: {exc}")
                return 1
    except ConfigError as exc:
        return print_problems(exc)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0


if __name__ == "__main__":
    sys.exit(main())
