"""The frozen observation encoder of section 3.1 (Fig. 5 "state processing"; MODEL.md 8).

Input: the UAV-centred map ``[5, 2Y-1, 2Y-1]`` (channels first: no-fly, communication obstacle,
take-off/landing, IoT remaining data, jammer; Y = 16 gives 31 x 31 with the UAV at pixel [15, 15])
and the battery fraction E / E_max.  Two branches, as in Theile et al. (2021), which the paper cites:

* global view: the whole centred map, padded by one pixel of "outside the map" (no-fly = 1,
  communication obstacle = 1, others 0) to 33 x 33 and average-pooled 3 x 3 / stride 3 -> 11 x 11,
  so the UAV sits in the middle of the centre pooling window [5, 5];
* local view: the centre crop 11 x 11 (pixels 10..20), the UAV at [5, 5], full resolution.

Each branch: Conv2d(5, 16, 3) -> ReLU -> Conv2d(16, 4, 3) (no padding): 11 -> 9 -> 7, i.e.
4 x 7 x 7 = 196 values per branch.  Features = [global 196 | local 196 | E / E_max 1] = 393 values
(``feature_dim``); the lower level appends the one-hot slot index m (M = 4) -> 397
(``lower_feature_dim()``).  Compare the paper's 1740 / 1744 (MODEL.md 8); this size is our choice.

The convolutions are never trained (paper: "Convolutional neural networks, which are not involved in
learning"): Kaiming-normal weights (fan-in, ReLU gain) drawn from ``seed``, zero biases, every
parameter has ``requires_grad = False``, and encoding runs under ``torch.inference_mode``.  The
learners only ever see the numpy features this class returns, so no optimiser can reach them.
Design notes (our choices, MODEL.md 8 leaves them open): PyTorch's default conv initialisation
shrinks the signal about threefold per layer, which left features of std ~0.02 on real scenario
maps and ~100 of 392 ReLU outputs constant over all 256 UAV cells; Kaiming-normal weights and a
linear last convolution give features of std ~0.4 with none constant.  ``channel_scale``
multiplies the five input layers (default all 1) should the sparse IoT/jammer layers need weight.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from ..observation import NUM_LAYERS, OUTSIDE_VALUE  # noqa: F401  (the layer table: observation.LAYERS)
from .utils import seeded, set_single_thread


def _branch(in_ch: int, channels: tuple[int, int]) -> nn.Sequential:
    """Conv2d(in, c1, 3) -> ReLU -> Conv2d(c1, c2, 3), Kaiming-normal weights, zero biases."""
    c1, c2 = channels
    net = nn.Sequential(nn.Conv2d(in_ch, c1, 3), nn.ReLU(), nn.Conv2d(c1, c2, 3))
    for m in net:
        if isinstance(m, nn.Conv2d):
            nn.init.kaiming_normal_(m.weight, nonlinearity="relu")
            nn.init.zeros_(m.bias)
    return net


class ObservationEncoder(nn.Module):
    """Frozen global/local CNN features of a centred observation map.

    Parameters: ``map_size`` = 2Y - 1 (odd), ``local_crop`` (odd) and ``global_pool`` (the pooling
    kernel = stride; the map is padded symmetrically with outside values up to a multiple of it),
    ``channels`` of the two convolutions per branch, ``seed`` of the frozen weights,
    ``channel_scale`` per input layer, ``single_thread``: call :func:`set_single_thread`.
    """

    def __init__(self, map_size: int = 31, seed: int = 0, local_crop: int = 11, global_pool: int = 3,
                 channels: tuple[int, int] = (16, 4),
                 channel_scale: tuple[float, ...] = (1.0,) * NUM_LAYERS,
                 single_thread: bool = True) -> None:
        super().__init__()
        if single_thread:  # tiny convolutions: extra threads only add synchronisation
            set_single_thread()
        if map_size % 2 == 0 or local_crop % 2 == 0 or not 5 <= local_crop <= map_size:
            raise ValueError(f"ObservationEncoder: map_size ({map_size}) and local_crop ({local_crop}) "
                             f"must be odd with 5 <= local_crop <= map_size")
        self.map_size = map_size
        self.centre = map_size // 2
        self.local_crop = local_crop
        self.global_pool = global_pool
        # Symmetric padding to the next odd multiple of the pool so the centre pixel is the centre
        # of the centre window: 31 -> 33 = 3 * 11 for the defaults.
        padded = -(-map_size // global_pool) * global_pool
        if (padded // global_pool) % 2 == 0:
            padded += global_pool
        self.pad = (padded - map_size) // 2
        if self.pad * 2 + map_size != padded:
            raise ValueError(f"ObservationEncoder: cannot pad {map_size} symmetrically to a multiple "
                             f"of global_pool = {global_pool}")
        self.global_size = padded // global_pool
        if self.global_size < 5:
            raise ValueError("ObservationEncoder: the pooled global view is smaller than 5 x 5")
        if len(channel_scale) != NUM_LAYERS:
            raise ValueError(f"ObservationEncoder: channel_scale needs {NUM_LAYERS} values")
        self.register_buffer("scale", torch.tensor(channel_scale, dtype=torch.float32).view(1, -1, 1, 1))
        # Pooling is linear, so pooling the outside-padded map = pooling the zero-padded map + the
        # pooled padding ring alone; precompute the latter once.
        ring = torch.tensor(OUTSIDE_VALUE).view(1, NUM_LAYERS, 1, 1).expand(1, NUM_LAYERS, padded, padded).clone()
        if self.pad:
            ring[:, :, self.pad:-self.pad, self.pad:-self.pad] = 0.0
        else:
            ring.zero_()
        self.register_buffer("outside_pooled", F.avg_pool2d(ring, global_pool))
        with seeded(seed):
            self.global_net = _branch(NUM_LAYERS, channels)
            self.local_net = _branch(NUM_LAYERS, channels)
        self.requires_grad_(False)
        self.eval()
        with torch.inference_mode():
            g, lo = self._branches(torch.zeros(1, NUM_LAYERS, map_size, map_size))
        self.global_dim = g.shape[1]
        self.local_dim = lo.shape[1]
        self.feature_dim = self.global_dim + self.local_dim + 1  # + battery E / E_max

    def lower_feature_dim(self, num_slots: int = 4) -> int:
        """Size of :meth:`encode_lower`'s output: ``feature_dim + num_slots`` (one-hot slot m)."""
        return self.feature_dim + num_slots

    # ---- torch side ------------------------------------------------------------------------------
    def _branches(self, maps: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """[N, 5, S, S] -> (global [N, global_dim], local [N, local_dim])."""
        p = self.pad
        # Global view: pad with each layer's outside value (no-fly = comm = 1), average-pool.
        padded = F.pad(maps, (p, p, p, p)) if p else maps
        pooled = (F.avg_pool2d(padded, self.global_pool) + self.outside_pooled) * self.scale
        h = self.local_crop // 2
        c = self.centre
        local = maps[:, :, c - h: c + h + 1, c - h: c + h + 1] * self.scale
        return self.global_net(pooled).flatten(1), self.local_net(local).flatten(1)

    def forward(self, maps: torch.Tensor, energy_frac: torch.Tensor) -> torch.Tensor:
        g, lo = self._branches(maps)
        return torch.cat((g, lo, energy_frac.reshape(-1, 1)), dim=1)

    # ---- numpy side ------------------------------------------------------------------------------
    def _maps_tensor(self, maps: np.ndarray) -> tuple[torch.Tensor, bool]:
        arr = np.asarray(maps, dtype=np.float32)
        single = arr.ndim == 3
        want = (NUM_LAYERS, self.map_size, self.map_size)
        if arr.shape[-3:] != want or arr.ndim not in (3, 4):
            raise ValueError(f"ObservationEncoder: maps shape {arr.shape}, expected {list(want)} "
                             f"or [N, {', '.join(map(str, want))}]")
        return torch.from_numpy(np.ascontiguousarray(arr.reshape((-1,) + want))), single

    def encode(self, maps: np.ndarray, energy_frac) -> np.ndarray:
        """float32 features ``[feature_dim]`` for one map ``[5, S, S]``, ``[N, feature_dim]`` for ``[N, 5, S, S]``.

        ``energy_frac`` is E / E_max: a scalar, or one value per map.
        """
        x, single = self._maps_tensor(maps)
        e = torch.as_tensor(np.asarray(energy_frac, dtype=np.float32)).reshape(-1)
        if e.numel() == 1 and x.shape[0] > 1:
            e = e.expand(x.shape[0])
        if e.numel() != x.shape[0]:
            raise ValueError(f"ObservationEncoder.encode: {e.numel()} energy values for {x.shape[0]} maps")
        with torch.inference_mode():
            out = self.forward(x, e).numpy()
        return out[0] if single else out

    def encode_lower(self, maps: np.ndarray, energy_frac, slot_index, num_slots: int = 4) -> np.ndarray:
        """:meth:`encode` followed by the one-hot slot index m in ``[0, num_slots)``: ``[feature_dim + num_slots]``."""
        feats = self.encode(maps, energy_frac)
        single = feats.ndim == 1
        feats2 = feats.reshape(-1, self.feature_dim)
        m = np.asarray(slot_index, dtype=np.int64).reshape(-1)
        if m.size == 1 and feats2.shape[0] > 1:
            m = np.repeat(m, feats2.shape[0])
        if m.size != feats2.shape[0] or np.any((m < 0) | (m >= num_slots)):
            raise ValueError(f"ObservationEncoder.encode_lower: slot index {slot_index} outside "
                             f"[0, {num_slots}) or wrong count")
        out = np.zeros((feats2.shape[0], self.feature_dim + num_slots), dtype=np.float32)
        out[:, : self.feature_dim] = feats2
        out[np.arange(m.size), self.feature_dim + m] = 1.0
        return out[0] if single else out
