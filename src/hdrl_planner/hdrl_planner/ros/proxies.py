"""Client end of the lockstep protocol: :class:`RosUavProxy` and :class:`RosFieldProxy`.

They implement :class:`~hdrl_planner.mission.UavBackend` and :class:`~hdrl_planner.mission.FieldBackend`
by sending a command to the ``uav_sim`` / ``iot_field`` node and waiting for the reply with the
same sequence number (:class:`LockstepLink`), so :class:`~hdrl_planner.mission.MissionSim` -- the
one implementation of the episode logic and the rewards -- runs unchanged over the ROS graph.

Waiting never hangs: a reply that does not come within ``step_timeout_s`` raises
:class:`LockstepError` naming the node and the step ("iot_field did not answer slot 3 of period
12 within 5 s"); a watched node process that exits raises at once.
"""

from __future__ import annotations

import json
import secrets
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from rosgraph_msgs.msg import Clock

from iot_field.channel import SlotChannel
from iot_field.field import IoTFieldSim, JammerDraw, SlotOutcome
from hdrl_interfaces.energy import move_cost
from uav_sim.flight import FlightResult, UavParams, UavSim
from hdrl_interfaces.world import Cell, GridMap

from hdrl_interfaces.inputs import UsageError
from hdrl_interfaces.config import Config
from hdrl_interfaces.scenario import Scenario
from hdrl_interfaces import topics as T
from hdrl_interfaces.fastwait import DirectWaiter
from hdrl_interfaces.records import HEADER, SimTime, check_exact_int, field_schemas, header_of, stamp_msg, uav_schemas
from .graph import mirror_problem


class LockstepError(UsageError, RuntimeError):
    """A lockstep step failed: a node did not answer in time, exited, or refused a command."""


class LockstepLink:
    """Sequence numbers, sim time and reply matching for the proxies of one client node.

    ``fast_wait`` (default): wait for replies on a wait set of the reply subscriptions only
    (:class:`~hdrl_planner.ros.fastwait.DirectWaiter`; the executor still runs every
    ``housekeeping_s`` for the node's other entities, e.g. parameter services).  Without it, every
    wait is ``executor.spin_once``, which also runs any other node in the executor (the in-process
    tests put uav_sim, iot_field and the client in one executor).
    """

    def __init__(self, node, executor, config: Config, *, step_timeout_s: float = 5.0, fast_wait: bool = True,
                 watch: Callable[[], None] | None = None, publish_clock: bool = False,
                 real_time_factor: float = 0.0, retry_s: float = 0.5, housekeeping_s: float = 0.2) -> None:
        if not step_timeout_s > 0:
            raise ValueError(f"step_timeout_s must be > 0, got {step_timeout_s}")
        if not real_time_factor >= 0:
            raise ValueError(f"real_time_factor must be >= 0 (0 = as fast as possible), got {real_time_factor}")
        self.node = node
        self.executor = executor
        self.config = config
        self.step_timeout_s = float(step_timeout_s)
        self.fast_wait = fast_wait
        self.watch = watch
        self.retry_s = retry_s
        self.housekeeping_s = housekeeping_s
        self.real_time_factor = float(real_time_factor)
        self.session = secrets.randbits(31) + 1
        self.seq = 0
        self.time = SimTime(config)
        self.slots_per_period = config.episode.slots_per_period
        self.period = -1  # 0-based flight period of the episode (-1: before the first flight)
        self.slot = 0  # 0-based slot of the period
        self._records: dict[str, dict[int, dict[int, Any]]] = {}  # reply key -> seq -> header slot -> reply
        self._errors: dict[str, dict[int, dict]] = {}  # node name -> seq -> error
        self._waiter = DirectWaiter(node, [])
        self._commands: list = []  # (node name, publisher, topic) of the commands, for wait_for_graph
        self._replies: list = []  # (node name, subscription, topic) of the replies
        self._last_housekeeping = time.monotonic()
        self._wall0: float | None = None
        self._sim0 = 0
        self.clock_pub = node.create_publisher(Clock, T.CLOCK.name, T.CLOCK.qos) if publish_clock else None
        self.round_trips: list[tuple[str, float]] | None = None  # [] records (reply topic, s) per request
        self.observed: list = []  # other publishers wait_for_graph(extra_subscribers=...) checks
        self.while_waiting: list[Callable[[], None]] = []  # run by the next request, after it publishes

    # ---- topics --------------------------------------------------------------------------------
    def publisher(self, spec: T.TopicSpec, node_name: str):
        pub = self.node.create_publisher(spec.msg_type, spec.name, spec.qos)
        self._commands.append((node_name, pub, spec.name))
        return pub

    def reply_topic(self, spec: T.TopicSpec, node_name: str) -> str:
        """Subscribe to a reply topic; returns its key (``spec.name``).  Every reply of our session is
        kept, by seq and header slot, until :meth:`request` or :meth:`wait_replies` takes it (a
        command may be answered with several records, and several commands may be sent before their
        replies are awaited); a resent command's duplicate reply collapses onto the first."""
        key = spec.name
        store = self._records.setdefault(key, {})

        def on_reply(msg) -> None:
            session, seq = header_of(msg)
            if session == self.session:  # keyed by the header slot (a resend's duplicate collapses)
                slot = float(msg.data[4])
                store.setdefault(seq, {})[int(slot) if slot.is_integer() else -1] = msg

        self._add_sub(spec, on_reply, node_name)
        return key

    def error_topic(self, spec: T.TopicSpec, node_name: str) -> None:
        def on_error(msg) -> None:
            try:
                err = json.loads(msg.data)
            except ValueError:
                return
            if err.get("session") == self.session:
                self._errors.setdefault(node_name, {})[err.get("seq")] = err

        self._add_sub(spec, on_error, node_name)

    def _add_sub(self, spec, handler, node_name) -> None:
        sub = self.node.create_subscription(spec.msg_type, spec.name, handler, spec.qos)
        self._waiter.add(sub)
        self._replies.append((node_name, sub, spec.name))

    # ---- sim time ------------------------------------------------------------------------------
    def new_episode(self) -> None:
        """Start the next episode where the last one ended (sim time never goes backwards)."""
        if self.period >= 0:
            self.time.base_ns = self.time.end_of(self.period + 1)
        self.period, self.slot = -1, 0
        self.tick(self.time.base_ns)

    def begin_period(self) -> int:
        self.period += 1
        self.slot = 0
        stamp = self.time.at(self.period, 0)
        self.tick(stamp)
        return stamp

    def slot_stamp(self) -> int:
        stamp = self.time.at(self.period, self.slot)
        if self.slot > 0:
            self.tick(stamp)
        return stamp

    def end_slot(self) -> None:
        self.slot += 1

    def end_episode(self, periods: int) -> None:
        self.tick(self.time.end_of(periods))

    def set_real_time_factor(self, factor: float) -> None:
        """Change the pace from now on (the next tick re-anchors sim time to the wall clock)."""
        if not factor >= 0:
            raise ValueError(f"real_time_factor must be >= 0 (0 = as fast as possible), got {factor}")
        self.real_time_factor = float(factor)
        self._wall0 = None

    def tick(self, stamp_ns: int) -> None:
        """Publish /clock (if enabled) and keep the real-time pace (if real_time_factor > 0).

        The factor is read on every wait, so a change while waiting (the planner's parameter
        callback runs in ``spin_once``) applies at once."""
        while self.real_time_factor > 0.0:
            now = time.monotonic()
            if self._wall0 is None:
                self._wall0, self._sim0 = now, stamp_ns
            left = self._wall0 + (stamp_ns - self._sim0) / 1e9 / self.real_time_factor - now
            if left <= 0.0:
                break
            self.executor.spin_once(timeout_sec=min(left, 0.05))
        if self.clock_pub is not None:
            msg = Clock()
            msg.clock = stamp_msg(stamp_ns)
            self.clock_pub.publish(msg)

    # ---- requests ------------------------------------------------------------------------------
    def header(self, stamp_ns: int) -> list[float]:
        self.seq += 1
        return [self.session, self.seq, stamp_ns, self.period, self.slot]

    def send(self, pub, msg) -> int:
        """Publish ``msg`` without waiting for its reply, then run the work queued in
        ``while_waiting`` (as :meth:`request` does); return its seq for :meth:`wait_replies`."""
        pub.publish(msg)
        self.run_queued()
        return header_of(msg)[1]

    def run_queued(self) -> None:
        """Run the work queued in ``while_waiting`` now."""
        work, self.while_waiting = self.while_waiting, []
        for w in work:
            w()

    def request(self, node_name: str, pub, msg, reply_key: str, what: str, retry: bool = False):
        """Publish ``msg``, run the work queued in ``while_waiting`` (MissionSim.while_next_step: the
        round trip is hidden behind it), then wait for the reply with its seq on ``reply_key``."""
        t0 = time.perf_counter()
        pub.publish(msg)
        work, self.while_waiting = self.while_waiting, []
        t_work = time.perf_counter()
        for w in work:
            w()
        t_work = time.perf_counter() - t_work
        (reply,) = self._wait_records(node_name, reply_key, header_of(msg)[1], 1, what, (pub, msg) if retry else None)
        if self.round_trips is not None:  # the planner's own work while waiting is not the round trip
            self.round_trips.append((reply_key, time.perf_counter() - t0 - t_work))
        return reply

    def wait_replies(self, node_name: str, reply_key: str, seq: int, count: int, what: str) -> list:
        """Wait for the ``count`` replies with ``seq`` on ``reply_key``; return them in slot order and
        forget them (and any older ones)."""
        t0 = time.monotonic()
        got = self._wait_records(node_name, reply_key, seq, count, what)
        if self.round_trips is not None:
            self.round_trips.append((reply_key + " (awaited)", time.monotonic() - t0))
        return got

    def _wait_records(self, node_name: str, reply_key: str, seq: int, count: int, what: str, resend=None) -> list:
        store = self._records[reply_key]

        def ready():
            got = store.get(seq)
            return got if got is not None and len(got) >= count else None

        got = self._wait(node_name, seq, what, ready, resend,
                         missing=lambda: f" ({len(store.get(seq, ()))} of {count} records came)" if count > 1 else "")
        for old in [k for k in store if k <= seq]:
            del store[old]
        return [got[k] for k in sorted(got)]

    def _wait(self, node_name: str, seq: int, what: str, ready: Callable[[], Any], resend=None,
              missing: Callable[[], str] = lambda: ""):
        """Handle replies until ``ready()`` returns one (not None); raise LockstepError when the node
        refuses command ``seq``, its process exits or ``step_timeout_s`` passes."""
        t0 = time.monotonic()
        deadline = t0 + self.step_timeout_s
        next_resend = t0 + self.retry_s
        next_watch = t0 + 0.05
        while True:
            got = ready()
            if got is not None:
                return got
            self._raise_refused(node_name, seq, what)
            now = time.monotonic()
            if now >= next_watch:
                self._check_watch(node_name, what)
                next_watch = now + 0.05
            if now >= deadline:
                raise LockstepError(f"{node_name} did not answer {what} within {self.step_timeout_s:g} s{missing()}")
            if resend is not None and now >= next_resend:
                resend[0].publish(resend[1])
                next_resend = now + self.retry_s
            self.spin(min(deadline - now, 0.05))

    def _raise_refused(self, node_name: str, seq: int, what: str) -> None:
        err = self._errors.get(node_name, {}).pop(seq, None)
        if err is not None:
            raise LockstepError(f"{node_name} refused {what}: {err.get('error')}")

    def _check_watch(self, node_name: str, what: str) -> None:
        self.check_nodes(f"waiting for {node_name} to answer {what}")

    def check_nodes(self, doing: str) -> None:
        """Raise LockstepError if a watched node process has exited (``doing``: what the planner was
        doing, for the message).  Called while waiting, and by a planner that does not wait
        (``mirror="all"``) at every flight period."""
        if self.watch is None:
            return
        try:
            self.watch()
        except Exception as exc:  # e.g. supervisor.NodeExitedError naming the process and its last lines
            raise LockstepError(f"{exc}\n(the planner was {doing})") from exc

    # ---- waiting ---------------------------------------------------------------------------------
    def spin(self, timeout_s: float) -> None:
        """Wait up to ``timeout_s`` for replies and handle them."""
        if not self.fast_wait:
            self.executor.spin_once(timeout_sec=timeout_s)
            return
        self._waiter.wait(timeout_s)
        now = time.monotonic()
        if now - self._last_housekeeping >= self.housekeeping_s:
            self._last_housekeeping = now
            self.executor.spin_once(timeout_sec=0.0)

    def wait_for_graph(self, timeout_s: float, where: str = "", extra_subscribers: int = 0) -> None:
        """Block until every command topic has a subscriber and every reply topic a publisher.

        ``extra_subscribers`` > 0 also waits until every lockstep topic (both directions) and every
        topic in :attr:`observed` (/clock, mission topics) has that many more subscribers, e.g. a
        bag recorder, so that it records the mission from its first message.
        """
        deadline = time.monotonic() + timeout_s
        n = int(extra_subscribers)
        clock = [self.clock_pub] if self.clock_pub is not None else []
        while True:
            missing = [(n_, t) for n_, pub, t in self._commands if pub.get_subscription_count() < 1]
            missing += [(n_, t) for n_, sub, t in self._replies if sub.get_publisher_count() < 1]
            if not missing and n > 0:
                missing += [("subscribers", t) for _, pub, t in self._commands if pub.get_subscription_count() < 1 + n]
                missing += [("subscribers", t) for _, _, t in self._replies if self.node.count_subscribers(t) < 1 + n]
                missing += [("subscribers", p.topic_name) for p in [*clock, *self.observed]
                            if p.get_subscription_count() < n]
            if not missing:
                return
            if missing[0][0] != "subscribers":
                self._check_watch(missing[0][0], "the discovery handshake")
            if time.monotonic() >= deadline:
                nodes = sorted({n_ for n_, _ in missing if n_ != "subscribers"})
                if not nodes:
                    raise LockstepError(f"fewer than {n} extra subscriber(s) after {timeout_s:g} s{where} on "
                                        f"{', '.join(sorted({t for _, t in missing}))}")
                raise LockstepError(f"{', '.join(nodes)} not up after {timeout_s:g} s{where}: nobody on "
                                    f"{', '.join(sorted({t for _, t in missing}))}")
            self.executor.spin_once(timeout_sec=0.02)


def _bits(values) -> bytes:
    """The float64 bits of a value or an array (a bit-for-bit comparison: NaN equals itself, -0 not 0)."""
    return np.asarray(values, dtype=np.float64).tobytes()


def _same_bits(msg, schema, *values, **fields) -> bool:
    """Whether a node's reply ``msg`` is, byte for byte, the record ``schema`` encodes from the
    mirror's values under the reply's own header (one comparison; the fields are named only on a
    difference, :func:`_differences`)."""
    return msg.data.tobytes() == schema.encode(msg.data[:len(HEADER)], *values, **fields).data.tobytes()


def _differences(got: dict, expected: dict) -> list[str]:
    """The fields of ``expected`` whose values ``got`` does not hold bit for bit."""
    return [k for k, v in expected.items() if _bits(got[k]) != _bits(v)]


def _mismatch(node_name: str, what: str, got: dict, expected: dict, differ: list[str], model: str) -> LockstepError:
    k = differ[0]
    return LockstepError(
        f"{node_name}'s {what} differs from the planner's mirror of the {model} in {', '.join(differ)} (node "
        f"{np.asarray(got[k]).tolist()}, mirror {np.asarray(expected[k]).tolist()}): node and planner must run "
        f"the same {node_name} code and scenario (for a node with another {model} model, use "
        "make_ros_sim(..., mirror='none'))")


def _check_fingerprint(node_name: str, rec: dict, expected: int) -> None:
    got = int(rec["fingerprint"])
    if got != expected:
        raise LockstepError(f"{node_name} runs another scenario or config than the planner (fingerprint "
                            f"{got:012x}, expected {expected:012x}): start it with the same scenario, config "
                            "and overrides parameters")


class RosUavProxy:
    """UavBackend over the ``uav_sim`` node (same attributes as :class:`~uav_sim.flight.UavSim`).

    ``mirror``: fly a mirror of the UAV (:class:`~uav_sim.flight.UavSim`, the code the node runs; it
    has no randomness) instead of waiting for each flight's reply; the replies are checked against
    it, bit for bit, by :meth:`settle` (``RosMissionSim`` with ``mirror="all"``).  The reset is
    always awaited."""

    node_name = T.UAV_NODE

    def __init__(self, link: LockstepLink, world: GridMap, params: UavParams, fingerprint: int,
                 mirror: bool = False) -> None:
        self.link = link
        self.world = world
        self.params = params
        self.fingerprint = fingerprint
        self.schemas = uav_schemas()
        self._reset_pub = link.publisher(T.UAV_CMD_RESET, self.node_name)
        self._fly_pub = link.publisher(T.UAV_CMD_FLY, self.node_name)
        self._state = link.reply_topic(T.UAV_STATE, self.node_name)
        link.error_topic(T.UAV_ERROR, self.node_name)
        self.move_cost = move_cost(params.speed_mps, params.rotorcraft)  # replaced by the node's at reset
        self.hover_cost = 1.0
        self.cell: Cell = world.default_start()
        self.energy = params.energy_max
        self.landed = False
        self.mirror = UavSim(world, params) if mirror else None
        self._unsettled: list[tuple[int, int, str, dict]] = []  # (period, seq, what, the mirror's state) per flight

    def _apply(self, rec: dict) -> None:
        self.cell = (int(rec["cell_x"]), int(rec["cell_y"]))
        self.energy = rec["energy"]
        self.landed = bool(rec["landed"])

    def _mirror_state(self, res: FlightResult | None) -> dict:
        """The UAV_STATE fields the node answers with, from the mirror (``res``: the flight; None: a reset)."""
        m = self.mirror
        return {"fingerprint": self.fingerprint, "cell_x": m.cell[0], "cell_y": m.cell[1], "energy": m.energy,
                "energy_used": res.energy_used if res else 0.0, "collided": float(res.collided) if res else 0.0,
                "landed": float(res.landed) if res else 0.0, "energy_max": m.params.energy_max,
                "move_cost": m.move_cost, "hover_cost": m.hover_cost}

    def reset(self, start: Cell) -> None:
        link = self.link
        self.settle()
        link.new_episode()
        msg = self.schemas["reset"].encode(link.header(link.time.base_ns), start_x=start[0], start_y=start[1])
        reply = link.request(self.node_name, self._reset_pub, msg, self._state, "the episode reset", retry=True)
        rec = self.schemas["state"].decode(reply)
        _check_fingerprint(self.node_name, rec, self.fingerprint)
        self.move_cost, self.hover_cost = rec["move_cost"], rec["hover_cost"]
        self._apply(rec)
        if self.mirror is not None:
            self.mirror.reset((int(start[0]), int(start[1])))
            expected = self._mirror_state(None)
            differ = _differences(rec, expected)
            if differ:
                raise _mismatch(self.node_name, "episode reset", rec, expected, differ, "UAV")

    def fly(self, option: int) -> FlightResult:
        link = self.link
        stamp = link.begin_period()
        msg = self.schemas["fly"].encode(link.header(stamp), option=int(option))
        what = f"the flight of period {link.period + 1}"
        if self.mirror is None:
            reply = link.request(self.node_name, self._fly_pub, msg, self._state, what)
            rec = self.schemas["state"].decode(reply)
            self._apply(rec)
            return FlightResult(self.cell, self.energy, bool(rec["collided"]), bool(rec["landed"]), rec["energy_used"])
        seq = link.send(self._fly_pub, msg)  # runs the queued work: it sees the state before the flight
        res = self.mirror.fly(option)
        expected = self._mirror_state(res)
        self._unsettled.append((link.period, seq, what, expected))
        self._apply(expected)
        return res

    def settle(self, before_period: int | None = None) -> None:
        """Wait for the replies to the flights flown by the mirror (those of periods before
        ``before_period``; None: all) and check them against it, bit for bit.  A check that fails
        drops the ones after it (the episode is lost; the next reset starts clean)."""
        pending, self._unsettled = self._unsettled, []
        for entry in pending:
            period, seq, what, expected = entry
            if before_period is not None and period >= before_period:
                self._unsettled.append(entry)
                continue
            (msg,) = self.link.wait_replies(self.node_name, self._state, seq, 1, what)
            if _same_bits(msg, self.schemas["state"], **expected):
                continue
            rec = self.schemas["state"].decode(msg)
            raise _mismatch(self.node_name, what.removeprefix("the "), rec, expected,
                            _differences(rec, expected) or ["fingerprint"], "UAV")


@dataclass
class _Split:
    """One slot's split as the proxy sent it, with the mirror's records of that slot."""

    stamp_ns: int
    slot: int
    bandwidth_hz: np.ndarray
    what: str  # "slot s of period p"
    channel: dict | None  # the slot's FIELD_CHANNEL row (mirror "all": the node draws it at the split)
    outcome: dict | None = None  # the mirror's FIELD_SLOT row, once the mirror has applied the split


@dataclass
class _SentSplits:
    """One FIELD_SPLIT record sent, not checked yet."""

    period: int
    seq: int
    cell: Cell
    splits: list[_Split]

    @property
    def what(self) -> str:
        whats = [s.what for s in self.splits]
        return whats[0] if len(whats) == 1 else f"the splits of {whats[0]} and the {len(whats) - 1} after it"


class RosFieldProxy:
    """FieldBackend over the ``iot_field`` node (same attributes as :class:`~iot_field.field.IoTFieldSim`).

    The proxy keeps a mirror of the field (:class:`~iot_field.field.IoTFieldSim`, the code the node
    runs).  How much of the node's work it mirrors, without changing any number (``mirror``):

    * ``"field"`` (the planner node's default): the period's first slot asks the node for the
      channels of all M slots at once (``FIELD_BEGIN`` with ``slots`` = M; the shadowing draws do
      not depend on the splits).  ``RosMissionSim.flight_step`` sends that request while the flight
      is under way (:meth:`begin_early`, for the cell the flight rule predicts), so it runs beside
      uav_sim's round trip.  The splits are not awaited (:meth:`apply_split`): the mirror, given the
      node's channels, applies them.  The period's splits go to the node in one ``FIELD_SPLIT``
      record after its last slot (one per slot when the link paces real time, so a recording shows
      each split at its slot's time), answered by one ``FIELD_SLOT`` record.  The replies are
      checked against the mirror, bit for bit, before the next begin or reset and at the end of the
      episode (:meth:`settle`); any difference raises LockstepError.  (Commands on different topics
      may be taken out of order, so a begin or a reset waits until the splits before it are
      answered.)  One round trip per flight period.
    * ``"all"`` (``make_ros_sim``'s default: training and evaluation over ROS): the mirror also
      draws the channels, from the episode's seed as the node does (:meth:`IoTFieldSim.reset`), and
      no begin is sent: the node draws a split's channels at the split's cell and answers with a
      ``FIELD_CHANNEL`` and a ``FIELD_SLOT`` record, both checked against the mirror, bit for bit,
      up to one flight period later (:meth:`settle` with ``before_period``).  With the UAV mirror
      (:class:`RosUavProxy`) the planner never waits for a node within an episode: the nodes
      compute every slot in parallel with it and are checked one period behind.  Only the reset is
      awaited.
    * ``"none"``: send each split in its own record when its slot is split, wait for the reply and
      take the node's numbers (one more round trip per slot), for an iot_field node whose field
      model is not this package's.
    """

    node_name = T.FIELD_NODE

    def __init__(self, link: LockstepLink, scenario: Scenario, config: Config, fingerprint: int,
                 mirror: str = "field") -> None:
        if problem := mirror_problem(mirror):
            raise ValueError(f"mirror {problem}")
        self.link = link
        self.mirror_mode = mirror
        self.fingerprint = fingerprint
        self.num_nodes = scenario.num_nodes
        self.size = scenario.world.size
        self.schemas = field_schemas(self.num_nodes, len(scenario.jammer_cells), self.size)
        self._reset_pub = link.publisher(T.FIELD_CMD_RESET, self.node_name)
        self._begin_pub = link.publisher(T.FIELD_CMD_BEGIN, self.node_name)
        self._split_pub = link.publisher(T.FIELD_CMD_SPLIT, self.node_name)
        self._episode = link.reply_topic(T.FIELD_EPISODE, self.node_name)
        self._channel_key = link.reply_topic(T.FIELD_SLOT_CHANNEL, self.node_name)
        self._slot = link.reply_topic(T.FIELD_SLOT, self.node_name)
        link.error_topic(T.FIELD_ERROR, self.node_name)
        # the mirror of the field: the node's own model (mirror "field": given the node's channels)
        self.mirror = IoTFieldSim(scenario.world, list(scenario.node_cells), list(scenario.initial_data_mb),
                                  list(scenario.jammer_cells), config.uav.altitude_m, config.channel,
                                  config.field_params())
        self.jammers: JammerDraw | None = None
        self._jammer_layer = np.zeros((self.size, self.size))
        self._channels: list[SlotChannel] = []  # the channels of the period's slots not split yet
        self._slot_cell: Cell | None = None  # the cell the period's slots are begun at
        self._early: tuple[Cell, int, int] | None = None  # (cell, seq, slots) of begin_early, not yet answered
        self._unsent: list[_Split] = []  # splits not sent yet
        self._unsettled: list[_SentSplits] = []  # split records sent, their replies not checked yet

    # the field's state is the mirror's: the node's as of the last reply checked, plus the splits sent
    remaining_mb = property(lambda self: self.mirror.remaining_mb)
    collected_total_mb = property(lambda self: self.mirror.collected_total_mb)
    lost_total_mb = property(lambda self: self.mirror.lost_total_mb)
    generated_total_mb = property(lambda self: self.mirror.generated_total_mb)

    @property
    def slot_channel(self) -> SlotChannel | None:
        """The current slot's channel (None between periods)."""
        return self._channels[0] if self._channels else None

    def _what(self) -> str:
        return f"slot {self.link.slot + 1} of period {self.link.period + 1}"

    def reset(self, seed: int) -> JammerDraw:
        link = self.link
        seed = check_exact_int(seed, "the episode seed")
        self.settle()
        msg = self.schemas["reset"].encode(link.header(link.time.base_ns), seed=seed)
        reply = link.request(self.node_name, self._reset_pub, msg, self._episode, f"the episode reset (seed {seed})",
                             retry=True)
        rec = self.schemas["episode"].decode(reply)
        _check_fingerprint(self.node_name, rec, self.fingerprint)
        if self.mirror_mode == "all":
            draw = self.mirror.reset(seed)
            expected = {"jammer_power_w": draw.power_w, "jammer_beamwidth_rad": draw.beamwidth_rad,
                        "jammer_layer": self.mirror.channel.jammer_layer().reshape(-1), **self.mirror.totals()}
            differ = _differences(rec, expected)
            if differ:
                raise _mismatch(self.node_name, f"episode reset (seed {seed})", rec, expected, differ, "field")
        self.mirror.set_totals(rec)
        self._jammer_layer = rec["jammer_layer"].reshape(self.size, self.size)
        self._channels, self._slot_cell, self._early = [], None, None
        self.jammers = JammerDraw(rec["jammer_power_w"], rec["jammer_beamwidth_rad"])
        return self.jammers

    def jammer_layer(self) -> np.ndarray:
        return self._jammer_layer.copy()

    def _send_begin(self, cell: Cell) -> tuple[Cell, int, int]:
        link = self.link
        self.settle()
        slots = link.slots_per_period - link.slot
        msg = self.schemas["begin"].encode(link.header(link.slot_stamp()), cell_x=cell[0], cell_y=cell[1],
                                           slots=slots)
        self._begin_pub.publish(msg)
        return (int(cell[0]), int(cell[1])), header_of(msg)[1], slots

    def begin_early(self, cell: Cell) -> None:
        """Ask the node for the period's channels at ``cell`` now, without waiting: sent while the
        flight is under way (RosMissionSim.flight_step); :meth:`begin_slot` collects the replies."""
        self._early = self._send_begin(cell)

    def begin_slot(self, uav_cell: Cell) -> SlotChannel:
        cell = (int(uav_cell[0]), int(uav_cell[1]))
        if self._channels:  # a later slot of the period: its channel came with the first
            if cell != self._slot_cell:
                raise LockstepError(f"iot_field drew the channel of {self._what()} at cell {list(self._slot_cell)}, "
                                    f"but begin_slot asks for {list(cell)}: the UAV must not move within a period")
            return self._channels[0]
        if self.mirror_mode == "all":  # the mirror draws the period's channels; the node draws them at the splits
            self._channels = self.mirror.draw_slots(cell, self.link.slots_per_period - self.link.slot)
            self._slot_cell = cell
            return self._channels[0]
        early, self._early = self._early, None
        asked, seq, slots = early if early is not None else self._send_begin(cell)
        if asked != cell:
            raise LockstepError(f"the channel of {self._what()} was asked for cell {list(asked)}, but uav_sim "
                                f"reports the UAV at {list(cell)}: the map and the flight rule disagree")
        (reply,) = self.link.wait_replies(self.node_name, self._channel_key, seq, 1,
                                          f"the channels of {self._what()} and the {slots - 1} after it")
        _, rows = self.schemas["channel"].decode(reply)
        if len(rows) != slots:
            raise LockstepError(f"iot_field answered the begin of {self._what()} with {len(rows)} channels, "
                                f"{slots} were asked for")
        self._channels = [SlotChannel(r["signal_w"], r["interference_w"], r["noise_factor"]) for r in rows]
        self._slot_cell = cell
        return self._channels[0]

    def apply_split(self, bandwidth_hz: np.ndarray) -> SlotOutcome:
        if not self._channels:
            raise RuntimeError("apply_split() called before begin_slot()")
        link = self.link
        ch = self._channels[0]
        split = _Split(link.slot_stamp(), link.slot, np.asarray(bandwidth_hz, dtype=float), self._what(),
                       {"signal_w": ch.signal_w, "interference_w": ch.interference_w, "noise_factor": ch.noise_factor}
                       if self.mirror_mode == "all" else None)
        self._unsent.append(split)
        if self.mirror_mode == "none":
            seq = self._send_splits(check=False).seq  # its reply is taken now, not checked
            (msg,) = link.wait_replies(self.node_name, self._slot, seq, 1, self._what())
            _, (rec,) = self.schemas["slot"].decode(msg)
            self._channels.pop(0)
            self.mirror.set_totals(rec)
            link.end_slot()
            return SlotOutcome(rec["rate_bps"], rec["collected_mb"], rec["lost_mb"], int(rec["nodes_at_capacity"]))
        if len(self._channels) == 1 or link.real_time_factor > 0.0:  # the period's last slot, or real time
            self._send_splits()  # runs the queued work: it sees the state before the slot
        else:
            link.run_queued()
        out = self.mirror.apply_split(bandwidth_hz, channel=self._channels.pop(0))
        split.outcome = {"rate_bps": out.rate_bps, "collected_mb": out.collected_mb, "lost_mb": out.lost_mb,
                         "nodes_at_capacity": float(out.nodes_at_capacity), **self.mirror.totals()}
        link.end_slot()
        return out

    def _send_splits(self, check: bool = True) -> _SentSplits:
        """Send the splits not sent yet in one FIELD_SPLIT record (header: the first one's stamp and
        slot) and, with ``check``, keep it for :meth:`settle`."""
        unsent, self._unsent = self._unsent, []
        cell = self._slot_cell
        header = self.link.header(unsent[0].stamp_ns)
        header[4] = unsent[0].slot
        msg = self.schemas["split"].encode(header, [{"bandwidth_hz": s.bandwidth_hz} for s in unsent],
                                           cell_x=cell[0], cell_y=cell[1])
        sent = _SentSplits(self.link.period, header_of(msg)[1], cell, unsent)
        if check:
            self._unsettled.append(sent)
        self.link.send(self._split_pub, msg)
        return sent

    def settle(self, before_period: int | None = None) -> None:
        """Send the splits not sent yet, wait for the replies to the split records sent (those of
        periods before ``before_period``; None: all) and check them against the mirror, bit for bit.
        A check that fails drops the ones after it (the episode is lost; the next reset starts clean)."""
        if self._unsent and before_period is None:
            self._send_splits()
        pending, self._unsettled = self._unsettled, []
        for sent in pending:
            if before_period is not None and sent.period >= before_period:
                self._unsettled.append(sent)
                continue
            if self.mirror_mode == "all":  # the node drew the slots' channels at the split
                self._check(sent, "channel", self._channel_key, [s.channel for s in sent.splits],
                            cell_x=sent.cell[0], cell_y=sent.cell[1])
            self._check(sent, "slot", self._slot, [s.outcome for s in sent.splits])

    def _check(self, sent: _SentSplits, kind: str, key: str, rows: list[dict], **once) -> None:
        """Wait for the node's ``kind`` record answering ``sent`` and check it against the mirror's
        ``rows`` (and ``once`` fields): one byte comparison; on a difference, name the slot and fields."""
        what = sent.what
        (msg,) = self.link.wait_replies(self.node_name, key, sent.seq, 1, what)
        schema = self.schemas[kind]
        if _same_bits(msg, schema, rows, **once):
            return  # bit for bit (the usual case: one comparison)
        rec, got = schema.decode(msg)
        if len(got) != len(rows):
            raise LockstepError(f"iot_field answered {what} with {len(got)} {kind} records, "
                                f"{len(rows)} splits were sent")
        for row, split, expected in zip(got, sent.splits, rows):
            differ = _differences(row, expected)
            if differ:
                raise _mismatch(self.node_name, split.what, row, expected, differ, "field")
        differ = _differences(rec, once)
        if differ:
            raise _mismatch(self.node_name, what, rec, once, differ, "field")
        raise LockstepError(f"iot_field's {kind} record for {what} differs from the planner's mirror of the field")
