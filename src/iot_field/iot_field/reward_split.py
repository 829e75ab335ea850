"""The per-slot bandwidth split that maximises the lower reward r_lo (eqs. 8, 12), not only the data.

Problem.  :func:`iot_field.bandwidth.optimal_split` maximises the data collected in one slot.  The
lower reward (eq. 12, MODEL.md 7) also charges every node that holds D_max after the slot's growth:

    r_lo(b) = c_f * sum_i c_i(b_i)  +  r_ls * #{i : (D_i - c_i(b_i)) + d_inc >= D_max},
    c_i(b)  = min(q_i(b), D_i) if q_i(b) >= xi else 0                               (eq. 8),

with c_f = collection_factor (1.5), r_ls = loss_penalty (-1), d_inc = growth_mb (0.2), D_max =
storage_mb (65), xi = threshold_mb (0.001) and q_i(b) the slot's data (eqs. 4, 5; :func:`slot_data_mb`).
Node i is *at risk* when D_i + d_inc >= D_max: it escapes the penalty only by delivering strictly more
than need_i = D_i + d_inc - D_max (and at least xi, or eq. 8 collects nothing).  Taking band from a
high-rate node to save a weak one costs data but can gain |r_ls| = 1, so the throughput-optimal split
is not reward-optimal near the cap.

Method.  For a set S of at-risk nodes to save:

1. Reservation.  r_i = the smallest band with q_i(r_i) >= t_i, t_i = max(need_i + 1e-9 Mb, xi), for
   i in S.  This is :func:`iot_field.bandwidth._caps` (Newton on ln q(e^x) = ln t in x = ln b, monotone
   and quadratic, then raised until the simulator's own arithmetic delivers t_i even for a band
   (1 - 1e-15) r_i); the result is checked once more with the field's arithmetic (eq. 8, growth, cap).
   A node that even the whole band B cannot save is never put in S; S is skipped if sum r_i > B.
2. The best split with b_i >= r_i (i in S), exactly.  The problem stays concave, so KKT holds with the
   same multiplier lambda for every node: b_i = max(r_i, b_i(lambda)) where b_i(lambda) is node i's
   unconstrained response.  It is found by pinning: solve :func:`optimal_split` over the nodes not
   pinned, with the band B minus the pinned reservations; pin every node of S that got less than its
   r_i; repeat until none does (at most |S| + 1 solves; solves are shared between sets S that pin the
   same nodes).  Pinning takes band away from the others, so lambda only rises and a node pinned once
   is pinned at the optimum too (as in the I = 0 water-filling of :mod:`.bandwidth`): the last solve
   is the constrained optimum, as exact as ``optimal_split`` itself.  (Running ``optimal_split`` on
   the left-over band with D_i reduced by q_i(r_i) would only approximate it: q_i(r + e) < q_i(r) +
   q_i(e), q being strictly concave.)
3. Evaluate r_lo of that split with the field's arithmetic (:func:`slot_reward`) and keep the best; S
   = {} is plain ``optimal_split`` and wins ties.

Sets tried: every subset of the savable at-risk nodes when there are at most 4 of them (at most 16,
so the maximum is the exact optimum of r_lo up to eq. 8's threshold, below); otherwise the prefixes of
those nodes ordered by the band r_i they need (a heuristic: cheapest nodes first).  With no node at
risk the result is one ``optimal_split`` call, returned unchanged.

Bound.  Eq. 8's threshold is left out of step 2 (as in ``optimal_split``): a node given a band with
0 < q_i < xi collects nothing, so for at most 4 savable at-risk nodes the returned split's r_lo is
within c_f * xi per node (0.0015 each) of the best r_lo over all splits.  Saved nodes are not
affected: they deliver t_i >= xi.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from hdrl_interfaces.config import LOWER_EXPERT_SAVES

from .bandwidth import _TINY, _caps, optimal_split, slot_data_mb
from .field import collected_mb

# A saved node delivers need_i plus this much (Mb): strictly below the cap after growth, robustly
# against the last rounding of the split; it costs ~1e-9 Mb / q' of band (a fraction of a Hz).
_NEED_MARGIN_MB = 1e-9
#: How a label chooses the nodes it saves (:func:`reward_aware_split`, ``save_decision``): the
#: choices of ``agent.lower_expert_save``, defined once with the config.
SAVE_DECISIONS = LOWER_EXPERT_SAVES
_ENUMERATE_MAX = 4  # up to this many savable at-risk nodes every subset is tried (2^4 = 16 sets)


def slot_reward(bandwidth_hz, signal_w, interference_w, remaining_mb, noise_psd_w_per_hz,
                noise_factor: float = 1.0, slot_s: float = 0.25, growth_mb: float = 0.2,
                storage_mb: float = 65.0, threshold_mb: float = 0.001, collection_factor: float = 1.5,
                loss_penalty: float = -1.0) -> float:
    """r_lo of one slot with this split, computed as :meth:`IoTFieldSim.apply_split` and
    ``hdrl_planner.rewards.lower_reward`` do: collection by eq. 8, growth d_inc, count of the nodes
    holding D_max after growth (eq. 12)."""
    d = np.asarray(remaining_mb, dtype=float).reshape(-1)
    b = np.asarray(bandwidth_hz, dtype=float).reshape(-1)
    s = np.asarray(signal_w, dtype=float).reshape(-1)
    q = slot_data_mb(b, s, interference_w, noise_psd_w_per_hz, noise_factor, slot_s)
    got = collected_mb(q, d, threshold_mb)
    grown = (d - got) + growth_mb  # the field's arithmetic, operation for operation
    at_cap = int(np.count_nonzero(np.minimum(grown, storage_mb) >= storage_mb))
    return collection_factor * float(got.sum()) + loss_penalty * at_cap


def reward_aware_split(signal_w, interference_w, remaining_mb, total_bandwidth_hz, noise_psd_w_per_hz,
                       noise_factor: float = 1.0, slot_s: float = 0.25, *, growth_mb: float = 0.2,
                       storage_mb: float = 65.0, collection_factor: float = 1.5, loss_penalty: float = -1.0,
                       threshold_mb: float = 0.001, save_margin_mb: float = 0.0,
                       save_decision: str = "slot") -> np.ndarray:
    """Bandwidth split in Hz (non-negative, sums to B) that maximises the slot's r_lo (eq. 12).

    Exactly ``optimal_split(...)`` when no node is at risk (D_i + growth_mb < storage_mb for all i).
    ``save_margin_mb`` > 0: a saved node delivers need_i + save_margin_mb (it ends that much below
    the cap), where 0 saves it by a hair.  The split is then no longer r_lo-optimal: a training label
    (``agent.lower_expert_margin_mb``) that leaves a learned split room for its errors.  A node the
    exact split holds at the cap must deliver d_inc in every slot.  A learned split that delivers a
    share (1 - e) of its label's need_i + m moves the node's distance to the cap, u = D_max - D_i,
    to u' = e u + (1 - e) m - e d_inc, which settles at u* = m - e d_inc / (1 - e): below zero for
    m = 0 (the node sits at D_max and pays -1 every slot), about m for a margin m >> e d_inc.

    ``save_decision``: ``"slot"`` (the default) chooses the nodes to save by this slot's r_lo.
    ``"steady"`` (a training label, ``agent.lower_expert_save``) chooses them as if each at-risk node
    held min(D_i, D_max - m), its level once saved, where keeping it below the cap costs d_inc per
    slot. It then reserves each chosen node's actual need, as "slot" does (where the band cannot hold
    every chosen node's actual need, the cheapest chosen nodes it can: until 2026-12-25 it then saved
    none, and on 20-node layouts most at-risk nodes sat at the cap), and keeps that choice even
    where this slot's r_lo is lower. Deciding by the slot, a node at D_max costs 0.1 Mb more to save
    than one 0.1 Mb below it (d_inc = 0.2, m = 0.1), and the label flips between giving it up at the
    cap and saving it just below; a learned split then falls between the two (generator layout
    558005)."""
    if save_decision not in SAVE_DECISIONS:
        raise ValueError(f"save_decision must be one of {SAVE_DECISIONS}, got {save_decision!r}")
    base = optimal_split(signal_w, interference_w, remaining_mb, total_bandwidth_hz, noise_psd_w_per_hz,
                         noise_factor, slot_s)  # also validates the inputs
    s = np.asarray(signal_w, dtype=float).reshape(-1)
    d = np.asarray(remaining_mb, dtype=float).reshape(-1)
    at_risk = np.flatnonzero(d + growth_mb >= storage_mb)
    if at_risk.size == 0 or not loss_penalty < 0.0:
        return base
    total = float(total_bandwidth_hz)
    interference = float(interference_w)
    n0 = float(noise_factor) * float(noise_psd_w_per_hz)
    kappa = slot_s / (1e6 * math.log(2.0))

    def reward(b: np.ndarray) -> float:
        return slot_reward(b, s, interference, d, noise_psd_w_per_hz, noise_factor, slot_s, growth_mb,
                           storage_mb, threshold_mb, collection_factor, loss_penalty)

    # step 1: the smallest band that saves each at-risk node
    need = d[at_risk] + growth_mb - storage_mb

    def reservations(margin_mb: float) -> tuple[np.ndarray, np.ndarray]:
        """The band that delivers need_i + margin_mb, and whether it fits in B and delivers that much
        (for margin 0: whether it saves the node)."""
        target = np.maximum(need + _NEED_MARGIN_MB + margin_mb, threshold_mb)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
            reserve = _caps(s[at_risk], target, interference, n0, kappa, total, noise_psd_w_per_hz, noise_factor,
                            slot_s)
        got = collected_mb(slot_data_mb(reserve, s[at_risk], interference, noise_psd_w_per_hz, noise_factor,
                                        slot_s), d[at_risk], threshold_mb)
        ok = ((d[at_risk] - got) + growth_mb < storage_mb) & (reserve <= total)
        return reserve, (ok & (got >= target)) if margin_mb > 0.0 else ok

    reserve, fits = reservations(0.0)
    if save_margin_mb > 0.0:  # the margin where the whole band can deliver it, else a save by a hair
        wide, wide_fits = reservations(save_margin_mb)
        reserve = np.where(wide_fits, wide, reserve)
    savable = fits & (s[at_risk] > _TINY)
    if not savable.any():
        return base
    order = np.argsort(reserve[savable], kind="stable")  # cheapest first
    nodes = at_risk[savable][order]
    band = reserve[savable][order]
    r_min = np.zeros(s.size)
    r_min[nodes] = band
    if save_decision == "steady":  # the set the slot decision saves from the steady levels
        steady_mb = d.copy()
        steady_mb[at_risk] = np.minimum(d[at_risk], storage_mb - save_margin_mb)
        decided = reward_aware_split(signal_w, interference_w, steady_mb, total_bandwidth_hz, noise_psd_w_per_hz,
                                     noise_factor, slot_s, growth_mb=growth_mb, storage_mb=storage_mb,
                                     collection_factor=collection_factor, loss_penalty=loss_penalty,
                                     threshold_mb=threshold_mb, save_margin_mb=save_margin_mb)
        got = collected_mb(slot_data_mb(decided, s, interference, noise_psd_w_per_hz, noise_factor, slot_s),
                           steady_mb, threshold_mb)
        kept = (steady_mb - got) + growth_mb < storage_mb
        chosen = tuple(k for k, i in enumerate(nodes) if kept[i])
        if not chosen:
            return base
        # that set; where the band cannot save all of it at the actual needs (more nodes at risk than
        # the band holds below the cap), its cheapest members that it can save
        sets = (chosen[:k] for k in range(len(chosen), 0, -1))
    elif nodes.size <= _ENUMERATE_MAX:
        sets = itertools.chain.from_iterable(itertools.combinations(range(nodes.size), k)
                                             for k in range(1, nodes.size + 1))
    else:
        sets = (tuple(range(k)) for k in range(1, nodes.size + 1))

    solved: dict[frozenset[int], np.ndarray] = {frozenset(): base}

    def solve_pinned(pinned: frozenset[int]) -> np.ndarray | None:
        """optimal_split over the nodes not pinned, the pinned ones holding their reservation."""
        if pinned not in solved:
            idx = np.fromiter(sorted(pinned), dtype=int)
            b = np.zeros(s.size)
            b[idx] = r_min[idx]
            left = total - float(b.sum())
            free = np.ones(s.size, dtype=bool)
            free[idx] = False
            if not free.any() or left < 0.0:
                solved[pinned] = None
            else:
                if left > 1e-12 * total:
                    b[free] = optimal_split(s[free], interference, d[free], left, noise_psd_w_per_hz,
                                            noise_factor, slot_s)
                solved[pinned] = b
        return solved[pinned]

    best, best_reward = base, reward(base)
    for chosen in sets:
        members = nodes[list(chosen)]
        if float(band[list(chosen)].sum()) > total:
            continue
        # step 2: pin the members of S that get less than their reservation, until none does
        pinned: frozenset[int] = frozenset()
        b = base
        for _ in range(members.size + 1):
            short = members[b[members] < r_min[members]]
            if short.size == 0:
                break
            pinned = pinned | frozenset(int(i) for i in short)
            b = solve_pinned(pinned)
            if b is None:
                break
        if b is None:
            continue
        if save_decision == "steady":  # the one set (its largest part saved), whatever its r_lo
            return b
        # step 3: the real r_lo
        r = reward(b)
        if r > best_reward:
            best, best_reward = b, r
    return best
