"""The four algorithms of section 4 as compositions of the ONE DDPG and ONE SAC learner.

=============  ==========================================  ========================================
algorithm      upper level (once per flight period)         lower level (once per slot)
=============  ==========================================  ========================================
tbh-ddpg       DDPG, 6 option scores (+N(0,3^2)), argmax    DDPG, I scores (+N(0,1^2)), softmax
tbjn-ddpg      one DDPG: 6 option scores + M x I bandwidth scores per period, one transition/period
tbh-sac        SAC, categorical over 6 options              SAC, squashed Gaussian over I scores,
                                                            softmax when executed
tdma-ddpg      DDPG, as tbh-ddpg                            none: whole band to the node with the
                                                            best achievable rate (TDMA)
=============  ==========================================  ========================================

An :class:`Agent` owns its learners, their replay buffers (features, not raw maps) and the
Algorithm 1 update rule (one update per level per flight period once its buffer holds
``learning_starts`` transitions).  It acts on encoded features; :class:`LearnedPolicy` wraps the
actors as a reference-policy-compatible planner (for ``hdrl eval``, the planner node, the demo).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from uav_sim.flight import NUM_OPTIONS

from hdrl_interfaces.config import AgentConfig, ConfigError, LevelConfig
from hdrl_interfaces.inputs import short
from .actions import bandwidth_ratios, select_option
from .actors_file import describe_actors, fit_problem, read_actors_meta
from .buffer import ReplayBuffer
from .ddpg import DDPGConfig, DDPGLearner
from .encoder import ObservationEncoder
from .features import StateEncoder, lower_node_layout
from .sac import SACConfig, SACLearner

from .algos import ALGOS  # noqa: E402,F401


@dataclass(frozen=True)
class Dims:
    upper_in: int
    lower_in: int
    num_nodes: int
    num_slots: int


def _ddpg(level: LevelConfig, agent: AgentConfig, obs_dim: int, action_dim: int, seed: int, transform: str,
          noise: float | None = None, node_layout=None) -> DDPGLearner:
    return DDPGLearner(DDPGConfig(node_layout=node_layout,
        obs_dim=obs_dim, action_dim=action_dim, hidden=agent.hidden_size, actor_lr=level.actor_lr,
        critic_lr=level.critic_lr, gamma=level.gamma, tau=level.tau, batch_size=agent.batch_size,
        exploration_noise=level.exploration_noise if noise is None else noise, action_transform=transform,
        expert_weight=level.expert_weight, seed=seed))


def _sac(level: LevelConfig, agent: AgentConfig, obs_dim: int, action_dim: int, seed: int, mode: str,
         transform: str = "identity", action_scale: float = 1.0) -> SACLearner:
    return SACLearner(SACConfig(
        obs_dim=obs_dim, action_dim=action_dim, mode=mode, hidden=agent.hidden_size, actor_lr=level.actor_lr,
        critic_lr=level.critic_lr, alpha_lr=level.actor_lr, gamma=level.gamma, tau=level.tau,
        batch_size=agent.batch_size, action_transform=transform, action_scale=action_scale, seed=seed))


class Agent:
    """One algorithm's learners, buffers and acting rules."""

    def __init__(self, algo: str, dims: Dims, config: AgentConfig, seed: int = 0) -> None:
        if algo not in ALGOS:
            raise ValueError(f"unknown algorithm {algo!r}; choose one of {', '.join(ALGOS)}")
        self.algo = algo
        self.dims = dims
        self.config = config
        self.seed = seed
        i, m = dims.num_nodes, dims.num_slots
        up, lo = config.upper, config.lower
        self.rng = np.random.default_rng([seed, 3])  # TBJN's split exploration noise
        self.upper: DDPGLearner | SACLearner
        self.lower: DDPGLearner | SACLearner | None = None
        if algo in ("tbh-ddpg", "tdma-ddpg"):
            self.upper = _ddpg(up, config, dims.upper_in, NUM_OPTIONS, seed, "identity")
            if algo == "tbh-ddpg":
                layout = (lower_node_layout(config.lower_inputs, i, m) if config.lower_actor == "per_node" else None)
                self.lower = _ddpg(lo, config, dims.lower_in, i, seed + 1, "softmax", node_layout=layout)
        elif algo == "tbjn-ddpg":
            # Exploration: N(0, 3^2) on the 6 flight scores, N(0, 1^2) on the bandwidth scores, as
            # the two levels of TBH (added here, so the learner's own noise is off).
            self.upper = _ddpg(up, config, dims.upper_in, NUM_OPTIONS + m * i, seed, f"block_softmax:{NUM_OPTIONS}:{i}",
                               noise=0.0)
            self._noise_std = np.concatenate([np.full(NUM_OPTIONS, up.exploration_noise),
                                              np.full(m * i, lo.exploration_noise)])
        else:  # tbh-sac
            self.upper = _sac(up, config, dims.upper_in, NUM_OPTIONS, seed, "discrete")
            # scores = scale * tanh(u): with scale 1 one node could get at most ~55 % of the band
            self.lower = _sac(lo, config, dims.lower_in, i, seed + 1, "continuous", "softmax",
                              config.sac_lower_action_scale)
        # expert labels (imitation targets) are kept when a level's expert loss is on
        self.upper_expert = algo in ("tbh-ddpg", "tdma-ddpg") and up.expert_weight > 0
        self.lower_expert = algo == "tbh-ddpg" and lo.expert_weight > 0
        self.upper_buffer = ReplayBuffer(dims.upper_in, self.upper.config.action_dim, up.buffer_size, seed + 10,
                                         expert_dim=NUM_OPTIONS if self.upper_expert else 0)
        self.lower_buffer = (ReplayBuffer(dims.lower_in, i, lo.buffer_size, seed + 11,
                                          expert_dim=i if self.lower_expert else 0)
                             if self.lower is not None else None)
        self._joint_scores: np.ndarray | None = None
        self.last_losses: dict[str, float] = {}

    # ---- acting -----------------------------------------------------------------------------------
    def act_upper(self, features: np.ndarray, explore: bool) -> tuple[int, np.ndarray]:
        """(option, the action stored in the upper buffer)."""
        if self.algo == "tbjn-ddpg":
            a = self.upper.act(features, explore=False)
            if explore:
                a = (a + self.rng.normal(0.0, 1.0, a.shape) * self._noise_std).astype(np.float32)
            self._joint_scores = a
            return select_option(a[:NUM_OPTIONS]), a
        a = self.upper.act(features, explore)
        return select_option(a), a

    def act_lower(self, features: np.ndarray | None, slot: int, explore: bool, sim=None) -> tuple[np.ndarray,
                                                                                                np.ndarray | None]:
        """(bandwidth ratios summing to 1, the action stored in the lower buffer or None)."""
        if self.algo == "tdma-ddpg":
            from ..policies import tdma_split

            return tdma_split(sim) / sim.bandwidth_hz, None
        if self.algo == "tbjn-ddpg":
            i = self.dims.num_nodes
            scores = self._joint_scores[NUM_OPTIONS + slot * i: NUM_OPTIONS + (slot + 1) * i]
            return bandwidth_ratios(scores), None
        a = self.lower.act(features, explore)
        return bandwidth_ratios(a), a

    @property
    def needs_lower_features(self) -> bool:
        return self.lower is not None

    # ---- learning (Algorithm 1) --------------------------------------------------------------------
    def update_after_period(self) -> dict[str, float]:
        """One update per level once its buffer holds ``learning_starts`` transitions."""
        losses: dict[str, float] = {}
        b = self.config.batch_size
        if len(self.upper_buffer) >= max(self.config.upper.learning_starts, b):
            for k, v in self.upper.update(self.upper_buffer.sample(b)).items():
                losses[f"upper/{k}"] = v
        if self.lower is not None and len(self.lower_buffer) >= max(self.config.lower.learning_starts, b):
            for k, v in self.lower.update(self.lower_buffer.sample(b)).items():
                losses[f"lower/{k}"] = v
        self.last_losses = losses
        return losses

    # ---- checkpoints ---------------------------------------------------------------------------------
    def state_dict(self, with_buffers: bool = True) -> dict[str, Any]:
        state = {"algo": self.algo, "dims": self.dims.__dict__, "seed": self.seed,
                 "upper": self.upper.state_dict(), "rng": self.rng.bit_generator.state}
        if self.lower is not None:
            state["lower"] = self.lower.state_dict()
        if with_buffers:
            state["upper_buffer"] = self.upper_buffer.state_dict()
            if self.lower_buffer is not None:
                state["lower_buffer"] = self.lower_buffer.state_dict()
        return state

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state["algo"] != self.algo:
            raise ValueError(f"checkpoint is for {state['algo']}, not {self.algo}")
        self.upper.load_state_dict(state["upper"])
        if self.lower is not None:
            self.lower.load_state_dict(state["lower"])
        self.rng.bit_generator.state = state["rng"]
        if "upper_buffer" in state:
            self.upper_buffer.load_state_dict(state["upper_buffer"])
            if self.lower_buffer is not None:
                self.lower_buffer.load_state_dict(state["lower_buffer"])

    def set_episode(self, episode: int) -> None:
        """Exploration noise for this episode: linear annealing when ``noise_anneal_episodes`` > 0."""
        if self.algo == "tbjn-ddpg":  # its noise is added by the Agent (_noise_std), not by the learner
            return
        for learner, level in ((self.upper, self.config.upper), (self.lower, self.config.lower)):
            # SAC explores through its policy's entropy: no noise to anneal
            if not isinstance(learner, DDPGLearner) or level.noise_anneal_episodes <= 0:
                continue
            frac = min(1.0, episode / level.noise_anneal_episodes)
            learner.config.exploration_noise = (level.exploration_noise
                                                + frac * (level.exploration_noise_final - level.exploration_noise))

    def export_actors(self, encoder: ObservationEncoder, scenario: str, extra: dict | None = None) -> dict[str, Any]:
        """What a planner needs to fly: the actors (no critics, no buffers) and the frozen encoder's
        weights (stored, so a later change of the encoder's initialisation cannot break a model)."""
        out = {"format": "hdrl-actors-1", "algo": self.algo, "dims": self.dims.__dict__,
               "hidden": self.config.hidden_size, "scenario": scenario,
               "encoder_args": {"map_size": encoder.map_size, "local_crop": encoder.local_crop,
                                "global_pool": encoder.global_pool},
               "encoder": encoder.state_dict(), "sac_lower_action_scale": self.config.sac_lower_action_scale,
               "upper_actor": self.upper.actor.state_dict(), "upper_mode": type(self.upper).__name__,
               "upper_inputs": self.config.upper_inputs, "lower_inputs": self.config.lower_inputs,
               "lower_actor_arch": self.config.lower_actor}
        if self.lower is not None:
            out["lower_actor"] = self.lower.actor.state_dict()
        out.update(extra or {})
        return out


def _lower_actor_arch(actors: dict[str, Any]) -> str:
    """``agent.lower_actor`` of an actors file: its ``lower_actor_arch`` entry, else read off the
    lower actor's weights (a PerNodeActor has ``embed``/``mix``/``score`` layers)."""
    if "lower_actor_arch" in actors:
        return str(actors["lower_actor_arch"])
    return "per_node" if "embed.weight" in (actors.get("lower_actor") or {}) else "mlp"


def read_actors(path) -> dict[str, Any]:
    """The dict of an actors file (``Agent.export_actors``), or ConfigError saying what the file is
    (:func:`.actors_file.read_actors_meta` checks it without torch first)."""
    p, _ = read_actors_meta(path)
    try:
        data = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - the checks above passed: a damaged archive of some kind
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError([f"{p}: not a readable model file (damaged?): {reason[:200]}"]) from None
    if not isinstance(data, dict):  # pragma: no cover - read_actors_meta saw a dict
        raise ConfigError([f"{p}: not an hdrl actors file"])
    return data


class LearnedPolicy:
    """Trained actors as a :class:`~hdrl_planner.policies.Policy` (noise-free)."""

    def __init__(self, actors: dict[str, Any], agent_config: AgentConfig | None = None) -> None:
        if actors.get("format") != "hdrl-actors-1":
            raise ValueError("not an hdrl actors file (format hdrl-actors-1)")
        cfg = agent_config or AgentConfig()
        acting_only = LevelConfig(buffer_size=cfg.batch_size)  # a policy keeps no replay memory
        cfg = AgentConfig(batch_size=cfg.batch_size, hidden_size=int(actors["hidden"]), upper=acting_only,
                          lower=acting_only, sac_lower_action_scale=float(actors["sac_lower_action_scale"]),
                          upper_inputs=str(actors.get("upper_inputs", "maps")),
                          lower_inputs=str(actors.get("lower_inputs", "maps")),
                          lower_actor=_lower_actor_arch(actors))
        self.meta = {k: v for k, v in actors.items() if not k.endswith("_actor") and k != "encoder"}
        self.dims = Dims(**actors["dims"])
        self.agent = Agent(actors["algo"], self.dims, cfg, seed=0)
        self.agent.upper.actor.load_state_dict(actors["upper_actor"])
        if self.agent.lower is not None:
            self.agent.lower.actor.load_state_dict(actors["lower_actor"])
        self.encoder = ObservationEncoder(**actors["encoder_args"])
        self.encoder.load_state_dict(actors["encoder"])
        self.inputs = StateEncoder(self.encoder, cfg.upper_inputs, cfg.lower_inputs, self.dims.num_nodes,
                                   self.dims.num_slots)
        lower_ok = self.agent.lower is None or self.inputs.lower_dim == self.dims.lower_in
        if self.inputs.upper_dim != self.dims.upper_in or not lower_ok:
            raise ValueError(f"model inputs do not match this version: it was trained with {self.dims.upper_in} "
                             f"upper / {self.dims.lower_in} lower inputs ({cfg.upper_inputs} / {cfg.lower_inputs}), "
                             f"this version computes {self.inputs.upper_dim} / {self.inputs.lower_dim}; retrain it")
        self.algo = actors["algo"]

    @classmethod
    def load(cls, path, agent_config: AgentConfig | None = None) -> LearnedPolicy:
        """The actors file at ``path``; ConfigError (naming the file) for anything that is not a
        model this version can fly (:func:`read_actors`, then the build of the actors)."""
        actors = read_actors(path)
        try:
            policy = cls(actors, agent_config)
        except (KeyError, TypeError, ValueError, RuntimeError, AttributeError) as exc:
            if isinstance(exc, ConfigError):
                raise
            lines = [ln.strip() for ln in str(exc).strip().splitlines() if ln.strip()]
            reason = "; ".join(lines[:2]).replace(":;", ":") if lines else type(exc).__name__
            if isinstance(exc, KeyError):
                reason = f"missing entry {reason}"
            raise ConfigError([f"{path}: damaged or incompatible actors file ({describe_actors(actors)}): "
                               f"{reason[:300]}"]) from None
        policy.source = str(path)
        return policy

    source = "model"

    def fit_problem(self, num_nodes: int, num_slots: int, map_size: int, where: str) -> str | None:
        """Why these actors cannot fly ``where`` (or None), :func:`.actors_file.fit_problem`."""
        return fit_problem(self.source, self.meta, num_nodes, num_slots, map_size, where)

    def check_scenario(self, scenario, config) -> None:
        """ConfigError unless these actors can fly ``scenario`` under ``config`` (before a mission)."""
        problem = self.fit_problem(scenario.num_nodes, config.episode.slots_per_period, scenario.world.size,
                                   f"scenario {scenario.name}")
        if problem:
            raise ConfigError([problem])

    def check_compatible(self, sim) -> None:
        scenario = getattr(sim, "scenario", None)
        size = scenario.world.size if scenario is not None else sim.world.size
        problem = self.fit_problem(sim.num_nodes, sim.slots_per_period, size,
                                   f"scenario {scenario.name}" if scenario is not None else "this scenario")
        if problem:
            raise ConfigError([problem])

    def reset(self, sim, seed: int) -> None:
        self.check_compatible(sim)

    def option(self, sim) -> int:
        option, _ = self.agent.act_upper(self.inputs.upper(sim), explore=False)
        return option

    def split(self, sim) -> np.ndarray:
        feats = None
        if self.agent.needs_lower_features:
            feats = self.inputs.lower(sim, sim.slot)
        ratios, _ = self.agent.act_lower(feats, sim.slot, explore=False, sim=sim)
        return sim.split_from_ratios(ratios)
