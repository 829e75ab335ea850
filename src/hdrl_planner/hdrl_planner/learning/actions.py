"""How callers turn an actor's output into what the simulator executes (one place for the rule).

* upper level (DDPG scores or SAC one-hot): the option is the argmax (section 3.3.2; MODEL.md 9);
* lower level: lambda_b = softmax(scores), a_b = B * lambda_b (section 3.3.2);
* TBJN: 6 flight scores, then M blocks of I bandwidth scores, one softmax per block.
"""

from __future__ import annotations

import numpy as np


def select_option(scores: np.ndarray) -> int:
    """o_f = argmax of the 6 option scores (ties: the first)."""
    scores = np.asarray(scores)
    if scores.ndim != 1 or not np.all(np.isfinite(scores)):
        raise ValueError(f"select_option: expected a finite 1-D score vector, got {scores!r}")
    return int(np.argmax(scores))


def bandwidth_ratios(scores: np.ndarray) -> np.ndarray:
    """lambda_b = softmax(scores) along the last axis, float64, each row summing to 1."""
    s = np.asarray(scores, dtype=np.float64)
    if not np.all(np.isfinite(s)):
        raise ValueError("bandwidth_ratios: non-finite scores")
    e = np.exp(s - s.max(axis=-1, keepdims=True))
    return e / e.sum(axis=-1, keepdims=True)


def split_joint_scores(scores: np.ndarray, num_options: int = 6, num_slots: int = 4,
                       num_nodes: int = 7) -> tuple[int, np.ndarray]:
    """TBJN: (option, lambda_b [num_slots, num_nodes]) from 6 + M * I joint scores."""
    s = np.asarray(scores)
    if s.shape != (num_options + num_slots * num_nodes,):
        raise ValueError(f"split_joint_scores: expected {num_options + num_slots * num_nodes} scores, "
                         f"got shape {s.shape}")
    return select_option(s[:num_options]), bandwidth_ratios(s[num_options:].reshape(num_slots, num_nodes))
