"""Gymnasium views of the mission, both over the same :class:`MissionSim`.

* :class:`HierarchicalUavEnv` - what the hierarchical agents use: one :meth:`flight_step` (upper
  level, option), then M :meth:`slot_step` calls (lower level, bandwidth split), each returning
  its own reward (r_f, r_lo); the period's r_up (eq. 13) comes in the last slot's ``info``.
* :class:`UavDataCollectionEnv` (``UavDataCollection-v0``) - the joint per-flight-period view:
  action = option + M bandwidth weight rows, reward = r_up.

Observations: ``maps`` [5, 2Y-1, 2Y-1] float32 centred on the UAV (MODEL.md 8), ``energy`` [1] =
E / E_max, and for the lower level ``slot`` = one-hot slot index m [M].
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from uav_sim.flight import NUM_OPTIONS

from hdrl_interfaces.config import Config, load_config
from .mission import ActionError, MissionSim
from .observation import NUM_LAYERS
from hdrl_interfaces.scenario import Scenario, load_scenario

ENV_ID = "UavDataCollection-v0"
BACKENDS = ("direct", "ros")


def make_sim(scenario: Scenario | str | int = 1, config: Config | None = None, backend: str = "direct",
             **backend_options: Any) -> MissionSim:
    """A MissionSim over the in-process cores (``direct``) or over the ROS 2 nodes in lockstep (``ros``)."""
    config = config or load_config()
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, config)
    if backend == "direct":
        return MissionSim(scenario, config)
    if backend == "ros":
        from .ros.lockstep import make_ros_sim  # imports rclpy only when asked for

        return make_ros_sim(scenario, config, **backend_options)
    raise ValueError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")


class HierarchicalUavEnv:
    """Two-level interface: flight_step (option) then M slot_step (bandwidth ratios)."""

    def __init__(self, scenario: Scenario | str | int = 1, config: Config | None = None, backend: str = "direct",
                 sim: MissionSim | None = None, **backend_options: Any) -> None:
        self.sim = sim or make_sim(scenario, config, backend, **backend_options)
        self.num_slots = self.sim.slots_per_period
        self.num_nodes = self.sim.num_nodes
        self._slot_onehot = np.eye(self.num_slots, dtype=np.float32)

    def _upper_obs(self) -> dict[str, np.ndarray]:
        maps, energy = self.sim.upper_features()
        return {"maps": maps, "energy": np.array([energy], dtype=np.float32)}

    def _lower_obs(self) -> dict[str, np.ndarray]:
        obs = self._upper_obs()
        obs["slot"] = self._slot_onehot[self.sim.slot]
        return obs

    def reset(self, seed: int = 0) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        self.sim.reset(seed)
        return self._upper_obs(), self.sim.info()

    def flight_step(self, option: int) -> tuple[dict[str, np.ndarray], float, bool, dict[str, Any]]:
        """Upper level.  Returns (lower obs of slot 1 or the final obs, r_f so far, terminated, info)."""
        step = self.sim.flight_step(option)
        info = step.info
        if step.terminated:  # landed: r_up = r_f
            info.update(period_done=True, r_f=step.r_f, r_up=step.r_f)
            return self._upper_obs(), step.r_f, True, info
        info["period_done"] = False
        return self._lower_obs(), step.r_f, False, info

    def slot_step(self, bandwidth_ratios: Any) -> tuple[dict[str, np.ndarray], float, bool, dict[str, Any]]:
        """Lower level.  Ratios are normalised to the band B.  Returns (next obs, r_lo, terminated, info);
        after the M-th slot the next obs is the upper one and ``info`` holds r_f and r_up."""
        step = self.sim.slot_step(self.sim.split_from_ratios(bandwidth_ratios))
        info = step.info
        info.update(period_done=step.period_done, r_f=step.r_f, r_up=step.r_up)
        obs = self._upper_obs() if step.period_done else self._lower_obs()
        return obs, step.r_lo, step.terminated, info

    def close(self) -> None:
        close = getattr(self.sim, "close", None)
        if close is not None:
            close()


class UavDataCollectionEnv(gym.Env):
    """Joint per-flight-period view: action = {option, bandwidth [M, I] weights}, reward = r_up."""

    metadata = {"render_modes": []}

    def __init__(self, scenario: Scenario | str | int = 1, config: Config | None = None, backend: str = "direct",
                 **backend_options: Any) -> None:
        super().__init__()
        self.env = HierarchicalUavEnv(scenario, config, backend, **backend_options)
        sim = self.env.sim
        side = 2 * sim.world.size - 1
        self.observation_space = spaces.Dict({
            "maps": spaces.Box(0.0, 1.0, (NUM_LAYERS, side, side), np.float32),
            "energy": spaces.Box(0.0, 1.0, (1,), np.float32),
        })
        self.action_space = spaces.Dict({
            "option": spaces.Discrete(NUM_OPTIONS),
            "bandwidth": spaces.Box(0.0, 1.0, (sim.slots_per_period, sim.num_nodes), np.float32),
        })
        self._next_seed: int | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        episode_seed = int(self.np_random.integers(2**31 - 1)) if seed is None else int(seed)
        obs, info = self.env.reset(episode_seed)
        return obs, info

    def step(self, action: dict[str, Any]):
        raw_option = np.asarray(action["option"])
        if raw_option.shape != () or not np.issubdtype(raw_option.dtype, np.integer):  # no NaN, 2.7 or [1, 2]
            raise ActionError(f"option must be one integer in 0..{NUM_OPTIONS - 1}, got {action['option']!r}")
        option = int(raw_option)
        weights = np.asarray(action["bandwidth"], dtype=float)
        expect = (self.env.num_slots, self.env.num_nodes)
        if weights.shape != expect:
            raise ActionError(f"bandwidth must have shape {expect} (slots x nodes), got {weights.shape}")
        for row in weights:  # refuse a bad row before anything moves
            self.env.sim.split_from_ratios(row)
        obs, r_f, terminated, info = self.env.flight_step(option)
        m = 0
        while not info["period_done"]:
            obs, _r_lo, terminated, info = self.env.slot_step(weights[m])
            m += 1
        reward = float(info["r_up"])
        return obs, reward, bool(terminated), False, info

    def close(self) -> None:
        self.env.close()


def register_envs() -> None:
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="hdrl_planner.envs:UavDataCollectionEnv")


register_envs()
