"""Recompute mission summaries from recorded lockstep topics (e.g. a bag), through MissionSim.

The recorded replies of the nodes stand in for the nodes: :class:`MissionSim` -- the one
implementation of the episode logic and the rewards -- is driven again with the recorded flight
options and bandwidth splits, its UAV and field answering from the recorded ``uav/state`` and
``iot_field/episode`` / ``iot_field/slot`` records.  So the recomputed summary is exactly the one
the planner computed (and published on ``mission/summary``), bit for bit, and a recording that
lacks a message says which.

Needs (topic names relative or absolute, with or without a namespace) the topics of
:data:`hdrl_interfaces.topics.REPLAY_INPUTS`: ``mission/episode``, ``uav/cmd/fly``, ``uav/state``,
``iot_field/episode``, ``iot_field/cmd/split``, ``iot_field/slot``.
Messages may be rclpy messages or rosbags' deserialized ones (anything with the same fields).
"""

from __future__ import annotations

import json
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from iot_field.channel import SlotChannel
from iot_field.field import IoTFieldSim, JammerDraw, SlotOutcome
from uav_sim.flight import FlightResult

from hdrl_interfaces.config import config_from_dict
from hdrl_interfaces.config import Config
from ..mission import MissionSim
from ..runner import EpisodeTrace
from hdrl_interfaces.scenario import Scenario, scenario_from_dict
from hdrl_interfaces import topics as T
from hdrl_interfaces.records import field_schemas, read_record

_NEEDED = T.REPLAY_INPUTS


class ReplayError(ValueError):
    """The messages do not hold a complete mission."""


def _spec_of(topic: str) -> T.TopicSpec | None:
    for spec in _NEEDED:
        if topic == spec.name or topic.endswith("/" + spec.name):
            return spec
    return None


def _key(rec: dict) -> tuple[int, int]:
    return int(rec["session"]), int(rec["seq"])


class _ReplayUav:
    def __init__(self, reset: dict, flights: list[tuple[dict, dict]]) -> None:
        self.move_cost, self.hover_cost = reset["move_cost"], reset["hover_cost"]
        self._reset = reset
        self._flights = list(flights)
        self.cell, self.energy, self.landed = None, 0.0, False

    def _apply(self, rec: dict) -> None:
        self.cell = (int(rec["cell_x"]), int(rec["cell_y"]))
        self.energy = rec["energy"]
        self.landed = bool(rec["landed"])

    def reset(self, start) -> None:
        self._apply(self._reset)
        if tuple(start) != self.cell:
            raise ReplayError(f"recorded reset started at {list(self.cell)}, the mission starts at {list(start)}")

    def fly(self, option: int) -> FlightResult:
        if not self._flights:
            raise ReplayError("a flight of the mission has no recorded uav/state reply")
        cmd, rec = self._flights.pop(0)
        if int(cmd["option"]) != int(option):
            raise ReplayError(f"recorded option {cmd['option']} differs from the replayed {option}")
        self._apply(rec)
        return FlightResult(self.cell, self.energy, bool(rec["collided"]), bool(rec["landed"]), rec["energy_used"])


class _ReplayField:
    def __init__(self, episode: dict, size: int, slots: list[dict]) -> None:
        self._episode = episode
        self._size = size
        self._slots = list(slots)
        self.slot_channel: SlotChannel | None = None

    def _set_totals(self, rec: dict) -> None:
        for name in IoTFieldSim.TOTALS:
            setattr(self, name, rec[name])

    def reset(self, seed: int) -> JammerDraw:
        self._set_totals(self._episode)
        return JammerDraw(self._episode["jammer_power_w"], self._episode["jammer_beamwidth_rad"])

    def jammer_layer(self) -> np.ndarray:
        return self._episode["jammer_layer"].reshape(self._size, self._size)

    def begin_slot(self, uav_cell) -> SlotChannel:  # not needed for the summary: a NaN placeholder
        self.slot_channel = SlotChannel(np.full(len(self.remaining_mb), np.nan), float("nan"), float("nan"))
        return self.slot_channel

    def apply_split(self, bandwidth_hz) -> SlotOutcome:
        if not self._slots:
            raise ReplayError("a slot of the mission has no recorded iot_field/slot reply")
        rec = self._slots.pop(0)
        self._set_totals(rec)
        return SlotOutcome(rec["rate_bps"], rec["collected_mb"], rec["lost_mb"], int(rec["nodes_at_capacity"]))


@dataclass
class ReplayedEpisode:
    """One recorded episode driven again through MissionSim."""

    setup: dict[str, Any]  # the mission/episode JSON (scenario, config, seed, start, ...)
    scenario: Scenario
    config: Config
    summary: dict[str, Any]  # MissionSim.summary(), bit for bit the planner's
    trace: EpisodeTrace  # the Fig. 7 data, as runner.run_episode records it


@dataclass
class IncompleteEpisode:
    """A recorded episode whose recording ends before the mission does (a killed recorder or
    planner, an aborted mission): no summary, only how far it got."""

    position: int        # 0-based among every recorded episode (mission/episode message) of the bag
    seed: int
    flight_periods: int  # flight periods whose replies were recorded
    reason: str

    def describe(self) -> str:
        return f"episode {self.position} (seed {self.seed}) is incomplete: {self.reason}"


def summaries_from_messages(messages: Iterable[tuple[str, Any]],
                            incomplete: list[IncompleteEpisode] | None = None) -> list[dict]:
    """The summary of every complete episode in ``messages`` ((topic, message) pairs), in order
    (``incomplete``: see :func:`replay_episodes`)."""
    return [e.summary for e in replay_episodes(messages, incomplete)]


def replay_episodes(messages: Iterable[tuple[str, Any]],
                    incomplete: list[IncompleteEpisode] | None = None) -> list[ReplayedEpisode]:
    """Every complete episode in ``messages`` ((topic, message) pairs), in order, replayed.

    An episode whose recording stops before the mission ends (nothing of it is recorded after the
    first missing reply but the replies still on the way then: the period's other split replies and
    the next flight) is appended to ``incomplete`` when a list is given, else it raises
    ReplayError.  A reply missing in the middle of an episode (later commands of it are answered in
    the recording) always raises ReplayError, naming it.
    """
    setups: list[dict] = []
    recs: dict[str, dict[tuple[int, int], dict]] = defaultdict(dict)
    for topic, msg in messages:
        spec = _spec_of(topic)
        if spec is None:
            continue
        if spec is T.MISSION_EPISODE:
            setups.append(json.loads(msg.data))
            continue
        _, rec = read_record(msg)
        recs[spec.name][_key(rec)] = rec
    states, flies = recs[T.UAV_STATE.name], recs[T.UAV_CMD_FLY.name]
    field_eps, splits, slots = recs[T.FIELD_EPISODE.name], recs[T.FIELD_CMD_SPLIT.name], recs[T.FIELD_SLOT.name]
    out = []
    for position, setup in enumerate(setups):
        try:
            out.append(_replay_one(setup, states, flies, field_eps, splits, slots))
        except _RecordingEnds as end:
            if incomplete is None:
                raise ReplayError(f"episode seed {setup['seed']}: {end.reason}") from None
            incomplete.append(IncompleteEpisode(position, int(setup["seed"]), end.periods, end.reason))
    return out


class _RecordingEnds(Exception):
    def __init__(self, reason: str, periods: int = 0) -> None:
        super().__init__(reason)
        self.reason, self.periods = reason, periods


def _replay_one(setup, states, flies, field_eps, splits, slots) -> ReplayedEpisode:
    session, base = int(setup["session"]), int(setup["stamp_ns"])
    resets = sorted(k for k, r in states.items() if k[0] == session and r["period"] == -1)
    reset_key = next((k for k in resets if int(states[k]["stamp_ns"]) == base), None)
    if reset_key is None:
        raise _RecordingEnds("the recording ends before the uav/state reply to its reset")
    later = [k[1] for k in resets if k[1] > reset_key[1]]
    end = min(later) if later else float("inf")

    def in_episode(keys):
        return sorted(k for k in keys if k[0] == session and reset_key[1] < k[1] < end)

    field_reset = next((field_eps[k] for k in sorted(field_eps) if k[0] == session
                        and int(field_eps[k]["stamp_ns"]) == base), None)
    if field_reset is None:
        raise _RecordingEnds("the recording ends before the iot_field/episode reply to its reset")
    fly_keys, split_keys = in_episode(flies), in_episode(splits)
    missing = [k for k in split_keys if k not in slots]
    if missing:
        # The planner sends a period's splits without waiting for their replies, and the next
        # flight before it awaits them: a recording that stops there holds split commands without
        # replies, and perhaps the next flight.  Anything recorded later than that is a gap.
        cut, cut_period = missing[0][1], int(splits[missing[0]]["period"])
        late = [k for k in split_keys if k[1] > cut and k in slots]
        late += [k for k in fly_keys if int(flies[k]["period"]) > cut_period + 1]
        if late:
            raise ReplayError(f"episode seed {setup['seed']}: split seq {[k[1] for k in missing][:5]} has no "
                              "recorded iot_field/slot")
        split_keys = [k for k in split_keys if k[1] < cut]
        fly_keys = [k for k in fly_keys if int(flies[k]["period"]) <= cut_period]
    last_seq = max([k[1] for k in (*fly_keys, *split_keys)], default=-1)
    flights = []
    for k in fly_keys:
        if k not in states:
            if k[1] < last_seq:  # later commands recorded: a gap, not the end of the recording
                raise ReplayError(f"episode seed {setup['seed']}: flight seq {k[1]} has no recorded uav/state")
            break  # the recording ends with this command's reply missing
        flights.append((flies[k], states[k]))
    scenario_config = config_from_dict(setup["config"], "mission/episode config")
    scenario = scenario_from_dict(setup["scenario"], "mission/episode scenario", scenario_config)
    batch = field_schemas(scenario.num_nodes, len(scenario.jammer_cells), scenario.world.size)
    slot_rows = [row for k in split_keys for row in batch["slot"].rows(slots[k])]  # a record: a period's slots
    sim = MissionSim(scenario, scenario_config, _ReplayUav(states[reset_key], flights),
                     _ReplayField(field_reset, scenario.world.size, slot_rows))
    sim.reset(int(setup["seed"]))
    trace = EpisodeTrace(cells=[sim.cell])
    by_period: dict[int, list[np.ndarray]] = defaultdict(list)
    for k in split_keys:
        by_period[int(splits[k]["period"])] += [r["bandwidth_hz"] for r in batch["split"].rows(splits[k])]
    periods = 0
    for i, (cmd, _state) in enumerate(flights):
        step = sim.flight_step(int(cmd["option"]))
        trace.cells.append(sim.cell)
        if step.terminated:
            break
        bands = by_period.get(int(cmd["period"]), [])
        if len(bands) < sim.slots_per_period:
            if i == len(flights) - 1:
                raise _RecordingEnds(f"the recording ends in flight period {periods + 1}, after {len(bands)} of "
                                     f"its {sim.slots_per_period} slots", periods)
            raise ReplayError(f"episode seed {setup['seed']}: period {int(cmd['period']) + 1} has "
                              f"{len(bands)} recorded splits of {sim.slots_per_period}")
        for b in bands:
            sim.slot_step(b)
            trace.cumulative_collected_mb.append(sim.field.collected_total_mb.copy())
            trace.bandwidth_ratio.append(np.asarray(b) / sim.bandwidth_hz)
        periods += 1
    if not sim.done:
        raise _RecordingEnds(f"the recording ends after {periods} flight periods, before the mission does", periods)
    return ReplayedEpisode(setup, scenario, scenario_config, sim.summary(), trace)
