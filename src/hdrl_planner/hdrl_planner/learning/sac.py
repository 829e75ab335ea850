"""Soft actor-critic for the TBH-SAC baseline (section 4; MODEL.md 9), one class, two modes.

* ``mode="discrete"`` (upper level): a categorical policy over n options.  The actor outputs n
  logits; twin critics output Q(s, .) over all options; the soft value is the exact expectation
  sum_a pi(a|s) [min Q'(s', a) - alpha log pi(a|s)] (Christodoulou 2019, as CleanRL's sac_atari).
  :meth:`SACLearner.act` returns a one-hot float32 vector of the chosen option, so the caller's
  "argmax of the action vector" is the same as for DDPG, and the buffer stores that one-hot.
* ``mode="continuous"`` (lower level): a squashed Gaussian over k scores, a = scale * tanh(u),
  u ~ N(mean, std^2), twin critics Q(s, a).  The caller applies softmax to the scores when executing
  (bandwidth split, section 4: "sampling from this distribution and applying the softmax").

Both: automatic entropy tuning of alpha (target entropy -k for continuous, ``0.5 * log n`` for
discrete unless set; see ``SACConfig.target_entropy_scale``), target networks for the critics only,
updated by eq. (17).  SAC has no target actor.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from hdrl_interfaces.config import AgentConfig, LevelConfig
from .base import Batch, Learner, expert_shaped
from .networks import DiscreteQNetwork, GaussianActor, QNetwork, make_action_transform, mlp_actor
from .polyak import polyak_update
from .utils import make_adam, seeded, set_single_thread

MODES = ("discrete", "continuous")


@dataclass
class SACConfig:
    """Hyper-parameters of one SAC level (Table 4 values where they apply)."""

    obs_dim: int
    action_dim: int  # n options (discrete) or k scores (continuous)
    mode: str = "continuous"
    hidden: int = 128
    actor_lr: float = 1e-4
    critic_lr: float = 1e-4
    alpha_lr: float = 1e-4
    gamma: float = 0.99
    tau: float = 0.005  # eq. (17), critics' targets
    batch_size: int = 128
    initial_alpha: float = 1.0
    autotune: bool = True  # automatic entropy tuning; False keeps alpha = initial_alpha
    target_entropy: float | None = None  # None: -k (continuous) or target_entropy_scale*log(n)
    # Discrete only.  CleanRL's Atari value is 0.89, which keeps an n = 6 policy near uniform
    # (1.59 of at most 1.79 nats) for the whole run; 0.5 (~0.9 nats: the preferred option ~75 %)
    # is our choice for a UAV that must not wander into a crash.
    target_entropy_scale: float = 0.5
    action_scale: float = 1.0  # continuous: scores = action_scale * tanh(u)
    action_transform: str = "identity"  # continuous: what the critic sees (see networks.py)
    expert_weight: float = 0.0  # auxiliary imitation loss weight (0: plain SAC; see SACLearner.update)
    seed: int = 0
    device: str = "cpu"
    single_thread: bool = True

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f"SACConfig.mode must be one of {MODES}, got {self.mode!r}")
        for name in ("obs_dim", "action_dim", "hidden", "batch_size"):
            if int(getattr(self, name)) <= 0:
                raise ValueError(f"SACConfig.{name} must be positive, got {getattr(self, name)}")
        if self.mode == "discrete" and self.action_dim < 2:
            raise ValueError("SACConfig: discrete mode needs at least 2 actions")
        if self.initial_alpha <= 0.0 or self.action_scale <= 0.0:
            raise ValueError("SACConfig: initial_alpha and action_scale must be positive")
        if self.mode == "discrete" and self.action_transform != "identity":
            raise ValueError("SACConfig: action_transform applies to continuous mode only")
        if self.expert_weight < 0.0:
            raise ValueError(f"SACConfig.expert_weight must be >= 0, got {self.expert_weight}")


class LogAlpha(nn.Module):
    """log(alpha), the entropy temperature (a module so that it checkpoints like the networks)."""

    def __init__(self, initial_alpha: float) -> None:
        super().__init__()
        self.value = nn.Parameter(torch.tensor(math.log(initial_alpha)))

    def forward(self) -> torch.Tensor:
        return self.value


def sac_config(level: LevelConfig, agent: AgentConfig, obs_dim: int, action_dim: int, mode: str, **kw) -> SACConfig:
    """The SACConfig of one level of the config tree (``agent.upper`` / ``agent.lower``); the entropy
    temperature learns at the actor's rate.  ``kw`` sets the rest (``action_transform``, ``seed``...)."""
    values = dict(hidden=agent.hidden_size, actor_lr=level.actor_lr, critic_lr=level.critic_lr,
                  alpha_lr=level.actor_lr, gamma=level.gamma, tau=level.tau, batch_size=agent.batch_size,
                  expert_weight=level.expert_weight)
    return SACConfig(obs_dim=obs_dim, action_dim=action_dim, mode=mode, **{**values, **kw})


class SACLearner(Learner):
    algo = "sac"
    config_cls = SACConfig

    def __init__(self, config: SACConfig) -> None:
        if config.single_thread:
            set_single_thread()
        super().__init__(config)
        c = config
        self.discrete = c.mode == "discrete"
        with seeded(c.seed):
            if self.discrete:
                self.actor = mlp_actor(c.obs_dim, c.hidden, c.action_dim)  # logits
                self.q1 = DiscreteQNetwork(c.obs_dim, c.action_dim, c.hidden)
                self.q2 = DiscreteQNetwork(c.obs_dim, c.action_dim, c.hidden)
            else:
                self.actor = GaussianActor(c.obs_dim, c.action_dim, c.hidden)
                self.q1 = QNetwork(c.obs_dim, c.action_dim, c.hidden)
                self.q2 = QNetwork(c.obs_dim, c.action_dim, c.hidden)
        self.actor.to(self.device)
        self._bind_acting()  # act() runs the actor in numpy (networks.numpy_forward)
        self.q1.to(self.device)
        self.q2.to(self.device)
        self.q1_target = copy.deepcopy(self.q1).requires_grad_(False)
        self.q2_target = copy.deepcopy(self.q2).requires_grad_(False)
        self.log_alpha = LogAlpha(c.initial_alpha).to(self.device)
        if c.target_entropy is not None:
            self.target_entropy = float(c.target_entropy)
        elif self.discrete:
            self.target_entropy = c.target_entropy_scale * math.log(c.action_dim)
        else:
            self.target_entropy = -float(c.action_dim)
        self.transform = make_action_transform(c.action_transform)
        with torch.no_grad():
            if self.transform(torch.zeros(1, c.action_dim)).shape != (1, c.action_dim):
                raise ValueError(f"action_transform {c.action_transform!r} changes the action size")

        self._actor_params = list(self.actor.parameters())
        self._critic_params = list(self.q1.parameters()) + list(self.q2.parameters())
        self._target_params = list(self.q1_target.parameters()) + list(self.q2_target.parameters())
        self.actor_optimizer = make_adam(self._actor_params, c.actor_lr)  # fused on CPU (utils.make_adam)
        self.critic_optimizer = make_adam(self._critic_params, c.critic_lr)
        self.alpha_optimizer = make_adam(self.log_alpha.parameters(), c.alpha_lr)
        self.modules = {"actor": self.actor, "q1": self.q1, "q2": self.q2, "q1_target": self.q1_target,
                        "q2_target": self.q2_target, "log_alpha": self.log_alpha}
        self.optimizers = {"actor": self.actor_optimizer, "critic": self.critic_optimizer,
                           "alpha": self.alpha_optimizer}

    @property
    def alpha(self) -> float:
        return float(self.log_alpha.value.detach().exp())

    # ---- policy ----------------------------------------------------------------------------------
    def _squashed_sample(self, mean: torch.Tensor, log_std: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """a = scale * tanh(u), u = mean + std * eps (reparameterised), and log pi(a|s) [B]."""
        eps = torch.randn(mean.shape, generator=self.generator, device=mean.device, dtype=mean.dtype)
        u = mean + log_std.exp() * eps
        # log N(u; mean, std) - sum log(scale * (1 - tanh(u)^2)); the tanh term in the stable form
        # log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)).
        log_prob = (-0.5 * eps.pow(2) - log_std - 0.5 * math.log(2.0 * math.pi)).sum(-1)
        log_prob = log_prob - (2.0 * (math.log(2.0) - u - F.softplus(-2.0 * u))
                               + math.log(self.config.action_scale)).sum(-1)
        return self.config.action_scale * torch.tanh(u), log_prob

    def act(self, obs: np.ndarray, explore: bool) -> np.ndarray:
        """Discrete: one-hot float32 [n] of a sampled (explore) or the most likely option.
        Continuous: scores scale * tanh(u), u sampled (explore) or u = mean; float32 [k].
        A batch [N, obs_dim] gives [N, n] / [N, k]."""
        x, single = self._obs_array(obs)
        out = self._act_forward(x)  # the actor's function in numpy (networks.numpy_forward)
        if self.discrete:
            logits = out.astype(np.float64)
            if explore:  # Gumbel-max: argmax(logits + Gumbel noise) ~ Categorical(softmax(logits))
                logits = logits + self.rng.gumbel(size=logits.shape)
            action = np.zeros(logits.shape, dtype=np.float32)
            np.put_along_axis(action, logits.argmax(-1)[:, None], 1.0, axis=-1)
        else:
            mean, log_std = (t.astype(np.float64) for t in out)
            u = mean + np.exp(log_std) * self.rng.standard_normal(mean.shape) if explore else mean
            action = (self.config.action_scale * np.tanh(u)).astype(np.float32)
        return action[0] if single else action

    # ---- learning --------------------------------------------------------------------------------
    def update(self, batch: Batch) -> dict[str, float]:
        """One update of the critics, the actor and alpha.  With ``expert_weight`` > 0 and expert
        labels in the batch (our option, off in the paper preset; as DDPG's, TD3+BC style), the
        actor loss is the soft actor loss divided by its Q scale plus expert_weight x the
        cross-entropy toward the expert's action: discrete, softmax(logits) against the option's
        one-hot; continuous, the softmax of the mean scores scale * tanh(mean) against the expert's
        split.  Nothing else changes (the same random draws)."""
        obs, action, reward, next_obs, done = self._batch(batch)
        expert = (batch["expert"].to(self.device, dtype=torch.float32)
                  if self.config.expert_weight > 0.0 and "expert" in batch else None)
        out = self._update_discrete if self.discrete else self._update_continuous
        losses = out(obs, action, reward, next_obs, done, expert)
        polyak_update(self._critic_params, self._target_params, self.config.tau)  # eq. (17)
        self.num_updates += 1
        return losses

    def _step(self, optimizer: torch.optim.Optimizer, loss: torch.Tensor, params: list) -> None:
        optimizer.zero_grad(set_to_none=True)
        loss.backward(inputs=params)
        optimizer.step()

    def _alpha_step(self, log_prob: torch.Tensor, weights: torch.Tensor | None = None) -> torch.Tensor:
        """J(alpha) = E[-log(alpha) (log pi + target_entropy)] (Haarnoja et al. 2018b)."""
        per = -(self.log_alpha.value * (log_prob.detach() + self.target_entropy))
        loss = (per * weights).sum(-1).mean() if weights is not None else per.mean()
        if self.config.autotune:
            self._step(self.alpha_optimizer, loss, list(self.log_alpha.parameters()))
        return loss

    def _with_imitation(self, actor_loss: torch.Tensor, q_scale: torch.Tensor, scores: torch.Tensor,
                        expert: torch.Tensor | None, out: dict) -> torch.Tensor:
        """The actor loss with the imitation term of :meth:`update` (unchanged without labels)."""
        if expert is None:
            return actor_loss
        return expert_shaped(actor_loss, q_scale, scores, expert, self.config.expert_weight, out)

    def _update_continuous(self, obs, action, reward, next_obs, done, expert=None) -> dict[str, float]:
        c = self.config
        alpha = self.log_alpha.value.detach().exp()
        with torch.no_grad():  # soft target: r + gamma (1 - d) (min Q'(s', a') - alpha log pi(a'|s'))
            next_a, next_logp = self._squashed_sample(*self.actor(next_obs))
            next_a = self.transform(next_a)
            next_q = torch.min(self.q1_target(next_obs, next_a), self.q2_target(next_obs, next_a))
            target = reward + c.gamma * (1.0 - done) * (next_q - alpha * next_logp)
        a = self.transform(action)
        q1, q2 = self.q1(obs, a), self.q2(obs, a)
        critic_loss = F.mse_loss(q1, target) + F.mse_loss(q2, target)
        self._step(self.critic_optimizer, critic_loss, self._critic_params)

        mean, log_std = self.actor(obs)
        pi_a, logp = self._squashed_sample(mean, log_std)
        pi_a = self.transform(pi_a)
        q_pi = torch.min(self.q1(obs, pi_a), self.q2(obs, pi_a))
        extra: dict[str, float] = {}
        actor_loss = self._with_imitation((alpha * logp - q_pi).mean(), q_pi,
                                          self.config.action_scale * torch.tanh(mean), expert, extra)
        self._step(self.actor_optimizer, actor_loss, self._actor_params)
        alpha_loss = self._alpha_step(logp)
        return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss.item(),
                "alpha_loss": alpha_loss.item(), "alpha": self.alpha, "q_mean": q1.detach().mean().item(),
                "entropy": -logp.detach().mean().item(), **extra}

    def _update_discrete(self, obs, action, reward, next_obs, done, expert=None) -> dict[str, float]:
        c = self.config
        alpha = self.log_alpha.value.detach().exp()
        with torch.no_grad():  # exact soft value over the n options
            next_logp = F.log_softmax(self.actor(next_obs), dim=-1)
            next_q = torch.min(self.q1_target(next_obs), self.q2_target(next_obs))
            next_v = (next_logp.exp() * (next_q - alpha * next_logp)).sum(-1)
            target = reward + c.gamma * (1.0 - done) * next_v
        idx = action.argmax(-1, keepdim=True)  # stored actions are one-hot (see act)
        q1 = self.q1(obs).gather(-1, idx).squeeze(-1)
        q2 = self.q2(obs).gather(-1, idx).squeeze(-1)
        critic_loss = F.mse_loss(q1, target) + F.mse_loss(q2, target)
        self._step(self.critic_optimizer, critic_loss, self._critic_params)

        logits = self.actor(obs)
        logp = F.log_softmax(logits, dim=-1)
        p = logp.exp()
        with torch.no_grad():
            q = torch.min(self.q1(obs), self.q2(obs))
        extra: dict[str, float] = {}
        actor_loss = self._with_imitation((p * (alpha * logp - q)).sum(-1).mean(), q, logits, expert, extra)
        self._step(self.actor_optimizer, actor_loss, self._actor_params)
        alpha_loss = self._alpha_step(logp, weights=p.detach())
        return {"critic_loss": critic_loss.item(), "actor_loss": actor_loss.item(),
                "alpha_loss": alpha_loss.item(), "alpha": self.alpha, "q_mean": q1.detach().mean().item(),
                "entropy": -(p * logp).detach().sum(-1).mean().item(), **extra}
