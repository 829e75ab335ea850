"""What the uav_sim, iot_field and planner nodes share: mission parameters, the server end of the
lockstep protocol, and the ``main()`` skeleton (clean SIGINT/SIGTERM shutdown)."""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Callable

import rclpy
from rcl_interfaces.msg import ParameterDescriptor, ParameterType, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import String

from .config import Config, ConfigError, load_config
from .fastwait import spin_lockstep
from .records import ProtocolError, header_of
from .rosenv import ros_env
from .scenario import Scenario, fingerprint, load_scenario


# ---- parameters ----------------------------------------------------------------------------------
# Every parameter is read-only (ParameterDescriptor.read_only) unless the node honours a change at
# runtime: those are declared with ``on_set``, and one on-set-parameters callback per node checks a
# new value (type, ``check``) and applies it (``on_set``) or refuses the whole set with a reason.
Check = Callable[[Any], "str | None"]


def nonnegative(value: float) -> str | None:
    return None if value >= 0 else f"must be >= 0, got {value:g}"


def positive(value: float) -> str | None:
    return None if value > 0 else f"must be > 0, got {value:g}"


def _as_float(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError([f"parameter {name}: expected a number, got {value!r}"])
    return float(value)


def _writable(node: Node) -> dict[str, tuple[Callable[[Any], Any], Check | None, Callable[[Any], None]]]:
    """name -> (convert, check, apply) of the node's writable parameters; installs the callback once."""
    handlers = getattr(node, "_hdrl_writable", None)
    if handlers is None:
        handlers = node._hdrl_writable = {}

        def on_set(params: list[Parameter]) -> SetParametersResult:
            changes = []
            for p in params:
                if p.name not in handlers:
                    continue  # declared now, or not ours (use_sim_time: rclpy's own)
                convert, check, apply = handlers[p.name]
                try:
                    value = convert(p.value)
                except ConfigError as exc:
                    return SetParametersResult(successful=False, reason="; ".join(exc.problems))
                problem = check(value) if check is not None else None
                if problem:
                    return SetParametersResult(successful=False, reason=f"parameter {p.name}: {problem}")
                changes.append((p.name, apply, value))
            for name, apply, value in changes:  # all checked: apply them
                apply(value)
                node.get_logger().info(f"parameter {name} set to {value!r}")
            return SetParametersResult(successful=True)

        node.add_on_set_parameters_callback(on_set)
    return handlers


def declare(node: Node, name: str, default: Any, description: str, *, check: Check | None = None,
            on_set: Callable[[Any], None] | None = None) -> Any:
    """Declare a parameter with a descriptor and return its value (ConfigError if ``check`` fails).

    Read-only unless ``on_set`` is given: then a runtime set is checked (type, ``check``) and
    ``on_set(value)`` applies it.  Float parameters accept integers too (``-p real_time_factor:=0``
    works) and are returned as float; string parameters accept numbers (``-p scenario:=2``) and are
    returned as str.
    """
    read_only = on_set is None
    convert: Callable[[Any], Any] = lambda v: v  # noqa: E731
    if isinstance(default, (float, str)):
        desc = ParameterDescriptor(description=description, read_only=read_only, dynamic_typing=True)
        value = node.declare_parameter(name, default, desc).value
        if isinstance(default, str):
            if isinstance(value, (list, tuple, bytes)) or value is None:
                raise ConfigError([f"parameter {name}: expected a string, got {value!r}"])
            value = str(value)
        else:
            convert = lambda v: _as_float(name, v)  # noqa: E731
            value = convert(value)
    elif isinstance(default, list) and all(isinstance(v, float) for v in default):
        desc = ParameterDescriptor(description=description, read_only=read_only, dynamic_typing=True)
        value = node.declare_parameter(name, default, desc).value
        try:
            value = [float(v) for v in value]
        except (TypeError, ValueError):
            raise ConfigError([f"parameter {name}: expected a list of numbers, got {value!r}"]) from None
    else:
        desc = ParameterDescriptor(description=description, read_only=read_only)
        try:
            value = node.declare_parameter(name, default, desc).value
        except ParameterException as exc:
            raise ConfigError([f"parameter {name}: {exc}"]) from None
    problem = check(value) if check is not None else None
    if problem:
        raise ConfigError([f"parameter {name}: {problem}"])
    if on_set is not None:
        _writable(node)[name] = (convert, check, on_set)
    return value


def declare_string_array(node: Node, name: str, description: str) -> list[str]:
    """A read-only string-array parameter that defaults to [] -- with that value, typed: rclpy
    cannot infer a type from [], and a parameter left unset would make every GetParameters request
    that names it (``ros2 param dump``) answer nothing at all."""
    desc = ParameterDescriptor(description=description, type=ParameterType.PARAMETER_STRING_ARRAY)
    try:
        param = node.declare_parameter(name, Parameter.Type.STRING_ARRAY, desc)
        if param.type_ == Parameter.Type.NOT_SET:  # no override: set the typed empty default
            node.set_parameters([Parameter(name, Parameter.Type.STRING_ARRAY, [])])
    except ParameterException as exc:
        raise ConfigError([f"parameter {name}: {exc}"]) from None
    node.set_descriptor(name, ParameterDescriptor(description=description, read_only=True,
                                                  type=ParameterType.PARAMETER_STRING_ARRAY))
    return list(node.get_parameter(name).value or [])


#: builtin_interfaces/Time.sec is an int32: a command stamped beyond it could not be published.
MAX_STAMP_NS = (2**31 - 1) * 10**9


@dataclass(frozen=True)
class MissionSetup:
    scenario: Scenario
    config: Config
    fingerprint: int


def declare_mission(node: Node) -> MissionSetup:
    """Declare ``scenario``, ``config`` and ``overrides`` and load them (ConfigError on bad input)."""
    scenario_ref = declare(node, "scenario", "1", "1, 2, 3 (built-in) or a scenario YAML path")
    config_path = declare(node, "config", "", "config YAML path ('' = the packaged default.yaml)")
    overrides = declare_string_array(node, "overrides", "config overrides KEY=VALUE, e.g. channel.bandwidth_hz=350000")
    config = load_config(config_path or None, overrides)
    scenario = load_scenario(str(scenario_ref), config)
    return MissionSetup(scenario, config, fingerprint(scenario, config))


# ---- lockstep server -----------------------------------------------------------------------------
#: How long a node waits, at the first reset of a lockstep session, for the ``extra_subscribers`` of
#: its topics (below the planner's default step_timeout_s, 5 s, which the reset's reply must meet).
SUBSCRIBER_WAIT_S = 3.0


class LockstepServer:
    """Server end of the protocol (:mod:`hdrl_interfaces.records`): session, seq, reply cache.

    Each command callback calls :meth:`accept` first; it returns False for a retransmitted command
    (answered again from the cache) and for a stale one.  A handler then either calls
    :meth:`reply` with its (publisher, message) pairs or :meth:`refuse` with an error text.

    It declares the node's ``extra_subscribers`` parameter (default 0; ``hdrl bringup`` sets 1 when
    it records): at the first reset of a session, before answering it, the node waits (at most
    :data:`SUBSCRIBER_WAIT_S`) until each topic given to :meth:`watch` has that many subscribers
    matched besides the planner, so that a bag recorder gets the mission from its first message.
    The planner's own wait (``wait_for_graph``) sees the recorder in the graph from the planner's
    side only: DDS matches each pair of processes on its own, so a simulator node may not have
    matched the recorder yet when the planner starts.
    """

    def __init__(self, node: Node, name: str, error_topic) -> None:
        self.node = node
        self.name = name
        self.session: int | None = None
        self.last_seq = -1
        self.episode_ready = False  # a reset of the current session has been processed
        self._cache: list[tuple[Any, Any]] = []
        self._error_pub = node.create_publisher(error_topic.msg_type, error_topic.name, error_topic.qos)
        self.extra_subscribers = int(declare(node, "extra_subscribers", 0,  # one line: test_colcon greps it
                                             "at a session's first reset, wait (at most 3 s) until each topic of "
                                             "this node has this many subscribers besides the planner (1 with a "
                                             "bag recorder: hdrl bringup sets it)", check=nonnegative))
        self._watched: list[tuple[Any, int]] = []  # (publisher, subscribers it needs besides the extra ones)

    def watch(self, replies: Sequence[Any] = (), views: Sequence[Any] = ()) -> None:
        """The publishers :meth:`wait_for_subscribers` waits on: ``replies`` (the planner subscribes
        to them: 1 + extra_subscribers) and ``views`` (extra_subscribers)."""
        self._watched += [(pub, 1) for pub in replies] + [(pub, 0) for pub in views]

    def wait_for_subscribers(self, timeout_s: float = SUBSCRIBER_WAIT_S) -> list[str]:
        """Wait until every watched publisher has its subscribers matched (publisher side:
        ``get_subscription_count``) or ``timeout_s`` passes; the topics still short, with a warning."""
        n = self.extra_subscribers
        deadline = time.monotonic() + timeout_s
        while n > 0:
            short = [pub.topic_name for pub, base in self._watched if pub.get_subscription_count() < base + n]
            if not short:
                break
            if time.monotonic() >= deadline:
                self.node.get_logger().warning(
                    f"{len(short)} topic(s) without {n} subscriber(s) besides the planner after {timeout_s:g} s "
                    f"(a bag may miss their first messages): {', '.join(short)}")
                return short
            time.sleep(0.005)  # DDS matches in its own threads: no spinning needed
        return []

    def accept(self, msg, is_reset: bool = False) -> bool:
        session, seq = header_of(msg)
        if session != self.session:
            if seq < 0:
                return False
            if not is_reset:
                self.refuse(msg, "no episode in this session: send a reset first", session=session, seq=seq)
                return False
            self.session, self.last_seq, self.episode_ready, self._cache = session, -1, False, []
            self.node.get_logger().info(f"new lockstep session {session}")
            self.wait_for_subscribers()
        if seq == self.last_seq:
            for pub, reply in self._cache:
                pub.publish(reply)
            return False
        if seq < self.last_seq:
            return False
        self.last_seq = seq
        self._cache = []
        stamp_period_slot = msg.data[2:5]
        if not all(v.is_integer() for v in stamp_period_slot):
            self.refuse(msg, "malformed command: the header's stamp_ns, period and slot must be integers, got "
                        f"{list(stamp_period_slot)}")
            return False
        if not abs(stamp_period_slot[0]) < MAX_STAMP_NS:
            self.refuse(msg, f"malformed command: the header's stamp_ns {stamp_period_slot[0]!r} is outside what a "
                        "ROS time stamp holds (|stamp| < 2^31 - 1 s)")
            return False
        return True

    def decode(self, schema, msg):
        """``schema.decode(msg)`` (a Schema or a SlotBatch), or None after refusing a record whose
        layout is not the schema's (a client of another version), so the node keeps running."""
        try:
            return schema.decode(msg)
        except ProtocolError as exc:
            self.refuse(msg, f"malformed command: {exc}")
            return None

    def reply(self, *pairs: tuple[Any, Any]) -> None:
        """Publish the replies of the accepted command (in order) and cache them for retransmission."""
        self._cache = list(pairs)
        for pub, msg in pairs:
            pub.publish(msg)

    def refuse(self, msg, error: str, session: int | None = None, seq: int | None = None) -> None:
        if session is None:
            session, seq = header_of(msg)
        out = String(data=json.dumps({"session": session, "seq": seq, "node": self.name, "error": error}))
        self.node.get_logger().error(f"refused command {seq}: {error}")
        if session == self.session:
            self._cache = [(self._error_pub, out)]
        self._error_pub.publish(out)


# ---- main ----------------------------------------------------------------------------------------
@contextmanager
def node_session(make_node: Callable[[], Node], args: list[str] | None = None) -> Iterator[tuple[Node, SingleThreadedExecutor]]:
    """The ROS environment (:func:`ros_env`), ``rclpy.init``, the node in a single-threaded executor; on exit (normal or
    not) the executor, the node and rclpy are shut down.  Every node ``main()`` runs inside one."""
    ros_env()  # ROS_AUTOMATIC_DISCOVERY_RANGE (LOCALHOST when unset) before rclpy.init
    rclpy.init(args=args)
    node = executor = None
    try:
        node = make_node()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        yield node, executor
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def print_problems(exc: ConfigError) -> int:
    """A refused parameter set: one ``error:`` line per problem on stderr; exit status 2."""
    for problem in exc.problems:
        print(f"error: {problem}", file=sys.stderr)
    return 2


def run_node(make_node: Callable[[], Node], args: list[str] | None = None) -> int:
    """``main()`` of a spinning node: spin until SIGINT/SIGTERM inside :func:`node_session`.

    The node's ``lockstep_subscriptions`` (its command topics) are waited on directly, the rest
    (timers, parameter services) by the executor at least every 50 ms.

    Returns 0 on a normal shutdown, 2 when the node's parameters (scenario, config) are refused.
    """
    try:
        with node_session(make_node, args) as (node, executor):
            # like executor.spin(), with the lockstep commands on a fast path (see fastwait)
            spin_lockstep(node, executor, getattr(node, "lockstep_subscriptions", []))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ConfigError as exc:
        return print_problems(exc)
    return 0
