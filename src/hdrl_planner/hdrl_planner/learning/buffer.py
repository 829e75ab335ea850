"""Experience replay (section 3.3.1): a fixed-size ring of transitions, sampled uniformly.

Algorithm 1 keeps one buffer per level: the upper buffer holds
<s(delta_n), a_f(delta_n), r_up(delta_n), s(delta_n+1)> once per flight period, the lower buffer
<s(delta_n,m), a_b(delta_n,m), r_lo(delta_n,m), s(delta_n,m+1)> once per slot (Table 4: 30000 each).
States are stored as encoder features (see :mod:`.encoder`), never as raw maps.  We also store the
episode-end flag ``done`` so that the target of eq. (190) does not bootstrap past a landing/crash.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch

_FIELDS = ("obs", "action", "reward", "next_obs", "done")


class ReplayBuffer:
    """Preallocated float32 ring arrays; uniform sampling with the buffer's own seeded generator.

    ``add`` overwrites the oldest transition once ``capacity`` is reached.  ``sample`` returns a dict
    of CPU float32 tensors (``obs [B, obs_dim]``, ``action [B, action_dim]``, ``reward [B]``,
    ``next_obs [B, obs_dim]``, ``done [B]``) built with :func:`torch.from_numpy` on fresh gathered
    arrays, so the tensors never alias the ring.
    """

    def __init__(self, obs_dim: int, action_dim: int, capacity: int, seed: int = 0, expert_dim: int = 0) -> None:
        if obs_dim <= 0 or action_dim <= 0 or capacity <= 0:
            raise ValueError(f"ReplayBuffer: obs_dim, action_dim and capacity must be positive, "
                             f"got {obs_dim}, {action_dim}, {capacity}")
        self.obs_dim = int(obs_dim)
        self.action_dim = int(action_dim)
        self.capacity = int(capacity)
        self.obs = np.zeros((capacity, obs_dim), dtype=np.float32)
        self.action = np.zeros((capacity, action_dim), dtype=np.float32)
        self.reward = np.zeros(capacity, dtype=np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), dtype=np.float32)
        self.done = np.zeros(capacity, dtype=np.float32)
        # optional expert label per transition (a target distribution over the action's entries:
        # the oracle's option one-hot, or the reward-aware split), for the auxiliary imitation loss
        self.expert_dim = int(expert_dim)
        self.expert = np.zeros((capacity, max(expert_dim, 1)), dtype=np.float32) if expert_dim else None
        self.fields = _FIELDS + (("expert",) if expert_dim else ())
        self.pos = 0  # index the next transition is written to
        self.size = 0  # number of valid transitions, <= capacity
        self.rng = np.random.default_rng(seed)

    def __len__(self) -> int:
        return self.size

    def add(self, obs, action, reward: float, next_obs, done: bool | float, expert=None) -> None:
        """Store one transition (shapes ``[obs_dim]``, ``[action_dim]``, scalar, ``[obs_dim]``, scalar,
        and ``[expert_dim]`` when the buffer keeps expert labels)."""
        i = self.pos
        if self.expert is not None:
            if expert is None:
                raise ValueError("ReplayBuffer.add: this buffer keeps expert labels; pass expert=")
            self.expert[i] = expert
        self.obs[i] = obs  # numpy checks the shape (broadcast errors on a wrong length)
        self.action[i] = action
        self.reward[i] = reward
        self.next_obs[i] = next_obs
        self.done[i] = float(done)
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> dict[str, torch.Tensor]:
        """``batch_size`` transitions drawn uniformly with replacement (as SB3/CleanRL do)."""
        if self.size == 0:
            raise ValueError("ReplayBuffer.sample: the buffer is empty")
        idx = self.rng.integers(0, self.size, size=batch_size)
        return {name: torch.from_numpy(getattr(self, name)[idx]) for name in self.fields}

    # ---- checkpoints ---------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume sampling bit-identically.

        Arrays are returned as torch tensors (copies of the filled part) so that the dict loads with
        ``torch.load(..., weights_only=True)``; the generator state is plain ints and strings.
        """
        n = self.size
        out: dict[str, Any] = {name: torch.from_numpy(getattr(self, name)[:n].copy()) for name in self.fields}
        out.update(obs_dim=self.obs_dim, action_dim=self.action_dim, capacity=self.capacity,
                   pos=self.pos, size=self.size, rng_state=self.rng.bit_generator.state)
        return out

    def load_state_dict(self, state: dict[str, Any]) -> None:
        for key in ("obs_dim", "action_dim", "capacity"):
            if int(state[key]) != getattr(self, key):
                raise ValueError(f"ReplayBuffer.load_state_dict: {key} is {state[key]}, "
                                 f"this buffer has {getattr(self, key)}")
        n = int(state["size"])
        if ("expert" in state) != (self.expert is not None):
            raise ValueError("ReplayBuffer.load_state_dict: expert labels present in one buffer only")
        for name in self.fields:
            arr = getattr(self, name)
            arr[:] = 0.0
            arr[:n] = np.asarray(state[name], dtype=np.float32)
        self.size = n
        self.pos = int(state["pos"])
        self.rng.bit_generator.state = state["rng_state"]
