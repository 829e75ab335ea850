"""What every algorithm of section 4 shares: :class:`HierarchicalAgent` (Algorithm 1's buffers and
update rule, checkpoints, the exported actors) and :class:`LevelSpec` (one learner of an algorithm).

An algorithm (one module of this package each) declares only what differs: its learners
(:meth:`HierarchicalAgent.levels`, the one description of them: the agent builds them at these
dims, ``learning/cost.py`` counts their cost and ``learning/actors_file.py`` checks an actors file
against them), how they are built (transforms, seeds, noise) and how it acts on each level.

Importing this module does not import torch: the learners and the replay buffer are imported when
an agent is built, so the registry and the static facts of an algorithm cost nothing to read
(``hdrl train --help``, the actors-file checks that refuse a bad file before torch loads).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from uav_sim.flight import NUM_OPTIONS

from hdrl_interfaces.config import AgentConfig, LevelConfig
from ..actions import bandwidth_ratios, select_option

if TYPE_CHECKING:
    from ..ddpg import DDPGLearner
    from ..encoder import ObservationEncoder
    from ..sac import SACLearner

    LearnerT = DDPGLearner | SACLearner


@dataclass(frozen=True)
class Dims:
    """Input sizes of the two levels (features), nodes I and slots per period M."""

    upper_in: int
    lower_in: int
    num_nodes: int
    num_slots: int


@dataclass(frozen=True)
class LevelSpec:
    """One learner of an algorithm: its kind, dims and actor inferences per flight period."""

    name: str  # "upper", "lower" or "joint" (TBJN's one learner, which also chooses the option)
    kind: str  # "ddpg" | "sac_discrete" | "sac_continuous"
    obs_dim: int
    action_dim: int
    inferences: int

    @property
    def learner(self) -> str:
        """The learner class of this level (an actors file's ``upper_mode``)."""
        return "DDPGLearner" if self.kind == "ddpg" else "SACLearner"


def make_learner(spec: LevelSpec, level: LevelConfig, agent: AgentConfig, seed: int, transform: str = "identity",
                 **kw: Any) -> LearnerT:
    """The DDPG or SAC learner of ``spec`` with the hyper-parameters of ``level`` (Table 4) and
    ``agent``; ``kw`` goes to the learner's config (``exploration_noise``, ``node_layout``,
    ``action_scale``...)."""
    if spec.kind == "ddpg":
        from ..ddpg import DDPGLearner, ddpg_config

        return DDPGLearner(ddpg_config(level, agent, spec.obs_dim, spec.action_dim, action_transform=transform,
                                       seed=seed, **kw))
    from ..sac import SACLearner, sac_config

    mode = {"sac_discrete": "discrete", "sac_continuous": "continuous"}[spec.kind]
    return SACLearner(sac_config(level, agent, spec.obs_dim, spec.action_dim, mode, action_transform=transform,
                                 seed=seed, **kw))


def upper_transform(config: AgentConfig) -> str:
    """What a DDPG upper critic sees of the 6 option scores (``agent.upper_critic_input``): the raw
    scores (``identity``, MODEL.md 9) or their softmax."""
    return "softmax" if config.upper_critic_input == "softmax" else "identity"


def upper_layout(config: AgentConfig, dims) -> tuple | None:
    """The per-option actor's column layout (``agent.upper_actor: per_option``, ``per_option_land`` or
    ``per_option_land_pooled``): (move columns, shared columns, the land-now flag's column for the
    land option or None), and for ``per_option_land_pooled`` the per-node columns it pools and the
    node mask's columns (``agent.node_mask``, else None); else None (MLP)."""
    if config.upper_actor not in ("per_option", "per_option_land", "per_option_land_pooled"):
        return None
    from ..features import upper_land_column, upper_mask_columns, upper_node_columns, upper_option_layout

    moves, shared = upper_option_layout(config.upper_inputs, dims.num_nodes)
    land = upper_land_column(config.upper_inputs, dims.num_nodes) if config.upper_actor != "per_option" else None
    if config.upper_actor == "per_option_land_pooled":
        mask = upper_mask_columns(config.upper_inputs, dims.num_nodes) if config.node_mask else None
        return moves, shared, land, upper_node_columns(config.upper_inputs, dims.num_nodes), mask
    return moves, shared, land


def lower_layout(config: AgentConfig, dims) -> tuple | None:
    """The per-node actor's column layout (``agent.lower_actor: per_node``): the columns of each
    node, the shared ones and the node mask's (``agent.node_mask``, else None); else None (MLP)."""
    if config.lower_actor != "per_node":
        return None
    from ..features import lower_mask_columns, lower_node_layout

    per_node, shared = lower_node_layout(config.lower_inputs, dims.num_nodes, dims.num_slots)
    mask = lower_mask_columns(config.lower_inputs, dims.num_nodes, dims.num_slots) if config.node_mask else None
    return per_node, shared, mask


class HierarchicalAgent:
    """One algorithm's learners, replay buffers and acting rules (subclass per algorithm).

    The upper learner (``self.upper``) picks the option once per flight period; the lower one
    (``self.lower``, None where the split is not learned) the bandwidth split once per slot.
    Buffers hold features, not raw maps.  ``self.rng`` is the agent's own exploration noise (TBJN
    uses it); it is seeded and checkpointed for every algorithm.
    """

    #: the algorithm's name (the registry key, the ``algo`` of checkpoints and actors files)
    algo: ClassVar[str]
    #: the levels ("upper", "lower") whose expert labels are kept: DDPG's auxiliary imitation loss
    #: (``LevelConfig.expert_weight``) trains on them
    expert_levels: ClassVar[frozenset[str]] = frozenset()
    #: whether the upper level's label also holds the period's M expert splits after the option's
    #: one-hot (TBJN-DDPG, whose one learner decides both): see :attr:`upper_label_dim`
    splits_in_upper_label: ClassVar[bool] = False
    #: whether ``agent.upper_actor`` / ``agent.lower_actor`` choose the networks of its actors (its
    #: learners are the DDPG upper and, where learned, lower level); the others keep MLPs
    configurable_actors: ClassVar[bool] = False

    @classmethod
    def levels(cls, upper_in: int, lower_in: int, num_options: int = NUM_OPTIONS, num_nodes: int = 7,
               num_slots: int = 4) -> list[LevelSpec]:
        """The learners (MODEL.md 9): the upper (or joint) level first, then the lower one if it is
        learned."""
        raise NotImplementedError

    @classmethod
    def has_lower_actor(cls) -> bool:
        """Whether the lower level is learned (an actors file then holds ``lower_actor``)."""
        return len(cls.levels(1, 1)) > 1

    @classmethod
    def upper_learner(cls) -> str:
        """The learner class of the upper actor (``DDPGLearner`` or ``SACLearner``)."""
        return cls.levels(1, 1)[0].learner

    def __init__(self, dims: Dims, config: AgentConfig, seed: int = 0) -> None:
        from ..buffer import ReplayBuffer

        self.dims = dims
        self.config = config
        self.seed = seed
        self.rng = np.random.default_rng([seed, 3])
        specs = self.level_specs()
        self.upper: LearnerT
        self.lower: LearnerT | None
        self.upper, self.lower = self.build(specs[0], specs[1] if len(specs) > 1 else None)
        up, lo = config.upper, config.lower
        self.upper_expert = "upper" in self.expert_levels and _imitates(up)
        self.lower_expert = "lower" in self.expert_levels and _imitates(lo)
        self.upper_buffer = ReplayBuffer(dims.upper_in, self.upper.config.action_dim, up.buffer_size, seed + 10,
                                         expert_dim=self.upper_label_dim if self.upper_expert else 0)
        self.lower_buffer = (ReplayBuffer(dims.lower_in, dims.num_nodes, lo.buffer_size, seed + 11,
                                          expert_dim=dims.num_nodes if self.lower_expert else 0)
                             if self.lower is not None else None)
        self.periods = 0  # flight periods counted by count_period (for update_every; checkpointed)

    @property
    def upper_label_dim(self) -> int:
        """Size of an upper expert label: the option's one-hot (6), then, where
        :attr:`splits_in_upper_label`, the expert's split of each of the period's M slots (M x I)."""
        return NUM_OPTIONS + (self.dims.num_slots * self.dims.num_nodes if self.splits_in_upper_label else 0)

    def level_specs(self) -> list[LevelSpec]:
        """:meth:`levels` at this agent's dims."""
        d = self.dims
        return self.levels(d.upper_in, d.lower_in, NUM_OPTIONS, d.num_nodes, d.num_slots)

    def build(self, upper: LevelSpec, lower: LevelSpec | None) -> tuple[LearnerT, LearnerT | None]:
        """(upper learner, lower learner or None) for the specs of :meth:`levels`."""
        raise NotImplementedError

    # ---- acting -----------------------------------------------------------------------------------
    def act_upper(self, features: np.ndarray, explore: bool) -> tuple[int, np.ndarray]:
        """(option, the action stored in the upper buffer): the argmax of the actor's 6 scores."""
        a = self.upper.act(features, explore)
        return select_option(a), a

    def act_lower(self, features: np.ndarray | None, slot: int, explore: bool, sim=None) -> tuple[np.ndarray,
                                                                                                np.ndarray | None]:
        """(bandwidth ratios summing to 1, the action stored in the lower buffer or None):
        lambda_b = softmax of the actor's I scores (section 3.3.2)."""
        a = self.lower.act(features, explore)
        return bandwidth_ratios(a), a

    @property
    def needs_lower_features(self) -> bool:
        return self.lower is not None

    def set_episode(self, episode: int) -> None:
        """Schedules for this episode, each linear from its start value at episode 0 to its final
        value at the end of its annealing span, then constant:

        * each DDPG level's exploration noise N(0, sigma^2) when ``noise_anneal_episodes`` > 0 (SAC
          explores through its policy's entropy: nothing to anneal);
        * each level's imitation weight (DDPG and SAC) when ``expert_anneal_episodes`` > 0
          (:meth:`anneal_expert_weights`).
        """
        for learner, level in ((self.upper, self.config.upper), (self.lower, self.config.lower)):
            if learner is not None and learner.algo == "ddpg" and level.noise_anneal_episodes > 0:
                learner.config.exploration_noise = _linear(level.exploration_noise, level.exploration_noise_final,
                                                           episode, level.noise_anneal_episodes)
        self.anneal_expert_weights(episode)

    def anneal_expert_weights(self, episode: int) -> None:
        """Each learner's imitation weight for this episode where its level has
        ``expert_anneal_episodes`` > 0: ``expert_weight`` -> ``expert_weight_final``."""
        for learner, level in ((self.upper, self.config.upper), (self.lower, self.config.lower)):
            if learner is not None and level.expert_anneal_episodes > 0:
                learner.config.expert_weight = _linear(level.expert_weight, level.expert_weight_final,
                                                       episode, level.expert_anneal_episodes)

    # ---- learning (Algorithm 1) --------------------------------------------------------------------
    def count_period(self) -> None:
        """A flight period ended (its transitions are stored): the phase of ``update_every``.  Then
        Algorithm 1 updates each level (:meth:`update_level`); the trainer runs the lower update
        during the next flight step (``MissionSim.while_next_step``)."""
        self.periods += 1

    def update_level(self, name: str) -> dict[str, float]:
        """One update of level ``name`` ("upper" or "lower") if it is due after the counted periods:
        its buffer holds ``learning_starts`` transitions (Algorithm 1) and the period count is a
        multiple of its ``update_every`` (1: after every period).  Returns its losses, keyed
        ``"<name>/<loss>"``, or {} when it did not update."""
        learner, buffer, level = ((self.upper, self.upper_buffer, self.config.upper) if name == "upper"
                                  else (self.lower, self.lower_buffer, self.config.lower))
        b = self.config.batch_size
        if learner is None or len(buffer) < max(level.learning_starts, b) or self.periods % level.update_every:
            return {}
        return {f"{name}/{k}": v for k, v in learner.update(buffer.sample(b)).items()}

    # ---- checkpoints ---------------------------------------------------------------------------------
    def state_dict(self, with_buffers: bool = True) -> dict[str, Any]:
        state = {"algo": self.algo, "dims": self.dims.__dict__, "seed": self.seed,
                 "upper": self.upper.state_dict(), "rng": self.rng.bit_generator.state, "periods": self.periods}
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
        self.periods = int(state.get("periods", 0))  # checkpoints before update_every: 0
        if "upper_buffer" in state:
            self.upper_buffer.load_state_dict(state["upper_buffer"])
            if self.lower_buffer is not None:
                self.lower_buffer.load_state_dict(state["lower_buffer"])

    def load_actors(self, actors: dict[str, Any]) -> None:
        """Start from the actors of an actors file (:meth:`export_actors`): each level's actor and,
        for DDPG, its target actor take the file's weights; the critics stay as built."""
        for learner, key in ((self.upper, "upper_actor"), (self.lower, "lower_actor")):
            if learner is None:
                continue
            learner.actor.load_state_dict(actors[key])
            target = getattr(learner, "actor_target", None)  # SAC has none
            if target is not None:
                target.load_state_dict(actors[key])

    def export_actors(self, encoder: ObservationEncoder, scenario: str, extra: dict | None = None) -> dict[str, Any]:
        """What a planner needs to fly: the actors (no critics, no buffers) and the frozen encoder's
        weights (stored, so a later change of the encoder's initialisation cannot break a model)."""
        from ..features import FieldSettings

        out = {"format": "hdrl-actors-1", "algo": self.algo, "dims": self.dims.__dict__,
               "hidden": self.config.hidden_size, "scenario": scenario,
               "encoder_args": {"map_size": encoder.map_size, "local_crop": encoder.local_crop,
                                "global_pool": encoder.global_pool},
               "encoder": encoder.state_dict(), "sac_lower_action_scale": self.config.sac_lower_action_scale,
               "upper_actor": self.upper.actor.state_dict(), "upper_mode": type(self.upper).__name__,
               "upper_inputs": self.config.upper_inputs, "lower_inputs": self.config.lower_inputs,
               "lower_actor_arch": self.config.lower_actor, "upper_actor_arch": self.config.upper_actor,
               # the node counts it learned from; other than 7 alone, its inputs end with the node mask
               "random_layout_nodes": list(self.config.random_layout_nodes),
               # the planner inputs' collection potential and field terms (PlannerFeatures)
               **FieldSettings.of(self.config).to_actors()}
        if self.lower is not None:
            out["lower_actor"] = self.lower.actor.state_dict()
        out.update(extra or {})
        return out


def _linear(start: float, final: float, episode: int, span_episodes: int) -> float:
    """``start`` at episode 0, ``final`` from episode ``span_episodes`` on, linear in between."""
    return start + min(1.0, episode / span_episodes) * (final - start)


def _imitates(level) -> bool:
    """Whether a level's imitation weight is ever > 0 (its buffer then keeps the expert labels)."""
    return level.expert_weight > 0 or (level.expert_anneal_episodes > 0 and level.expert_weight_final > 0)
