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
from typing import Any, Callable

import numpy as np
from rosgraph_msgs.msg import Clock

from iot_field.channel import SlotChannel
from iot_field.field import IoTFieldSim, JammerDraw, SlotOutcome
from hdrl_interfaces.energy import move_cost
from uav_sim.flight import FlightResult, UavParams
from hdrl_interfaces.world import Cell, GridMap

from hdrl_interfaces.inputs import UsageError
from hdrl_interfaces.config import Config
from hdrl_interfaces.scenario import Scenario
from hdrl_interfaces import topics as T
from hdrl_interfaces.fastwait import DirectWaiter
from hdrl_interfaces.records import HEADER, SimTime, check_exact_int, field_schemas, header_of, stamp_msg, uav_schemas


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
        self._inbox: dict[str, Any] = {}  # reply key -> the newest reply
        self._records: dict[str, dict[int, dict[int, Any]]] = {}  # keep_all reply key -> seq -> slot -> reply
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

    def reply_topic(self, spec: T.TopicSpec, node_name: str, keep_all: bool = False) -> str:
        """Subscribe to a reply topic; replies of our session land in the inbox under ``spec.name``.

        ``keep_all``: keep every reply until :meth:`wait_replies` takes it (a command answered with
        several records, or several commands sent before their replies are awaited); else only the
        newest is kept (:meth:`wait_reply`)."""
        key = spec.name
        if keep_all:
            store = self._records.setdefault(key, {})

            def on_reply(msg) -> None:
                session, seq = header_of(msg)
                if session == self.session:
                    store.setdefault(seq, {})[int(msg.data[4])] = msg  # header slot: duplicates collapse
        else:
            def on_reply(msg) -> None:
                session, seq = header_of(msg)
                if session != self.session:
                    return
                old = self._inbox.get(key)
                if old is None or header_of(old)[1] <= seq:
                    self._inbox[key] = msg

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
        reply = self.wait_reply(node_name, reply_key, header_of(msg)[1], what, resend=(pub, msg) if retry else None)
        if self.round_trips is not None:  # the planner's own work while waiting is not the round trip
            self.round_trips.append((reply_key, time.perf_counter() - t0 - t_work))
        return reply

    def wait_reply(self, node_name: str, reply_key: str, seq: int, what: str, resend=None):
        """Wait for the reply with ``seq`` on ``reply_key`` (resending ``resend`` = (publisher,
        message) every ``retry_s``)."""
        inbox = self._inbox

        def ready():
            msg = inbox.get(reply_key)
            return msg if msg is not None and header_of(msg)[1] == seq else None

        return self._wait(node_name, seq, what, ready, resend)

    def wait_replies(self, node_name: str, reply_key: str, seq: int, count: int, what: str) -> list:
        """Wait for the ``count`` replies with ``seq`` on a ``keep_all`` reply topic; return them in
        slot order and forget them (and any older ones)."""
        t0 = time.monotonic()
        store = self._records[reply_key]

        def ready():
            got = store.get(seq)
            return got if got is not None and len(got) >= count else None

        got = self._wait(node_name, seq, what, ready,
                         missing=lambda: f" ({len(store.get(seq, ()))} of {count} records came)" if count > 1 else "")
        for old in [k for k in store if k <= seq]:
            del store[old]
        if self.round_trips is not None:
            self.round_trips.append((reply_key + " (awaited)", time.monotonic() - t0))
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
        if self.watch is None:
            return
        try:
            self.watch()
        except Exception as exc:  # e.g. supervisor.NodeExitedError naming the process and its last lines
            raise LockstepError(f"{exc}\n(the planner was waiting for {node_name} to answer {what})") from exc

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


def _check_fingerprint(node_name: str, rec: dict, expected: int) -> None:
    got = int(rec["fingerprint"])
    if got != expected:
        raise LockstepError(f"{node_name} runs another scenario or config than the planner (fingerprint "
                            f"{got:012x}, expected {expected:012x}): start it with the same scenario, config "
                            "and overrides parameters")


class RosUavProxy:
    """UavBackend over the ``uav_sim`` node (same attributes as :class:`~uav_sim.flight.UavSim`)."""

    node_name = T.UAV_NODE

    def __init__(self, link: LockstepLink, world: GridMap, params: UavParams, fingerprint: int) -> None:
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

    def _apply(self, rec: dict) -> None:
        self.cell = (int(rec["cell_x"]), int(rec["cell_y"]))
        self.energy = rec["energy"]
        self.landed = bool(rec["landed"])

    def reset(self, start: Cell) -> None:
        link = self.link
        link.new_episode()
        msg = self.schemas["reset"].encode(link.header(link.time.base_ns), start_x=start[0], start_y=start[1])
        reply = link.request(self.node_name, self._reset_pub, msg, self._state, "the episode reset", retry=True)
        rec = self.schemas["state"].decode(reply)
        _check_fingerprint(self.node_name, rec, self.fingerprint)
        self.move_cost, self.hover_cost = rec["move_cost"], rec["hover_cost"]
        self._apply(rec)

    def fly(self, option: int) -> FlightResult:
        link = self.link
        stamp = link.begin_period()
        msg = self.schemas["fly"].encode(link.header(stamp), option=int(option))
        reply = link.request(self.node_name, self._fly_pub, msg, self._state,
                             f"the flight of period {link.period + 1}")
        rec = self.schemas["state"].decode(reply)
        self._apply(rec)
        return FlightResult(self.cell, self.energy, bool(rec["collided"]), bool(rec["landed"]), rec["energy_used"])


class RosFieldProxy:
    """FieldBackend over the ``iot_field`` node (same attributes as :class:`~iot_field.field.IoTFieldSim`).

    One round trip per flight period, without changing any number:

    * the period's first slot asks the node for the channels of all M slots at once
      (``FIELD_BEGIN`` with ``slots`` = M): the shadowing draws depend only on the cell, which is
      fixed within a period.  ``RosMissionSim.flight_step`` sends that request while the flight is
      under way (:meth:`begin_early`, for the cell the flight rule predicts), so it runs beside
      uav_sim's round trip;
    * the splits are not awaited (:meth:`apply_split`): the proxy keeps a mirror of the field
      (:class:`~iot_field.field.IoTFieldSim`, the code the node runs, with the node's channels) and
      returns what the mirror computes.  The period's splits go to the node in one ``FIELD_SPLIT``
      record after its last slot (one per slot when the link paces real time, so a recording shows
      each split at its slot's time), answered by one ``FIELD_SLOT`` record.  The node's replies are
      checked against the mirror, bit for bit, before the next begin or reset and at the end of the
      episode (:meth:`settle`); any difference raises LockstepError.  (Commands on different topics
      may be taken out of order, so a begin or a reset waits until the splits before it are
      answered.)

    ``mirror_field=False``: send each split in its own record when its slot is split, wait for the
    reply and take the node's numbers (one more round trip per slot), for an iot_field node whose
    field model is not this package's.
    """

    node_name = T.FIELD_NODE

    def __init__(self, link: LockstepLink, scenario: Scenario, config: Config, fingerprint: int,
                 mirror_field: bool = True) -> None:
        self.link = link
        self.mirror_field = mirror_field
        self.fingerprint = fingerprint
        self.num_nodes = scenario.num_nodes
        self.size = scenario.world.size
        self.schemas = field_schemas(self.num_nodes, len(scenario.jammer_cells), self.size)
        self._reset_pub = link.publisher(T.FIELD_CMD_RESET, self.node_name)
        self._begin_pub = link.publisher(T.FIELD_CMD_BEGIN, self.node_name)
        self._split_pub = link.publisher(T.FIELD_CMD_SPLIT, self.node_name)
        self._episode = link.reply_topic(T.FIELD_EPISODE, self.node_name)
        self._channel_key = link.reply_topic(T.FIELD_SLOT_CHANNEL, self.node_name, keep_all=True)
        self._slot = link.reply_topic(T.FIELD_SLOT, self.node_name, keep_all=True)
        link.error_topic(T.FIELD_ERROR, self.node_name)
        # the mirror of the field: the node's own model, given the node's channels (it draws nothing)
        self.mirror = IoTFieldSim(scenario.world, list(scenario.node_cells), list(scenario.initial_data_mb),
                                list(scenario.jammer_cells), config.uav.altitude_m, config.channel,
                                config.field_params())
        self.jammers: JammerDraw | None = None
        self._jammer_layer = np.zeros((self.size, self.size))
        self._channels: list[SlotChannel] = []  # the channels of the period's slots not split yet
        self._slot_cell: Cell | None = None  # the cell the period's slots are begun at
        self._early: tuple[Cell, int, int] | None = None  # (cell, seq, slots) of begin_early, not yet answered
        self._unsent: list[tuple[tuple[int, int], np.ndarray, str]] = []  # splits not sent: ((stamp, slot),
        #                                                               bandwidth_hz, "slot s of period p")
        self._expected: list[dict] = []  # the mirror's FIELD_SLOT rows of the splits not checked yet, in order
        self._unsettled: list[tuple[int, list[str]]] = []  # (seq, its slots) of the split records not checked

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
        self._unsent.append(((link.slot_stamp(), link.slot), np.asarray(bandwidth_hz, dtype=float), self._what()))
        if not self.mirror_field:
            seq, _ = self._send_splits()
            (msg,) = link.wait_replies(self.node_name, self._slot, seq, 1, self._what())
            _, (rec,) = self.schemas["slot"].decode(msg)
            self._channels.pop(0)
            self.mirror.set_totals(rec)
            link.end_slot()
            return SlotOutcome(rec["rate_bps"], rec["collected_mb"], rec["lost_mb"], int(rec["nodes_at_capacity"]))
        if len(self._channels) == 1 or link.real_time_factor > 0.0:  # the period's last slot, or real time
            self._unsettled.append(self._send_splits())  # runs the queued work: it sees the state before the slot
        else:
            link.run_queued()
        out = self.mirror.apply_split(bandwidth_hz, channel=self._channels.pop(0))
        self._expected.append({"rate_bps": out.rate_bps, "collected_mb": out.collected_mb, "lost_mb": out.lost_mb,
                               "nodes_at_capacity": float(out.nodes_at_capacity), **self.mirror.totals()})
        link.end_slot()
        return out

    def _send_splits(self) -> tuple[int, list[str]]:
        """Send the splits not sent yet in one FIELD_SPLIT record (header: the first one's stamp and
        slot); return its seq and the slots it carries ("slot s of period p")."""
        unsent, self._unsent = self._unsent, []
        (stamp, slot), cell = unsent[0][0], self._slot_cell
        header = self.link.header(stamp)
        header[4] = slot
        msg = self.schemas["split"].encode(header, [{"bandwidth_hz": b} for _, b, _ in unsent],
                                           cell_x=cell[0], cell_y=cell[1])
        return self.link.send(self._split_pub, msg), [what for _, _, what in unsent]

    def settle(self) -> None:
        """Send the splits not sent yet, wait for the replies to the splits sent and check them
        against the mirror, bit for bit."""
        if self._unsent:
            self._unsettled.append(self._send_splits())
        pending, self._unsettled = self._unsettled, []
        expected_rows, self._expected = self._expected, []
        for seq, whats in pending:
            what = whats[0] if len(whats) == 1 else f"the splits of {whats[0]} and the {len(whats) - 1} after it"
            (msg,) = self.link.wait_replies(self.node_name, self._slot, seq, 1, what)
            mine, expected_rows = expected_rows[:len(whats)], expected_rows[len(whats):]
            expected_msg = self.schemas["slot"].encode(msg.data[:len(HEADER)], mine)  # the reply the mirror gives
            if msg.data.tobytes() == expected_msg.data.tobytes():  # bit for bit (the usual case: one comparison)
                continue
            _, rows = self.schemas["slot"].decode(msg)
            if len(rows) != len(whats):
                raise LockstepError(f"iot_field answered {what} with {len(rows)} slot outcomes, "
                                    f"{len(whats)} splits were sent")
            for rec, what, expected in zip(rows, whats, mine):
                differ = [k for k, v in expected.items() if _bits(rec[k]) != _bits(v)]
                if differ:
                    raise LockstepError(
                        f"iot_field's {what} differs from the planner's mirror of the field in "
                        f"{', '.join(differ)} (node {np.asarray(rec[differ[0]]).tolist()}, mirror "
                        f"{np.asarray(expected[differ[0]]).tolist()}): "
                        "node and planner must run the same iot_field code and scenario (for a "
                        "node with another field model, use make_ros_sim(..., mirror_field=False))")
