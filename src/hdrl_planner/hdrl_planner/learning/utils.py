"""Small helpers shared by the learners: threads, seeded construction, optimisers."""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterable, Iterator

import torch

_FUSED_ADAM_OK: bool | None = None


def set_single_thread() -> None:
    """One intra-op and one inter-op thread.

    The networks here are tiny (hidden 128, batch 128); on such sizes extra threads cost more in
    synchronisation than they gain, and one thread per process makes runs reproducible and lets
    several seeds run side by side.  Called by the learners' constructors by default.
    """
    if torch.get_num_threads() != 1:
        torch.set_num_threads(1)
    # set_num_interop_threads may only be called once, before any inter-op work started.
    with contextlib.suppress(RuntimeError):
        if torch.get_num_interop_threads() != 1:
            torch.set_num_interop_threads(1)


@contextlib.contextmanager
def seeded(seed: int) -> Iterator[None]:
    """Run a block with torch's global CPU generator seeded, then restore it.

    ``nn.Linear``/``nn.Conv2d`` initialise from the global generator; building networks inside this
    block makes their initial weights a function of ``seed`` only, without disturbing the caller's
    random state.
    """
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        yield


def _fused_adam_available() -> bool:
    """Whether ``torch.optim.Adam(fused=True)`` works on CPU in this torch (checked once)."""
    global _FUSED_ADAM_OK
    if _FUSED_ADAM_OK is None:
        try:
            p = torch.nn.Parameter(torch.zeros(2))
            opt = torch.optim.Adam([p], lr=1e-3, fused=True)
            p.grad = torch.ones(2)
            opt.step()
            _FUSED_ADAM_OK = True
        except (RuntimeError, TypeError, ValueError) as exc:  # pragma: no cover - torch dependent
            warnings.warn(f"fused Adam unavailable on CPU ({exc}); using foreach Adam", stacklevel=2)
            _FUSED_ADAM_OK = False
    return _FUSED_ADAM_OK


def make_adam(params: Iterable[torch.nn.Parameter], lr: float) -> torch.optim.Adam:
    """Adam with the fastest CPU implementation available.

    torch 2.13 (CPU build) supports ``fused=True`` on CPU (verified at import-time use: one fused
    step on a CPU parameter succeeds), so that is what the learners use; if a torch build refuses it
    we fall back to the multi-tensor ``foreach=True`` path.  Both compute the same update rule.
    """
    params = list(params)
    if _fused_adam_available():
        return torch.optim.Adam(params, lr=lr, fused=True)
    return torch.optim.Adam(params, lr=lr, foreach=True)  # pragma: no cover - torch dependent


def as_float_tensor(x, device: torch.device) -> torch.Tensor:
    """A float32 tensor view of a numpy array (no copy when already float32 and contiguous)."""
    if isinstance(x, torch.Tensor):
        return x.to(device=device, dtype=torch.float32)
    t = torch.as_tensor(x, dtype=torch.float32)
    return t.to(device) if t.device != device else t
