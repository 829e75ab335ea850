"""One mission (episode): the order of events of MODEL.md 3 over the uav_sim and iot_field cores.

:class:`MissionSim` is the single implementation of the episode logic and the rewards.  It talks
to a UAV and a field through two small interfaces, so the same code runs over the in-process cores
(``direct``) and over ROS 2 proxies of the ``uav_sim`` and ``iot_field`` nodes (``ros`` lockstep).

Per flight period n: :meth:`flight_step` (option -> flight action, r_collision + r_return), then M
times :meth:`slot_step` (bandwidth split -> collection, r_lo, growth and loss).  After the M-th slot
an empty battery ends the episode as a crash (r_nland) and r_up = r_f + sum r_lo (eq. 13).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

import numpy as np

from iot_field.channel import SlotChannel
from iot_field.field import IoTFieldSim, JammerDraw, SlotOutcome
from uav_sim.flight import NUM_OPTIONS, FlightResult, Option, UavSim
from hdrl_interfaces.world import Cell

from . import rewards
from hdrl_interfaces.config import Config
from .observation import ObservationBuilder
from hdrl_interfaces.scenario import Scenario


class ActionError(ValueError):
    """A rejected action or bandwidth split; the simulator state is unchanged."""


class UavBackend(Protocol):
    cell: Cell
    energy: float

    def reset(self, start: Cell) -> None: ...
    def fly(self, option: int) -> FlightResult: ...


class FieldBackend(Protocol):
    remaining_mb: np.ndarray
    collected_total_mb: np.ndarray
    lost_total_mb: np.ndarray
    generated_total_mb: np.ndarray
    slot_channel: SlotChannel | None

    def reset(self, seed: int) -> JammerDraw: ...
    def jammer_layer(self) -> np.ndarray: ...
    def begin_slot(self, uav_cell: Cell) -> SlotChannel: ...
    def apply_split(self, bandwidth_hz: np.ndarray) -> SlotOutcome: ...


class _DirectField(IoTFieldSim):
    def jammer_layer(self) -> np.ndarray:
        return self.channel.jammer_layer()


@dataclass
class FlightStep:
    r_f: float  # collision + return penalties (the crash penalty is added after the last slot)
    terminated: bool  # landed
    info: dict[str, Any]


@dataclass
class SlotStep:
    r_lo: float
    period_done: bool
    terminated: bool  # landed or crashed
    r_f: float | None  # the period's full r_f when period_done, else None
    r_up: float | None  # eq. (13) when period_done, else None
    info: dict[str, Any]


@dataclass
class MissionTotals:
    reward: float = 0.0  # sum of r_up over the periods
    collisions: int = 0
    flight_periods: int = 0
    slots: int = 0
    landed: bool = False
    crashed: bool = False
    r_up_history: list[float] = field(default_factory=list)


class MissionSim:
    """The episode state machine.  Phases alternate: one flight step, then M slot steps."""

    def __init__(self, scenario: Scenario, config: Config, uav: UavBackend | None = None,
                 field_backend: FieldBackend | None = None) -> None:
        self.scenario = scenario
        self.config = config
        self.world = scenario.world
        self.num_nodes = scenario.num_nodes
        self.slots_per_period = config.episode.slots_per_period
        self.bandwidth_hz = config.channel.bandwidth_hz
        self.energy_max = config.uav.energy_max
        self.uav: UavBackend = uav or UavSim(self.world, config.uav_params())
        self.field: FieldBackend = field_backend or _DirectField(
            self.world, list(scenario.node_cells), list(scenario.initial_data_mb), list(scenario.jammer_cells),
            config.uav.altitude_m, config.channel, config.field_params())
        self.observation = ObservationBuilder(self.world, list(scenario.node_cells), config.field.storage_mb)
        self.initial_mb = float(np.sum(scenario.initial_data_mb))
        self._d_re = self.world.landing_distance_cells  # [y, x]
        self.done = True
        self.seed = 0
        self.start_cell = scenario.start_cell
        self._pending_work: list[Callable[[], None]] = []  # while_next_step

    def while_next_step(self, work: Callable[[], None]) -> None:
        """Run ``work`` during the next flight or slot step, before the step changes any state.

        In process the step is a function call and ``work`` runs at its start.  Over ROS
        (:class:`~hdrl_planner.ros.lockstep.RosMissionSim`) it runs after the step's command is
        published and before its reply is awaited, so the node's round trip is hidden behind it (a
        learner's gradient update, an expert's label of the state before the step).  Either way it
        runs at the same point of the episode: ``work`` sees the state before the step and must not
        change it.  Work still pending at :meth:`reset` runs then."""
        self._pending_work.append(work)

    def _run_pending_work(self) -> None:
        """Run (and forget) the work of :meth:`while_next_step`; RosMissionSim hands it to the link."""
        work, self._pending_work = self._pending_work, []
        for w in work:
            w()

    # ---- episode ------------------------------------------------------------------------------
    def reset(self, seed: int = 0) -> None:
        self._run_pending_work()  # nothing is lost: pending work runs before the new episode
        self.seed = int(seed)
        start = self.scenario.start_cell
        if self.config.episode.randomize_start:
            cells = self.world.takeoff_cells
            start = cells[int(np.random.default_rng([self.seed, 1]).integers(len(cells)))]
        self.start_cell = start
        self.uav.reset(start)
        self.jammers = self.field.reset(self.seed)
        self.observation.set_jammer_layer(self.field.jammer_layer())
        self.observation.set_remaining(self.field.remaining_mb)
        self.totals = MissionTotals()
        self.slot = 0  # slots done in the current period; 0 = waiting for a flight step
        self.in_period = False
        self.done = False
        self.last_collision = False
        self.last_rates_bps = np.zeros(self.num_nodes)
        self.last_bandwidth_hz = np.zeros(self.num_nodes)
        self.last_collected_mb = np.zeros(self.num_nodes)
        self._r_f = 0.0
        self._r_lo_sum = 0.0

    @property
    def cell(self) -> Cell:
        return self.uav.cell

    @property
    def energy(self) -> float:
        return self.uav.energy

    @property
    def slot_channel(self) -> SlotChannel | None:
        """The current slot's channel (perfect CSI, eq. 4), drawn when the slot begins."""
        return self.field.slot_channel

    def landing_distance(self, cell: Cell | None = None) -> float:
        x, y = cell if cell is not None else self.cell
        return float(self._d_re[y, x])

    # ---- steps --------------------------------------------------------------------------------
    def check_option(self, option: Any) -> int:
        """Validate a flight step: a flight is due (no slot pending, episode running) and the option
        is an integer in 0..5."""
        if self.done:
            raise ActionError("the episode is over: call reset()")
        if self.in_period:
            raise ActionError(f"slot {self.slot + 1} of {self.slots_per_period} is pending: call slot_step()")
        if isinstance(option, bool) or not isinstance(option, (int, np.integer)) or not 0 <= option < NUM_OPTIONS:
            raise ActionError(f"option must be an integer in 0..{NUM_OPTIONS - 1} "
                              f"({', '.join(o.name.lower() for o in Option)}), got {option!r}")
        return int(option)

    def flight_step(self, option: int) -> FlightStep:
        option = self.check_option(option)
        self._run_pending_work()
        res = self.uav.fly(option)
        self.totals.flight_periods += 1
        self.last_collision = res.collided
        self.totals.collisions += int(res.collided)
        d_re = self.landing_distance(res.cell)
        self._r_f = rewards.collision_reward(res.collided, self.config.reward) + rewards.return_reward(
            res.energy, d_re, self.config.reward)
        self._r_lo_sum = 0.0
        if res.landed:  # the episode ends at once, no slots in this period (MODEL.md 6)
            self.totals.landed = True
            self.done = True
            self._close_period()
            return FlightStep(self._r_f, True, self.info())
        self.in_period = True
        self.slot = 0
        self.field.begin_slot(res.cell)
        return FlightStep(self._r_f, False, self.info())

    def check_split(self, bandwidth_hz: Any) -> np.ndarray:
        """Validate a bandwidth split in Hz: I finite, non-negative values summing to B."""
        try:
            b = np.asarray(bandwidth_hz, dtype=float)
        except (TypeError, ValueError):
            raise ActionError(f"bandwidth split must be {self.num_nodes} numbers, got {bandwidth_hz!r}") from None
        if b.shape != (self.num_nodes,):
            raise ActionError(f"bandwidth split must have {self.num_nodes} values (one per IoT node), "
                              f"got shape {b.shape}")
        total = float(b.sum())
        # a valid split in three cheap tests (every slot): min >= 0 fails for NaN and negative values,
        # and a finite sum rules out inf; anything else gets the detailed checks and messages below
        valid_sum = math.isfinite(total) and math.isclose(total, self.bandwidth_hz, rel_tol=1e-6)
        if valid_sum and b.size and b.min() >= 0.0:
            return b
        if not np.all(np.isfinite(b)):
            raise ActionError(f"bandwidth split must be finite, got {b.tolist()}")
        if np.any(b < 0):
            raise ActionError(f"bandwidth split must not be negative, got {b.tolist()}")
        if not valid_sum:
            raise ActionError(f"bandwidth split must sum to B = {self.bandwidth_hz} Hz, sums to {b.sum()}")
        return b

    def split_from_ratios(self, ratios: Any) -> np.ndarray:
        """B * ratios / sum(ratios) (the softmax output of the lower actor is already normalised)."""
        r = np.asarray(ratios, dtype=float)
        if r.shape != (self.num_nodes,) or not np.all(np.isfinite(r)) or np.any(r < 0):
            raise ActionError(f"bandwidth ratios must be {self.num_nodes} finite non-negative values, got {r!r}")
        total = r.sum()
        if total <= 0:
            raise ActionError("bandwidth ratios sum to 0: at least one node needs a share")
        return self.bandwidth_hz * r / total

    def slot_step(self, bandwidth_hz: Any) -> SlotStep:
        if self.done:
            raise ActionError("the episode is over: call reset()")
        if not self.in_period:
            raise ActionError("no slot is pending: call flight_step() first")
        b = self.check_split(bandwidth_hz)
        self._run_pending_work()
        out = self.field.apply_split(b)
        self.last_rates_bps = out.rate_bps
        self.last_bandwidth_hz = b
        self.last_collected_mb = out.collected_mb
        self.observation.set_remaining(self.field.remaining_mb)
        r_lo = rewards.lower_reward(float(out.collected_mb.sum()), out.nodes_at_capacity, self.config.reward)
        self._r_lo_sum += r_lo
        self.slot += 1
        self.totals.slots += 1
        if self.slot < self.slots_per_period:
            self.field.begin_slot(self.cell)
            return SlotStep(r_lo, False, False, None, None, self.info())
        self.in_period = False
        if self.uav.energy <= 0.0:  # battery empty and not landed: crash, eq. (16)
            self.totals.crashed = True
            self.done = True
            self._r_f += rewards.crash_reward(self.landing_distance(), self.config.reward)
        r_up = self._close_period()
        return SlotStep(r_lo, True, self.done, self._r_f, r_up, self.info())

    def _close_period(self) -> float:
        r_up = self._r_f + self._r_lo_sum  # eq. (13)
        self.totals.reward += r_up
        self.totals.r_up_history.append(r_up)
        return r_up

    # ---- views --------------------------------------------------------------------------------
    def upper_features(self) -> tuple[np.ndarray, float]:
        """(centred maps [5, 2Y-1, 2Y-1], E / E_max) for the upper level."""
        return self.observation.maps(self.cell), self.energy / self.energy_max

    def info(self) -> dict[str, Any]:
        f = self.field
        return {
            "position": self.cell,
            "position_m": self.world.cell_centre_m(self.cell),
            "energy": self.energy,
            "period": self.totals.flight_periods,
            "slot": self.slot,
            "remaining_mb": f.remaining_mb.copy(),
            "collected_mb": f.collected_total_mb.copy(),
            "lost_mb": f.lost_total_mb.copy(),
            "rates_bps": np.asarray(self.last_rates_bps).copy(),
            "collision": self.last_collision,
            "landed": self.totals.landed,
            "crashed": self.totals.crashed,
        }

    def summary(self) -> dict[str, Any]:
        """The mission summary (the ``hdrl episode --json`` contract)."""
        f = self.field
        return {
            "scenario": self.scenario.name,
            "seed": self.seed,
            "reward": float(self.totals.reward),
            "collected_mb": float(f.collected_total_mb.sum()),
            "lost_mb": float(f.lost_total_mb.sum()),
            "remaining_mb": float(f.remaining_mb.sum()),
            "initial_mb": self.initial_mb,
            "generated_mb": float(f.generated_total_mb.sum()),
            "collisions": int(self.totals.collisions),
            "landed": bool(self.totals.landed),
            "crashed": bool(self.totals.crashed),
            "flight_periods": int(self.totals.flight_periods),
            "slots": int(self.totals.slots),
            "energy_left": float(self.energy),
            "per_node_collected_mb": [float(v) for v in f.collected_total_mb],
        }
