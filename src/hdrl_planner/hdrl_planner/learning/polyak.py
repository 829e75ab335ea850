"""Soft target update, eq. (17): theta' = eps * theta + (1 - eps) * theta'  (eps = tau, Table 4)."""

from __future__ import annotations

from collections.abc import Iterable

import torch
from torch import nn


@torch.no_grad()
def polyak_update(params: Iterable[torch.Tensor], target_params: Iterable[torch.Tensor], tau: float) -> None:
    """In place on ``target_params``: theta' <- tau * theta + (1 - tau) * theta'   (eq. 17).

    Multi-tensor ``torch._foreach_*`` kernels: one call for all tensors instead of a Python loop.
    """
    params = list(params)
    target_params = list(target_params)
    if len(params) != len(target_params):
        raise ValueError(f"polyak_update: {len(params)} parameters but {len(target_params)} targets")
    if not 0.0 <= tau <= 1.0:
        raise ValueError(f"polyak_update: tau must lie in [0, 1], got {tau}")
    torch._foreach_mul_(target_params, 1.0 - tau)
    torch._foreach_add_(target_params, params, alpha=tau)


def soft_update(net: nn.Module, target: nn.Module, tau: float) -> None:
    """eq. (17) for every parameter of ``target`` from the matching one of ``net``."""
    polyak_update(net.parameters(), target.parameters(), tau)


def hard_update(net: nn.Module, target: nn.Module) -> None:
    """theta' <- theta (eq. 17 with tau = 1), used once when the targets are created."""
    target.load_state_dict(net.state_dict())
