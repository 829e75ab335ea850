"""Actor and critic networks (section 3.3.1) and the action transforms seen by the critics.

Every network is a 3-layer MLP, Linear(in, h) -> ReLU -> Linear(h, h) -> ReLU -> Linear(h, out).
MODEL.md 8: the paper's Table 5 FLOP counts are reproduced exactly by an actor made of these three
Linear layers (the ReLUs cost no multiply-accumulates), so the depth is fixed at three.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F


def mlp(in_dim: int, hidden: int, out_dim: int) -> nn.Sequential:
    """Linear(in, h) -> ReLU -> Linear(h, h) -> ReLU -> Linear(h, out): exactly 3 Linear layers."""
    return nn.Sequential(
        nn.Linear(in_dim, hidden),
        nn.ReLU(),
        nn.Linear(hidden, hidden),
        nn.ReLU(),
        nn.Linear(hidden, out_dim),
    )


def mlp_actor(in_dim: int, hidden: int, out_dim: int) -> nn.Sequential:
    """pi(s; theta^pi): state features -> ``out_dim`` raw scores (no output squashing).

    Upper level: 6 option scores (the option is their argmax); lower level: I = 7 bandwidth scores
    (softmax gives lambda_b, section 3.3.2); TBJN: 6 + M * I = 34 scores.
    """
    return mlp(in_dim, hidden, out_dim)


def _np(t: torch.Tensor) -> np.ndarray:
    """A numpy view of a CPU parameter (or of a slice or transpose of it): it shares the tensor's
    memory, which optimiser steps and ``load_state_dict`` write in place (see :func:`numpy_forward`)."""
    return t.detach().numpy()


def _mlp_numpy(net: nn.Sequential) -> Callable[[np.ndarray], np.ndarray]:
    """:func:`mlp`'s function on numpy arrays, on views of its weights (see :func:`numpy_forward`)."""
    layers = [(_np(m.weight.T), _np(m.bias)) for m in net if isinstance(m, nn.Linear)]
    if len(layers) != 3 or len(net) != 5:
        raise TypeError(f"numpy_forward: expected the 3-Linear mlp(), got {net}")
    (w1, b1), (w2, b2), (w3, b3) = layers

    def forward(x: np.ndarray) -> np.ndarray:
        h = np.maximum(x @ w1 + b1, 0.0)
        return np.maximum(h @ w2 + b2, 0.0) @ w3 + b3
    return forward


#: The score of a node that is absent (a padded column, ``mask_index``): softmax gives it no band.
ABSENT_NODE_SCORE = -1e9


def _masked_mean(h, mask):
    """The mean of ``h`` [..., I, h] over the nodes present (``mask`` [..., I] of 1 / 0; None: all),
    torch or numpy: sum_i m_i h_i / max(sum_i m_i, 1)."""
    if mask is None:
        return h.mean(-2)
    return (h * mask[..., None]).sum(-2) / (mask.sum(-1)[..., None]).clip(min=1.0)


class PerNodeActor(nn.Module):
    """Lower actor that scores every IoT node with the same weights (``agent.lower_actor: per_node``).

    Node i's inputs x_i (its columns of the ``nodes`` / ``nodes+risk`` features) and the shared
    inputs g (E, slot one-hot) go through Linear -> ReLU; the mean of those hidden vectors over the
    nodes (what the others need: the water level of the split) joins each node's own in the second
    Linear -> ReLU; a third Linear gives node i's score.  Three Linear layers, as every network here,
    but the same for every node, so a node's band depends on its own state and the pool, never on
    its index in the scenario file (the flat MLP has to learn each node position separately).

    ``mask_index`` (``agent.node_mask``: inputs padded to the largest node count of the training
    layouts): node i is present where input ``mask_index[i]`` is 1; the mean is over the present
    nodes and an absent node scores :data:`ABSENT_NODE_SCORE`.  With every node present (a layout
    flown at its own count) it is the function without the mask.
    """

    def __init__(self, node_index: list[list[int]], global_index: list[int], hidden: int,
                 mask_index: list[int] | None = None) -> None:
        super().__init__()
        self.register_buffer("node_index", torch.as_tensor(node_index, dtype=torch.long), persistent=False)
        self.register_buffer("global_index", torch.as_tensor(global_index, dtype=torch.long), persistent=False)
        self.register_buffer("mask_index", None if mask_index is None else torch.as_tensor(mask_index, dtype=torch.long),
                             persistent=False)
        per_node, shared = self.node_index.shape[1], len(global_index)
        self.embed = nn.Linear(per_node + shared, hidden)
        self.mix = nn.Linear(2 * hidden, hidden)
        self.score = nn.Linear(hidden, 1)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        # The concatenations of the docstring are done on the weights instead of the activations:
        # W [x_i; g] = W_x x_i + W_g g and W' [h_i; pool] = W'_h h_i + W'_p pool, with the shared
        # halves (g, pool) multiplied once per sample instead of once per node.  Same parameters and
        # the same function as concatenating (tests/learning/test_expert_learning.py), at 60% of the
        # multiply-accumulates of the mix layer.
        per_node = self.node_index.shape[1]
        nodes = obs[..., self.node_index]  # [..., I, f]
        shared = obs[..., self.global_index]  # [..., s]
        w, b = self.embed.weight, self.embed.bias
        h = F.relu(F.linear(nodes, w[:, :per_node]) + F.linear(shared, w[:, per_node:], b).unsqueeze(-2))
        hidden = h.shape[-1]
        w = self.mix.weight
        mask = None if self.mask_index is None else obs[..., self.mask_index]  # [..., I]
        pool = _masked_mean(h, mask)  # [..., h]
        h = F.relu(F.linear(h, w[:, :hidden]) + F.linear(pool, w[:, hidden:], self.mix.bias).unsqueeze(-2))
        scores = self.score(h).squeeze(-1)  # [..., I] scores (softmax gives lambda_b)
        return scores if mask is None else scores.masked_fill(mask <= 0.0, ABSENT_NODE_SCORE)

    def numpy_forward(self) -> Callable[[np.ndarray], np.ndarray]:
        """:meth:`forward` on numpy arrays [..., obs_dim], on views of the weights (:func:`numpy_forward`)."""
        per_node, hidden = self.node_index.shape[1], self.mix.weight.shape[0]
        node_index, global_index = self.node_index.cpu().numpy(), self.global_index.cpu().numpy()
        w = self.embed.weight
        w_node, w_shared, b = _np(w[:, :per_node].T), _np(w[:, per_node:].T), _np(self.embed.bias)
        w = self.mix.weight
        w_own, w_pool, b_mix = _np(w[:, :hidden].T), _np(w[:, hidden:].T), _np(self.mix.bias)
        w_score, b_score = _np(self.score.weight[0]), _np(self.score.bias)
        mask_index = None if self.mask_index is None else self.mask_index.cpu().numpy()

        def forward(obs: np.ndarray) -> np.ndarray:
            h = np.maximum(obs[..., node_index] @ w_node + (obs[..., global_index] @ w_shared + b)[..., None, :], 0.0)
            mask = None if mask_index is None else obs[..., mask_index]
            h = np.maximum(h @ w_own + (_masked_mean(h, mask) @ w_pool + b_mix)[..., None, :], 0.0)
            scores = h @ w_score + b_score
            return scores if mask is None else np.where(mask > 0.0, scores, np.float32(ABSENT_NODE_SCORE))
        return forward


class PerOptionActor(nn.Module):
    """Upper actor that scores the four moves with the same weights (``agent.upper_actor: per_option``).

    Option o's inputs x_o are its move's columns of the planner features (what lies that way: the
    cancelled flag, the changes in moves to L, LoS coverage, jammer layer and potential, and the
    expert rule's two terms) -- zeros for hover and land -- with a one-hot of its kind (move, hover,
    land); the shared inputs g are the rest (battery, flags, nodes, the UAV's own cell).  As in
    :class:`PerNodeActor`: Linear -> ReLU per option, the mean over the options joins each option's
    own in the second Linear -> ReLU, a third Linear gives the option's score.  A move's score then
    depends on what lies in its direction and the pool, never on which direction it is, so a rule
    learned for heading north also holds for heading east (the flat MLP learns each direction apart).
    Output order: the :class:`uav_sim.flight.Option` order (N, E, S, W, hover, land).

    ``land_index`` (``agent.upper_actor: per_option_land``): each option's inputs get one more column,
    0 for every option but land, whose column holds input ``land_index`` (the land-now flag).  Landing
    is due once per episode; with the flag among the shared inputs alone it moves every option's
    first layer alike and the land score must come from its interaction with the kind one-hot (on
    generator layout 559017 the flag raised the land and hover scores by about as much, and the
    UAV hovered on L until the battery was empty).  In its own column it raises the land score alone.

    ``node_index`` (``agent.upper_actor: per_option_land_pooled``): the per-node columns of the shared
    inputs (node i's remaining data, offset to the UAV and LoS flag) are not read one column per node:
    a Linear -> ReLU of each node's columns, the same for every node, is averaged over the nodes and
    that mean (``hidden`` wide) takes their place among the shared inputs.  No weight then depends on
    the node count, and with a per-node lower actor the model flies a scenario with any number of
    nodes (:func:`~.actors_file.flies_any_node_count`).  ``mask_index`` (``agent.node_mask``): the
    mean is over the nodes present, as in :class:`PerNodeActor`.
    """

    KINDS = (0, 0, 0, 0, 1, 2)  # move, move, move, move, hover, land

    def __init__(self, move_index: list[list[int]], shared_index: list[int], hidden: int,
                 land_index: int | None = None, node_index: list[list[int]] | None = None,
                 mask_index: list[int] | None = None) -> None:
        super().__init__()
        if node_index is not None:  # the shared columns without the per-node ones (those are pooled)
            in_nodes = {c for cols in node_index for c in cols}
            shared_index = [c for c in shared_index if c not in in_nodes]
        self.register_buffer("move_index", torch.as_tensor(move_index, dtype=torch.long), persistent=False)
        self.register_buffer("shared_index", torch.as_tensor(shared_index, dtype=torch.long), persistent=False)
        self.register_buffer("kinds", torch.eye(3)[list(self.KINDS)], persistent=False)  # [6, 3]
        self.land_index = land_index
        self.per_option = self.move_index.shape[1] + 3 + (land_index is not None)
        self.node_embed = None
        pooled = 0
        if node_index is not None:
            self.register_buffer("node_index", torch.as_tensor(node_index, dtype=torch.long), persistent=False)
            self.node_embed = nn.Linear(self.node_index.shape[1], hidden)
            pooled = hidden
        if mask_index is not None and node_index is None:
            raise ValueError("PerOptionActor: a node mask needs the pooled node columns (node_index)")
        self.register_buffer("mask_index", None if mask_index is None else torch.as_tensor(mask_index, dtype=torch.long),
                             persistent=False)
        self.embed = nn.Linear(self.per_option + len(shared_index) + pooled, hidden)
        self.mix = nn.Linear(2 * hidden, hidden)
        self.score = nn.Linear(hidden, 1)

    def _shared(self, obs: torch.Tensor) -> torch.Tensor:
        """The shared inputs g: the shared columns, then (pooled) the mean over the nodes of the node network."""
        shared = obs[..., self.shared_index]
        if self.node_embed is None:
            return shared
        mask = None if self.mask_index is None else obs[..., self.mask_index]
        pool = _masked_mean(F.relu(self.node_embed(obs[..., self.node_index])), mask)  # [..., hidden]
        return torch.cat([shared, pool], dim=-1)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        moves = obs[..., self.move_index]  # [..., 4, f]
        stay = moves.new_zeros(moves.shape[:-2] + (len(self.KINDS) - moves.shape[-2], moves.shape[-1]))
        columns = [torch.cat([moves, stay], dim=-2), self.kinds.expand(moves.shape[:-2] + self.kinds.shape)]
        if self.land_index is not None:  # the land-now flag in the land option's own column
            flag = obs[..., self.land_index:self.land_index + 1].unsqueeze(-2)  # [..., 1, 1]
            columns.append(torch.cat([flag.new_zeros(flag.shape[:-2] + (len(self.KINDS) - 1, 1)), flag], dim=-2))
        options = torch.cat(columns, dim=-1)  # [..., 6, f + 3 (+ 1)]
        shared = self._shared(obs)
        w, b = self.embed.weight, self.embed.bias  # the shared half once per sample (PerNodeActor.forward)
        h = F.relu(F.linear(options, w[:, :self.per_option]) + F.linear(shared, w[:, self.per_option:], b).unsqueeze(-2))
        hidden = h.shape[-1]
        w = self.mix.weight
        h = F.relu(F.linear(h, w[:, :hidden]) + F.linear(h.mean(dim=-2), w[:, hidden:], self.mix.bias).unsqueeze(-2))
        return self.score(h).squeeze(-1)  # [..., 6] option scores

    def numpy_forward(self) -> Callable[[np.ndarray], np.ndarray]:
        """:meth:`forward` on numpy arrays [..., obs_dim], on views of the weights (:func:`numpy_forward`).
        The options' first layer is split by column kind: the moves' own columns (zero for hover and
        land), the kind one-hot (it picks one weight column per option) and the land flag (the land
        option's alone)."""
        moves, hidden = self.move_index.shape[1], self.mix.weight.shape[0]
        move_index, shared_index = self.move_index.cpu().numpy(), self.shared_index.cpu().numpy()
        w = self.embed.weight
        w_move, w_kind, b = _np(w[:, :moves].T), _np(w[:, moves:moves + 3].T), _np(self.embed.bias)
        w_land = _np(w[:, moves + 3]) if self.land_index is not None else None
        w_shared = _np(w[:, self.per_option:].T)
        w = self.mix.weight
        w_own, w_pool, b_mix = _np(w[:, :hidden].T), _np(w[:, hidden:].T), _np(self.mix.bias)
        w_score, b_score = _np(self.score.weight[0]), _np(self.score.bias)
        land, num_moves, kinds = self.land_index, self.move_index.shape[0], np.array(self.KINDS)
        pooled = self.node_embed is not None
        if pooled:
            node_index = self.node_index.cpu().numpy()
            w_node, b_node = _np(self.node_embed.weight.T), _np(self.node_embed.bias)
            mask_index = None if self.mask_index is None else self.mask_index.cpu().numpy()

        def shared_of(obs: np.ndarray) -> np.ndarray:  # as _shared
            if not pooled:
                return obs[..., shared_index]
            mask = None if mask_index is None else obs[..., mask_index]
            pool = _masked_mean(np.maximum(obs[..., node_index] @ w_node + b_node, 0.0), mask)
            return np.concatenate([obs[..., shared_index], pool], axis=-1)

        def forward(obs: np.ndarray) -> np.ndarray:
            h = (w_kind[kinds] + b) + (shared_of(obs) @ w_shared)[..., None, :]  # [..., 6, h]
            h[..., :num_moves, :] += obs[..., move_index] @ w_move
            if land is not None:
                h[..., -1, :] += obs[..., land:land + 1] * w_land
            h = np.maximum(h, 0.0)
            h = np.maximum(h @ w_own + (h.mean(axis=-2) @ w_pool + b_mix)[..., None, :], 0.0)
            return h @ w_score + b_score
        return forward


def numpy_forward(actor: nn.Module) -> Callable:
    """An actor's forward pass in numpy, for acting one observation at a time.

    For an actor on the CPU (:func:`mlp_actor`, :class:`PerNodeActor`, :class:`PerOptionActor`, or
    SAC's :class:`GaussianActor`, which gives (mean, log_std)), a function of float32 observations
    [..., obs_dim] that computes the module's function (tests/learning/test_numpy_actor.py) on numpy
    views of its parameters.  They share the tensors' memory, which optimiser steps and
    ``load_state_dict`` write in place, so it always flies the current weights (nothing is copied,
    nothing can go stale).  A single observation costs torch about 200 us of per-call overhead on
    this CPU for 3 Linear layers, numpy about 40 us (BENCHMARKS.md, 2026-12-23 late night); training acts once
    per slot.  Elsewhere (a CUDA device) the module itself, under ``torch.inference_mode``."""
    if any(p.device.type != "cpu" for p in actor.parameters()):
        device = next(actor.parameters()).device

        def on_device(obs: np.ndarray):
            with torch.inference_mode():
                out = actor(torch.from_numpy(obs).to(device))
            return tuple(t.cpu().numpy() for t in out) if isinstance(out, tuple) else out.cpu().numpy()
        return on_device
    return actor.numpy_forward() if hasattr(actor, "numpy_forward") else _mlp_numpy(actor)


class QNetwork(nn.Module):
    """Q(s, a; theta^Q) = MLP(concat(s, a)) -> scalar, the DDPG critic and the continuous SAC critic."""

    def __init__(self, obs_dim: int, action_dim: int, hidden: int) -> None:
        super().__init__()
        self.net = mlp(obs_dim + action_dim, hidden, 1)

    def forward(self, obs: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        return self.net(torch.cat((obs, action), dim=-1)).squeeze(-1)


class DiscreteQNetwork(nn.Module):
    """Q(s, .) for n discrete actions in one pass (discrete SAC critic): state -> [n] values."""

    def __init__(self, obs_dim: int, num_actions: int, hidden: int) -> None:
        super().__init__()
        self.net = mlp(obs_dim, hidden, num_actions)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.net(obs)


class GaussianActor(nn.Module):
    """Squashed Gaussian policy head for continuous SAC: state -> (mean, log_std) of k scores.

    One MLP whose last Linear outputs 2k values (so it keeps the 3-Linear shape); log_std is squashed
    into [log_std_min, log_std_max] with tanh as CleanRL does.  Actions are ``scale * tanh(u)``,
    ``u ~ N(mean, std^2)``.
    """

    def __init__(self, obs_dim: int, action_dim: int, hidden: int,
                 log_std_min: float = -5.0, log_std_max: float = 2.0) -> None:
        super().__init__()
        self.action_dim = action_dim
        self.net = mlp(obs_dim, hidden, 2 * action_dim)
        self.log_std_min = log_std_min
        self.log_std_max = log_std_max

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mean, log_std = self.net(obs).split(self.action_dim, dim=-1)
        log_std = torch.tanh(log_std)
        log_std = self.log_std_min + 0.5 * (self.log_std_max - self.log_std_min) * (log_std + 1.0)
        return mean, log_std

    def numpy_forward(self) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """:meth:`forward` on numpy arrays [..., obs_dim], on views of the weights (:func:`numpy_forward`)."""
        net, k, lo, hi = _mlp_numpy(self.net), self.action_dim, self.log_std_min, self.log_std_max

        def forward(obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            out = net(obs)
            return out[..., :k], lo + 0.5 * (hi - lo) * (np.tanh(out[..., k:]) + 1.0)
        return forward


# ---- action transforms: what the critic sees of an action --------------------------------------
class BlockSoftmax(nn.Module):
    """Identity on the first ``head`` entries, softmax over each following block of ``block`` entries.

    For TBJN-DDPG (6 flight scores, then M = 4 blocks of I = 7 bandwidth scores) the critic then sees
    the 6 scores and the four bandwidth splits lambda_b.
    """

    def __init__(self, head: int, block: int) -> None:
        super().__init__()
        if head < 0 or block <= 0:
            raise ValueError(f"BlockSoftmax: head must be >= 0 and block > 0, got {head}, {block}")
        self.head = head
        self.block = block

    def forward(self, a: torch.Tensor) -> torch.Tensor:
        head, tail = a[..., : self.head], a[..., self.head:]
        if tail.shape[-1] % self.block:
            raise ValueError(f"BlockSoftmax: {tail.shape[-1]} tail entries are not a multiple of {self.block}")
        tail = F.softmax(tail.unflatten(-1, (-1, self.block)), dim=-1).flatten(-2)
        return torch.cat((head, tail), dim=-1)


def make_action_transform(spec: str) -> nn.Module:
    """The transform named by a config string.

    ``"identity"``: the critic sees the raw scores (upper level: Q(s, 6-vector), MODEL.md 9);
    ``"softmax"``: the critic sees softmax(scores), i.e. the bandwidth split lambda_b (lower level);
    ``"block_softmax:H:G"``: identity on the first H entries, softmax per block of G after (TBJN,
    ``"block_softmax:6:7"``).
    """
    if spec == "identity":
        return nn.Identity()
    if spec == "softmax":
        return nn.Softmax(dim=-1)
    if spec.startswith("block_softmax:"):
        try:
            _, head, block = spec.split(":")
            return BlockSoftmax(int(head), int(block))
        except ValueError as exc:
            raise ValueError(f"action_transform {spec!r}: expected 'block_softmax:H:G' ({exc})") from exc
    raise ValueError(f"action_transform {spec!r}: expected 'identity', 'softmax' or 'block_softmax:H:G'")
