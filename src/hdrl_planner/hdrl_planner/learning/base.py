"""What DDPG and SAC learners share: construction helpers, acting on numpy, checkpoints."""

from __future__ import annotations

import dataclasses
import os
from typing import Any, ClassVar

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from .networks import numpy_forward

Batch = dict[str, torch.Tensor]


def imitation_loss(scores: torch.Tensor, target: torch.Tensor, blocks: tuple[int, ...] = ()) -> torch.Tensor:
    """The auxiliary imitation term: the batch mean of sum_k CE(target_k, softmax(scores_k)) over the
    action's blocks k (``blocks`` sizes; () = one block, the whole action), CE(t, p) = -sum_j t_j log p_j.
    A block whose target is all zero adds nothing (TBJN-DDPG: a slot the episode did not fly)."""
    sizes = list(blocks) or [scores.shape[-1]]
    parts = [-(t * F.log_softmax(s_, dim=-1)).sum(-1)
             for s_, t in zip(scores.split(sizes, dim=-1), target.split(sizes, dim=-1))]
    return torch.stack(parts, dim=-1).sum(-1).mean()


def expert_shaped(actor_loss: torch.Tensor, q: torch.Tensor, scores: torch.Tensor, target: torch.Tensor,
                  weight: float, out: dict, blocks: tuple[int, ...] = ()) -> torch.Tensor:
    """Expert-shaped actor loss (our option, off in the paper preset; TD3+BC style, DDPG and SAC):
    the learner's own actor loss divided by its Q scale, plus ``weight`` x :func:`imitation_loss`
    toward the expert's ``target``; the imitation loss goes to ``out["imitation_loss"]``."""
    imitation = imitation_loss(scores, target, blocks)
    out["imitation_loss"] = imitation.item()
    return actor_loss / q.abs().mean().detach().clamp_min(1e-6) + weight * imitation


class Learner:
    """Base class: a learner owns its networks, optimisers and random generators.

    Subclasses set ``algo`` and ``config_cls`` and fill ``self.modules`` / ``self.optimizers``
    (name -> object with ``state_dict``/``load_state_dict``).  Randomness: ``self.rng`` (numpy,
    exploration in :meth:`act`) and ``self.generator`` (torch, sampling inside :meth:`update`), both
    seeded from ``config.seed``; network initialisation is seeded too, so a learner is a function
    of its config.
    """

    algo: ClassVar[str] = "base"
    config_cls: ClassVar[type]

    def __init__(self, config) -> None:
        self.config = config
        self.device = torch.device(config.device)
        self.rng = np.random.default_rng([config.seed, 1])
        self.generator = torch.Generator(device=self.device)
        self.generator.manual_seed(int(np.random.default_rng([config.seed, 2]).integers(2**62)))
        self.num_updates = 0
        self.modules: dict[str, nn.Module] = {}
        self.optimizers: dict[str, torch.optim.Optimizer] = {}

    # ---- acting --------------------------------------------------------------------------------
    def _bind_acting(self) -> None:
        """Build :attr:`_act_forward`, the actor's function in numpy on views of ``self.actor``'s
        weights (:func:`networks.numpy_forward`), which ``act`` flies.  Subclasses call it once their
        actor is on its device."""
        self._act_forward = numpy_forward(self.actor)

    def __getstate__(self) -> dict[str, Any]:
        # the numpy pass views this learner's tensors: a copy (copy.deepcopy, pickle) builds its own
        state = self.__dict__.copy()
        state.pop("_act_forward", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        if "actor" in state:
            self._bind_acting()

    # ---- helpers -------------------------------------------------------------------------------
    def _obs_array(self, obs: np.ndarray) -> tuple[np.ndarray, bool]:
        """``obs`` as a float32 [N, obs_dim] array, and whether it was a single observation."""
        arr = np.asarray(obs, dtype=np.float32)
        single = arr.ndim == 1
        if arr.ndim not in (1, 2) or arr.shape[-1] != self.config.obs_dim:
            raise ValueError(f"{type(self).__name__}.act: observation shape {arr.shape}, "
                             f"expected [{self.config.obs_dim}] or [N, {self.config.obs_dim}]")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{type(self).__name__}.act: non-finite observation")
        return np.ascontiguousarray(arr.reshape(-1, self.config.obs_dim)), single

    def _batch(self, batch: Batch) -> tuple[torch.Tensor, ...]:
        dev = self.device
        return tuple(batch[k].to(dev, dtype=torch.float32)
                     for k in ("obs", "action", "reward", "next_obs", "done"))

    # ---- checkpoints ---------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Networks, targets, optimisers (Adam moments included), generators, update count, config."""
        return {
            "algo": self.algo,
            "config": dataclasses.asdict(self.config),
            "modules": {k: m.state_dict() for k, m in self.modules.items()},
            "optimizers": {k: o.state_dict() for k, o in self.optimizers.items()},
            "rng_state": self.rng.bit_generator.state,
            "torch_generator_state": self.generator.get_state(),
            "num_updates": self.num_updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        if state.get("algo") != self.algo:
            raise ValueError(f"{type(self).__name__}.load_state_dict: checkpoint is for {state.get('algo')!r}")
        mine = dataclasses.asdict(self.config)
        for key in ("obs_dim", "action_dim", "hidden"):
            if state["config"][key] != mine[key]:
                raise ValueError(f"{type(self).__name__}.load_state_dict: checkpoint {key} = "
                                 f"{state['config'][key]}, this learner has {mine[key]}")
        for k, m in self.modules.items():
            m.load_state_dict(state["modules"][k])
        for k, o in self.optimizers.items():
            o.load_state_dict(state["optimizers"][k])
        self.rng.bit_generator.state = state["rng_state"]
        self.generator.set_state(state["torch_generator_state"].cpu())
        self.num_updates = int(state["num_updates"])

    def save(self, path: str | os.PathLike) -> None:
        torch.save(self.state_dict(), path)

    def load(self, path: str | os.PathLike) -> None:
        self.load_state_dict(torch.load(path, map_location=self.device, weights_only=True))

    @classmethod
    def from_checkpoint(cls, path: str | os.PathLike, **overrides: Any) -> Learner:
        """A learner rebuilt from the config stored in ``path`` (``overrides`` e.g. ``device``)."""
        state = torch.load(path, map_location="cpu", weights_only=True)
        config = cls.config_cls(**{**state["config"], **overrides})
        learner = cls(config)
        learner.load_state_dict(state)
        return learner

    def parameter_count(self) -> int:
        """Trainable parameters of the online networks (targets excluded)."""
        return sum(p.numel() for name, m in self.modules.items() if not name.endswith("_target")
                   for p in m.parameters())
