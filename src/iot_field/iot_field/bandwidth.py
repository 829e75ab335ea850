"""The per-slot optimal bandwidth split (water-filling on the Lagrange multiplier).

Maximise  sum_i min(q_i(b_i), D_rem_i)  subject to  sum_i b_i = B,  b_i >= 0,
with q_i(b) = tau * b * log2(1 + s_i / (n0 * b + I)) in Mb (eqs. 4, 5, 8).  q_i is concave and
increasing in b, so min(q_i, D_i) is concave and the KKT conditions are sufficient: at the optimum
every node with 0 < b_i < cap_i has the same marginal gain q_i'(b_i) = lambda, where cap_i is the
bandwidth at which node i is emptied.  b_i(lambda) is found by bisection for many lambdas at once
and lambda by bracketing sum_i b_i(lambda) = B.  This split is also the upper bound of what any
lower-level policy can collect in the slot.
"""

from __future__ import annotations

import numpy as np

_LN2 = np.log(2.0)


def slot_data_mb(bandwidth_hz, signal_w, interference_w, noise_psd_w_per_hz, noise_factor=1.0, slot_s=0.25):
    """q_i(b_i) in Mb: the data node i could send in one slot with b_i Hz (eqs. 4, 5, 2225)."""
    b = np.asarray(bandwidth_hz, dtype=float)
    n0 = noise_factor * noise_psd_w_per_hz
    with np.errstate(divide="ignore", invalid="ignore"):
        q = b * np.log2(1.0 + signal_w / (n0 * b + interference_w)) * slot_s / 1e6
    return np.where(b > 0.0, q, 0.0)


def _marginal_mb_per_hz(b, s, interference_w, n0, slot_s):
    """dq/db, the marginal Mb per Hz."""
    den = n0 * b + interference_w
    x = s / den
    return slot_s / 1e6 * (np.log2(1.0 + x) - b * s * n0 / (den * (den + s)) / _LN2)


def _bisect_increasing(fn, lo, hi, target, iters):
    """Solve fn(b) = target for increasing fn, elementwise on broadcast arrays."""
    lo = np.broadcast_to(lo, target.shape).copy()
    hi = np.broadcast_to(hi, target.shape).copy()
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        above = fn(mid) >= target
        hi = np.where(above, mid, hi)
        lo = np.where(above, lo, mid)
    return 0.5 * (lo + hi)


def optimal_split(signal_w, interference_w, remaining_mb, total_bandwidth_hz, noise_psd_w_per_hz,
                  noise_factor: float = 1.0, slot_s: float = 0.25, iters: int = 48) -> np.ndarray:
    """Bandwidth split in Hz (sums to B exactly) that maximises the data collected in one slot."""
    s = np.asarray(signal_w, dtype=float)
    d = np.asarray(remaining_mb, dtype=float)
    total = float(total_bandwidth_hz)
    n0 = noise_factor * noise_psd_w_per_hz
    n = s.size
    b_floor = total * 1e-12  # marginal at 0 is infinite without interference: evaluate just above 0

    def q(b):
        return slot_data_mb(b, s, interference_w, noise_psd_w_per_hz, noise_factor, slot_s)

    # cap_i: smallest b with q_i(b) >= D_i (node emptied); B if even the whole band cannot empty it
    useful = (d > 0.0) & (s > 0.0)
    cap = np.where(q(np.full(n, total)) >= d, 0.0, total)
    need = useful & (cap == 0.0)
    if np.any(need):
        cap_solved = _bisect_increasing(lambda b: q(b), np.zeros(n), np.full(n, total), d, iters)
        cap = np.where(need, cap_solved, cap)
    cap = np.where(useful, cap, 0.0)

    if cap.sum() <= total:  # every node can be emptied: do so, spread the rest evenly
        return cap + (total - cap.sum()) / n

    def b_at(lams):  # [K] -> [K, n]
        lam = lams[:, None] * np.ones((1, n))
        marg0 = _marginal_mb_per_hz(np.full(n, b_floor), s, interference_w, n0, slot_s)
        margcap = _marginal_mb_per_hz(np.maximum(cap, b_floor), s, interference_w, n0, slot_s)
        # marginal is decreasing in b: solve -marg(b) = -lam
        b = _bisect_increasing(lambda bb: -_marginal_mb_per_hz(np.maximum(bb, b_floor), s, interference_w, n0,
                                                              slot_s),
                               np.zeros((1, n)), cap[None, :], -lam, iters)
        b = np.where(lam >= marg0[None, :], 0.0, b)
        b = np.where(lam <= margcap[None, :], cap[None, :], b)
        return np.where(useful[None, :], b, 0.0)

    marg_max = float(np.max(_marginal_mb_per_hz(np.full(n, b_floor), s, interference_w, n0, slot_s)[useful]))
    lo_log, hi_log = np.log(marg_max) - 40.0, np.log(marg_max) + 1e-9
    for _ in range(4):
        lams = np.exp(np.linspace(lo_log, hi_log, 33))
        sums = b_at(lams).sum(axis=1)  # decreasing in lambda
        k = int(np.searchsorted(-sums, -total))  # first index with sum <= total
        k = min(max(k, 1), lams.size - 1)
        lo_log, hi_log = np.log(lams[k - 1]), np.log(lams[k])
    b_lo, b_hi = b_at(np.exp(np.array([lo_log, hi_log])))  # sum(b_lo) >= B >= sum(b_hi)
    s_lo, s_hi = b_lo.sum(), b_hi.sum()
    t = 1.0 if s_lo == s_hi else (total - s_hi) / (s_lo - s_hi)
    b = b_hi + np.clip(t, 0.0, 1.0) * (b_lo - b_hi)
    return b * (total / b.sum())  # exact sum B (the correction is at rounding level)
