"""DDPG (section 3.3.1, eqs. 17-19/190): one learner class for every level of every algorithm.

* TBH-DDPG upper:  obs = features, action_dim = 6, ``action_transform="identity"`` (the critic takes
  (state, 6-vector of scores), MODEL.md 9); the caller executes argmax of the scores.
* TBH-DDPG lower:  obs = features + one-hot slot, action_dim = I = 7, ``action_transform="softmax"``
  so the critic sees the bandwidth split lambda_b = softmax(scores) (section 3.3.2); the caller
  executes a_b = B * softmax(scores).
* TBJN-DDPG:       action_dim = 6 + M * I = 34, ``action_transform="block_softmax:6:7"``.
* TDMA-DDPG:       the upper learner only.

The replay buffer stores what :meth:`DDPGLearner.act` returned (the noisy raw scores); the transform
is applied inside the learner, identically to stored actions and to the actor's output.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import torch
from torch.nn import functional as F

from hdrl_interfaces.config import AgentConfig, LevelConfig
from .base import Batch, Learner, expert_shaped
from .networks import PerNodeActor, PerOptionActor, QNetwork, make_action_transform, mlp_actor
from .polyak import polyak_update
from .utils import make_adam, seeded, set_single_thread


@dataclass
class DDPGConfig:
    """Hyper-parameters of one DDPG level; defaults are Table 4's upper level.  A level of the config
    tree (whose defaults are Table 4, both levels: ``hdrl_interfaces.config.AgentConfig``) becomes one
    through :func:`ddpg_config`."""

    obs_dim: int
    action_dim: int
    hidden: int = 128  # Table 4 hidden layer size
    actor_lr: float = 1e-4
    critic_lr: float = 1e-4
    gamma: float = 0.99  # discount factor, eq. (190)
    tau: float = 0.005  # soft update parameter epsilon, eq. (17)
    batch_size: int = 128  # S_batch
    exploration_noise: float = 3.0  # std of N(0, sigma^2) added to the scores when exploring
    action_transform: str = "identity"  # what the critic sees of an action (see networks.py)
    expert_weight: float = 0.0  # auxiliary imitation loss weight (0: the paper's DDPG, eq. 18 alone)
    # the action's blocks for the imitation loss, each its own softmax (imitation_loss); () = one
    # block, the whole action.  TBJN-DDPG: (6, 7, 7, 7, 7), the option and each slot's split
    imitation_blocks: tuple[int, ...] = ()
    # per-node actor (networks.PerNodeActor): the input columns of each node and the shared ones
    # (and the node mask's, agent.node_mask); None: the paper's MLP actor
    node_layout: tuple | None = None
    # PerOptionActor (upper_actor per_option...): moves, shared, land column (and pooled node columns, node mask)
    option_layout: tuple | None = None
    seed: int = 0
    device: str = "cpu"
    single_thread: bool = True  # torch.set_num_threads(1) on construction

    def __post_init__(self) -> None:
        for name in ("obs_dim", "action_dim", "hidden", "batch_size"):
            if int(getattr(self, name)) <= 0:
                raise ValueError(f"DDPGConfig.{name} must be positive, got {getattr(self, name)}")
        if not 0.0 <= self.tau <= 1.0 or not 0.0 <= self.gamma <= 1.0:
            raise ValueError(f"DDPGConfig: tau and gamma must lie in [0, 1], got {self.tau}, {self.gamma}")
        if self.exploration_noise < 0.0:
            raise ValueError(f"DDPGConfig.exploration_noise must be >= 0, got {self.exploration_noise}")
        if self.imitation_blocks and (sum(self.imitation_blocks) != self.action_dim
                                      or min(self.imitation_blocks) <= 0):
            raise ValueError(f"DDPGConfig.imitation_blocks {self.imitation_blocks} must be positive sizes "
                             f"that add up to action_dim {self.action_dim}")


def ddpg_config(level: LevelConfig, agent: AgentConfig, obs_dim: int, action_dim: int, **kw) -> DDPGConfig:
    """The DDPGConfig of one level of the config tree (``agent.upper`` / ``agent.lower``, Table 4);
    ``kw`` sets the rest (``action_transform``, ``seed``, ``node_layout``...) or overrides."""
    values = dict(hidden=agent.hidden_size, actor_lr=level.actor_lr, critic_lr=level.critic_lr, gamma=level.gamma,
                  tau=level.tau, batch_size=agent.batch_size, exploration_noise=level.exploration_noise,
                  expert_weight=level.expert_weight)
    return DDPGConfig(obs_dim=obs_dim, action_dim=action_dim, **{**values, **kw})


def table4_upper(obs_dim: int, action_dim: int = 6, **kw) -> DDPGConfig:
    """Table 4, upper level (the config's ``agent.upper`` defaults): gamma 0.99, tau 0.005, lr 1e-4,
    noise 3, batch 128, hidden 128."""
    return ddpg_config(AgentConfig().upper, AgentConfig(), obs_dim, action_dim, **kw)


def table4_lower(obs_dim: int, action_dim: int = 7, **kw) -> DDPGConfig:
    """Table 4, lower level (the config's ``agent.lower`` defaults): gamma 0.995, tau 1e-5, lr 1e-4,
    noise 1; the critic sees softmax(scores)."""
    return ddpg_config(AgentConfig().lower, AgentConfig(), obs_dim, action_dim, **{"action_transform": "softmax", **kw})


class DDPGLearner(Learner):
    """Deterministic actor pi(s; theta^pi), critic Q(s, a; theta^Q), their targets and Adam optimisers."""

    algo = "ddpg"
    config_cls = DDPGConfig

    def __init__(self, config: DDPGConfig) -> None:
        if config.single_thread:
            set_single_thread()
        super().__init__(config)
        c = config
        with seeded(c.seed):
            if c.node_layout is not None:
                self.actor = PerNodeActor(*c.node_layout[:2], c.hidden, *c.node_layout[2:]).to(self.device)
            elif c.option_layout is not None:
                self.actor = PerOptionActor(*c.option_layout[:2], c.hidden, *c.option_layout[2:]).to(self.device)
            else:
                self.actor = mlp_actor(c.obs_dim, c.hidden, c.action_dim).to(self.device)
            self.critic = QNetwork(c.obs_dim, c.action_dim, c.hidden).to(self.device)
        # Targets start as exact copies (theta' = theta), then follow eq. (17).
        self.actor_target = copy.deepcopy(self.actor).requires_grad_(False)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self._bind_acting()  # act() runs the actor in numpy (networks.numpy_forward)
        self.transform = make_action_transform(c.action_transform)
        with torch.no_grad():  # fail now, not at the first update, on a bad transform/action_dim pair
            if self.transform(torch.zeros(1, c.action_dim)).shape != (1, c.action_dim):
                raise ValueError(f"action_transform {c.action_transform!r} changes the action size")
        # Fused Adam: torch 2.13 supports fused=True on CPU (make_adam checks, else foreach).
        self.actor_optimizer = make_adam(self.actor.parameters(), c.actor_lr)
        self.critic_optimizer = make_adam(self.critic.parameters(), c.critic_lr)
        self._actor_params = list(self.actor.parameters())
        self._critic_params = list(self.critic.parameters())
        self._pairs = (self._actor_params + self._critic_params,
                       list(self.actor_target.parameters()) + list(self.critic_target.parameters()))
        self.modules = {"actor": self.actor, "critic": self.critic,
                        "actor_target": self.actor_target, "critic_target": self.critic_target}
        self.optimizers = {"actor": self.actor_optimizer, "critic": self.critic_optimizer}

    def act(self, obs: np.ndarray, explore: bool) -> np.ndarray:
        """Raw scores pi(s) (+ N(0, sigma^2) noise when ``explore``), float32 [action_dim] or [N, action_dim].

        The noise comes from the learner's own seeded numpy generator (Algorithm 1: "add noise").
        """
        x, single = self._obs_array(obs)
        scores = self._act_forward(x)  # the actor's function in numpy (networks.numpy_forward)
        if explore and self.config.exploration_noise > 0.0:
            scores = scores + self.rng.normal(0.0, self.config.exploration_noise, size=scores.shape)
        scores = scores.astype(np.float32, copy=False)
        return scores[0] if single else scores

    def update(self, batch: Batch) -> dict[str, float]:
        """One gradient step on the critic (eq. 19), one on the actor (eq. 18), then eq. (17)."""
        c = self.config
        obs, action, reward, next_obs, done = self._batch(batch)

        # eq. (190): T a = r + gamma * Q'(s', pi'(s'; theta^pi'); theta^Q'), not bootstrapped past
        # the episode's end.
        with torch.no_grad():
            next_q = self.critic_target(next_obs, self.transform(self.actor_target(next_obs)))
            target = reward + c.gamma * (1.0 - done) * next_q

        # eq. (19): L(theta^Q) = E[(Q(s, a) - T a)^2]
        q = self.critic(obs, self.transform(action))
        critic_loss = F.mse_loss(q, target)
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()

        # eq. (18): L(theta^pi) = E[-Q(s, pi(s))]; gradients only into the actor's parameters.
        scores = self.actor(obs)
        q_pi = self.critic(obs, self.transform(scores))
        actor_loss = -q_pi.mean()
        out = {}
        if c.expert_weight > 0.0 and "expert" in batch:
            # Expert-shaped DDPG (our option, off in the paper preset): as TD3+BC, the Q term is
            # normalised by its own scale, plus expert_weight x the cross-entropy between
            # softmax(scores) and the expert's target distribution (the oracle's option one-hot,
            # or the reward-aware bandwidth split).
            target = batch["expert"].to(self.device, dtype=torch.float32)
            actor_loss = expert_shaped(actor_loss, q_pi, scores, target, c.expert_weight, out, c.imitation_blocks)
        self.actor_optimizer.zero_grad(set_to_none=True)
        actor_loss.backward(inputs=self._actor_params)
        self.actor_optimizer.step()

        # eq. (17): theta' = tau * theta + (1 - tau) * theta' for both targets at once.
        polyak_update(*self._pairs, c.tau)
        self.num_updates += 1
        return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss.item(),
                "q_mean": q.detach().mean().item(), **out}
