"""The convergence rule of the training curves: one home, read by the report, its summary,
scripts/make_results.py and scripts/make_learner_report.py.

A run converges at the first episode (1-based) after which the :data:`WINDOW`-episode moving
average of its training reward stays within :data:`TOLERANCE` of its final value, provided it has
stayed there for :func:`settled_episodes` episodes by the end of the run; otherwise it has not
converged (None).  The paper gives converged ranges but no rule.

The band is :data:`TOLERANCE` of a reward scale: the larger of the final value's magnitude and
``scale``.  The report passes the reward ceiling of the training scenario (:mod:`hdrl_planner.bounds`;
1082.1 on scenario 1), so every algorithm trained on one scenario is held to the same band
(about +-54 there): a band relative to the final value alone asks a run that ends at 372 to be
three times steadier than one that ends at 1075, and one that ends near zero (the default
preset's TDMA-DDPG, at 0-15 from its first own episodes) to stay within a fraction of a reward
unit.  Without ``scale`` (the dated scripts of docs/RESULTS.md and docs/LEARNER.md, whose runs
train on a new random layout every episode and so have no single ceiling) the band is relative to
the final value.
"""

from __future__ import annotations

import numpy as np

WINDOW = 100  # moving-average window (episodes)
TOLERANCE = 0.05  # the moving average stays within 5 % of its final value


def moving_average(x: np.ndarray, window: int = WINDOW) -> np.ndarray:
    """Trailing mean over up to ``window`` episodes (shorter at the start)."""
    x = np.asarray(x, dtype=float)
    c = np.cumsum(np.insert(x, 0, 0.0))
    n = np.arange(1, len(x) + 1)
    lo = np.maximum(0, n - window)
    return (c[n] - c[lo]) / (n - lo)


def convergence_episode(rewards: np.ndarray, window: int = WINDOW, tol: float = TOLERANCE,
                        scale: float = 0.0) -> int | None:
    """The first episode (1-based) after which the moving average stays within ``tol`` x max(|its
    final value|, ``scale``) of its final value; None (not converged) where it has not stayed there
    for :func:`settled_episodes` episodes by the end of the run: an average that last left the band
    in the final window is still moving, and the last episode it left it is not a convergence
    episode."""
    n = len(rewards)
    if n == 0:
        return None
    ma = moving_average(rewards, window)
    final = ma[-1]
    inside = np.abs(ma - final) <= tol * max(abs(final), float(scale), 1e-9)
    outside = np.nonzero(~inside)[0]
    first = int(outside[-1] + 2) if outside.size else 1
    return first if n - first + 1 >= settled_episodes(n, window) else None


def settled_episodes(n: int, window: int = WINDOW) -> int:
    """How many final episodes of an ``n``-episode run the average must stay in the band to count as
    converged: one window, or half the run where that is shorter (a ``quick`` run)."""
    return max(1, min(window, n // 2))
