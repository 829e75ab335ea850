"""The per-slot optimal bandwidth split: exact water-filling on the Lagrange multiplier.

Problem.  Maximise  sum_i min(q_i(b_i), D_i)  subject to  sum_i b_i = B,  b_i >= 0,  with (eqs. 4, 5, 8)

    q_i(b) = tau * b * log2(1 + s_i / (n0 * b + I)) / 1e6   Mb,

s_i = P_i h_i (W), I = sum_j P_j G_j h_j >= 0 (W, common to all nodes), n0 = (1 + a) S_N (W/Hz).
(Eq. 8's threshold xi is not part of the objective; it costs at most xi per node and slot.)

Concavity.  With u = n0 b + I and w = u + s, f(b) = b ln(w / u) has
    f'(b)  = ln(1 + s/u) - n0 b s / (u w)                        (> 0, decreasing to 0)
    f''(b) = n0 (1/u - 1/w) (b n0 (1/u + 1/w) - 2)               (< 0),
because 1/u > 1/w and b n0 / u <= 1, b n0 / w < 1.  So every q_i is strictly concave and increasing on
b >= 0, for I = 0 and I > 0 alike (tests/iot_field/test_bandwidth.py also checks it numerically), and so is
min(q_i, D_i) up to its cap.  The problem is concave and the KKT conditions are sufficient:

    b_i = 0          if q_i'(0) <= lambda,
    b_i = cap_i      if q_i'(cap_i) >= lambda,      cap_i = the smallest b with q_i(b) >= D_i (B if none),
    q_i'(b_i) = lambda otherwise,

with sum b_i = B; if sum cap_i <= B every node is emptied (lambda = 0) and the spare band is spread
evenly over all nodes (any spread is optimal; a node without data or signal only ever gets spare band).

Solution.
* cap_i: Newton on ln q_i(e^x) = ln D_i in x = ln b.  The elasticity b q'/q is non-increasing, so this
  function is concave; started at the chord bound B D_i / q_i(B), Newton converges monotonically after
  its first step, quadratically.  The cap is then raised by 1e-14 (more if needed) until the
  simulator's own q (:func:`slot_data_mb`) empties the node.
* I = 0: q_i'(b) depends on b only through x_i = s_i / (n0 b_i), so all uncapped nodes share one x and
  b_i = s_i / (n0 x): the split is proportional to s_i, up to the caps (closed-form water-filling).
* I > 0: in v = log1p(n0 b / I) the marginal P(v) = q'(b) ln 2 / (tau 1e-6) is
      P = log1p(x) - beta x / (1 + x),   x = (s/I) e^-v,   beta = 1 - e^-v,
      dP/dv = -z (2 e^-v + beta z),      z = x / (1 + x),
  strictly decreasing and convex (d2P/dv2 = e^-v z (4 - 5z + 2z^2) + 2 z^2 (1 - z) > 0).  For a given
  lambda each interior node's v solves P(v) = lambda by Newton, started on the tangent of the convex
  inverse at the last point, hence left of the root: monotone, quadratic.  sum_i b_i(lambda) is
  continuous and decreasing, smooth between the breakpoints P_i(0) and P_i(cap_i); lambda is found by
  safeguarded Newton in a bracket (bisection over the breakpoints as fallback), the last residual is
  spread by the interior nodes' linear response.  v keeps full precision when I >> n0 B (jammed
  slots), where b = (I / n0) expm1(v); if even lambda cannot separate the nodes there (their
  marginals agree to double precision over the whole band), the split interpolates between the
  bracket's two ends.

Cost for 7 nodes: median 0.17 ms per call (I = 0, 98% of the greedy policy's slots) and 0.23 ms (I > 0)
on a shared 2-CPU Xeon (BENCHMARKS.md; the 48-step bisection before it took 9 ms), up to ~3 ms for the
hardest synthetic inputs; ``benchmarks/sim_throughput.py`` measures it.
This split is the upper bound of what any lower-level policy can collect in the slot.
"""

from __future__ import annotations

import math

import numpy as np

from .channel import rate_bps

_LN2 = math.log(2.0)
_EPS = np.finfo(float).eps
_TINY = 1e-200


def slot_data_mb(bandwidth_hz, signal_w, interference_w, noise_psd_w_per_hz, noise_factor=1.0, slot_s=0.25):
    """q_i(b_i) in Mb: the data node i could send in one slot with b_i Hz (eqs. 4, 5; 0 for b_i = 0).

    The simulator's own arithmetic (:func:`iot_field.channel.rate_bps` times the slot length), so a
    node that this says is emptied is emptied by :meth:`IoTFieldSim.apply_split` too."""
    return rate_bps(signal_w, bandwidth_hz, interference_w, noise_psd_w_per_hz, noise_factor) * slot_s / 1e6


def mean_link_w(channel) -> tuple[np.ndarray, np.ndarray]:
    """The mean channel's received signal s_i(c) = P_i h_i ``[cells, I]`` and jammer interference I(c)
    ``[cells]``, in W, at every UAV cell c (eqs. 1-3 without shadowing, the channel model's current
    jammer draw).  ``channel`` is a :class:`iot_field.channel.ChannelModel`."""
    from .channel import gain_from_loss_db

    p = channel.params
    signal = p.node_tx_power_w * gain_from_loss_db(channel.mean_loss_db[:, :channel.num_nodes])
    return signal, np.asarray(channel.mean_interference_w(), dtype=float)


def full_band_capacity_mb(signal_w, interference_w, params, slot_s: float) -> np.ndarray:
    """q_i(c): the Mb node i could deliver in one slot with the whole band B at UAV cell c, ``[cells, I]``
    (eqs. 4, 5), from the link of :func:`mean_link_w` (``signal_w`` ``[cells, I]``, ``interference_w``
    ``[cells]``): the mean channel's capacity map.  ``params``: the
    :class:`hdrl_interfaces.params.ChannelParams` (B, N0)."""
    signal = np.asarray(signal_w, dtype=float)
    return slot_data_mb(np.full_like(signal, params.bandwidth_hz), signal,
                        np.asarray(interference_w, dtype=float)[:, None], params.noise_psd_w_per_hz, 1.0, slot_s)


def band_to_send_hz(signal_w, interference_w, data_mb, total_bandwidth_hz, noise_psd_w_per_hz,
                    noise_factor: float = 1.0, slot_s: float = 0.25) -> np.ndarray:
    """Per node, the smallest band b_i (Hz) with q_i(b_i) >= data_mb_i in one slot (eqs. 4, 5): the cap
    of the optimal split, exact to the simulator's own arithmetic; inf where even the whole band
    B = ``total_bandwidth_hz`` sends less, 0 where there is nothing to send.  (q_i is increasing in
    b, see the module docstring, so the smallest such band is unique.)"""
    s = np.asarray(signal_w, dtype=float).reshape(-1)
    d = np.asarray(data_mb, dtype=float).reshape(-1)
    if d.shape != s.shape:
        raise ValueError(f"signal_w and data_mb differ in length ({s.size} and {d.size})")
    total = float(total_bandwidth_hz)
    interference = float(interference_w)
    n0 = float(noise_factor) * float(noise_psd_w_per_hz)
    kappa = slot_s / (1e6 * _LN2)
    band = np.zeros(s.size)
    some = d > 0.0
    if not some.any():
        return band
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        full = slot_data_mb(total, s[some], interference, noise_psd_w_per_hz, noise_factor, slot_s)
        caps = _caps(s[some], d[some], interference, n0, kappa, total, noise_psd_w_per_hz, noise_factor, slot_s)
    band[some] = np.where(full >= d[some], caps, np.inf)
    return band


def optimal_split(signal_w, interference_w, remaining_mb, total_bandwidth_hz, noise_psd_w_per_hz,
                  noise_factor: float = 1.0, slot_s: float = 0.25) -> np.ndarray:
    """Bandwidth split in Hz (non-negative, sums to B) that maximises the data collected in one slot."""
    s = np.asarray(signal_w, dtype=float).reshape(-1)
    d = np.asarray(remaining_mb, dtype=float).reshape(-1)
    total = float(total_bandwidth_hz)
    interference = float(interference_w)
    n0 = float(noise_factor) * float(noise_psd_w_per_hz)
    n = s.size
    if d.shape != s.shape:
        raise ValueError(f"signal_w and remaining_mb differ in length ({s.size} and {d.size})")
    if not (interference >= 0.0 and math.isfinite(interference) and n0 > 0.0 and total > 0.0
            and math.isfinite(total) and n > 0):
        raise ValueError(f"need I >= 0 finite, n0 > 0, B > 0 and at least one node; got I={interference_w}, "
                         f"n0={n0}, B={total_bandwidth_hz}, {n} nodes")
    kappa = slot_s / (1e6 * _LN2)  # q = kappa * b * ln(1 + s / (n0 b + I))

    # A node needs data and signal to use band.  (Below 1e-200 Mb or W nothing can be collected anyway:
    # such a node would need < 1e-190 Hz, where n0 b underflows; it is treated as empty.)
    useful = (d > _TINY) & (s > _TINY)
    b = np.zeros(n)
    if not useful.any():
        return b + total / n
    su, du = s[useful], d[useful]
    # masked-out entries (nodes at 0 or at their cap, extreme dynamic ranges) may divide by 0 or
    # overflow on the way; the results never use them
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        cap = _caps(su, du, interference, n0, kappa, total, noise_psd_w_per_hz, noise_factor, slot_s)
        cap_sum = float(cap.sum())
        if cap_sum <= total:  # every node can be emptied: do so, spread the rest evenly
            b[useful] = cap
            return b + (total - cap_sum) / n
        if interference <= 1e-250:  # I = 0 (so tiny an I: n0 b + I rounds to n0 b for any b > 1e-215 Hz)
            bu = _split_no_interference(su, cap, total)
        else:
            bu = _split_with_interference(su, cap, interference, n0, total)
    b[useful] = bu
    return b


# ---- caps ------------------------------------------------------------------------------------
def _q_exact(b, s, interference, n0, kappa):
    """q(b) with log1p (full precision at low SINR), for b > 0."""
    return kappa * b * np.log1p(s / (n0 * b + interference))


def _caps(s, d, interference, n0, kappa, total, noise_psd, noise_factor, slot_s):
    """cap_i: the smallest b with q_i(b) >= D_i, or B when even the whole band does not empty node i."""
    q_full = _q_exact(total, s, interference, n0, kappa)
    fit = q_full >= d
    cap = np.full(s.shape, total)
    if not fit.any():
        return cap
    sf, df = s[fit], d[fit]
    target = np.log(df / kappa)  # solve h(x) = x + ln(ln(1 + snr)) - ln(D / kappa) = 0, x = ln b
    x0 = np.log(total * df / q_full[fit])  # the chord bound: ln of an upper bound of the root
    x = x0
    for _ in range(60):
        bb = np.exp(x)
        den = n0 * bb + interference
        log_snr = np.log1p(sf / den)
        # dh/dx = b q'/q = 1 - (n0 b / den) * s / ((den + s) ln(1 + snr)), in (0, 1]
        elasticity = 1.0 - (n0 * bb) * sf / (den * (den + sf) * log_snr)
        step = (x + np.log(log_snr) - target) / elasticity
        x = np.maximum(x - step, x0 - 60.0)  # the root is far above x0 - 60; keeps exp() finite
        if np.max(np.abs(step)) <= 1e-8:  # quadratic convergence: the error left is ~1e-15
            break
    # Newton leaves the root good to rounding: add 1e-14 (and more if needed) so that the simulator's
    # own q empties the node, also after the final rescaling of the split
    bb = np.minimum(np.exp(x) * (1.0 + 1e-14), total)
    grow = 1e-14
    for _ in range(40):
        # both b and b (1 - 1e-15): the simulator's q is not monotone at the last bit (log2 of 1 + x),
        # so a band whose slightly smaller neighbour empties the node may itself fall an ulp short
        short = np.minimum(slot_data_mb(bb * (1.0 - 1e-15), sf, interference, noise_psd, noise_factor, slot_s),
                           slot_data_mb(bb, sf, interference, noise_psd, noise_factor, slot_s)) < df
        if not short.any():
            break
        bb = np.where(short, np.minimum(bb * (1.0 + grow), total), bb)
        grow *= 4.0
    cap[fit] = bb
    return cap


def _rescale_free(b, free, target):
    """Scale the entries ``free`` so that the split (>= 0) sums to ``target`` (caps stay exact); if
    the others alone reach the target (rounding), scale everything."""
    room = target - float(b[~free].sum())
    got = float(b[free].sum())
    if room > 0.0 and got > 0.0:
        return np.where(free, b * (room / got), b)
    return b * (target / float(b.sum()))


# ---- I = 0: closed form ------------------------------------------------------------------------
def _split_no_interference(s, cap, total):
    """Without interference every uncapped node has the same x = s_i / (n0 b_i), so b_i is proportional
    to s_i; node i is capped iff x <= s_i / (n0 cap_i).  Water-filling: give the band left, in
    proportion to s, to the nodes not capped yet, and cap those that get more than their cap.  Each
    pass's x is >= the optimum's, so a node capped in a pass is capped at the optimum: the capped set
    only grows, and the first pass that caps no new node is the solution (at most n passes)."""
    capped = np.zeros(s.size, dtype=bool)
    for _ in range(s.size):
        free_s = np.where(capped, 0.0, s)
        b = np.where(capped, cap, free_s * ((total - float(cap[capped].sum())) / float(free_s.sum())))
        over = (b >= cap) & ~capped
        if not over.any():
            break
        capped |= over
    return _rescale_free(b, ~capped, total)


# ---- I > 0: Newton in lambda and v = log1p(n0 b / I) ----------------------------------------------
def _marginal(v, y):
    """P(v) (marginal in nats per n0/I, up to a constant factor) and dP/dv, for v >= 0."""
    a = np.exp(-v)  # I / (n0 b + I)
    beta = -np.expm1(-v)  # n0 b / (n0 b + I) = 1 - a, exact also for v << 1
    x = y * a
    z = x / (1.0 + x)
    p = np.log1p(x) - beta * z
    dp = -z * (2.0 * a + beta * z)
    return p, dp


def _newton_candidate(lam, got, ds, total, lo, hi, previous):
    """The next lambda from the tangent of sum b at lam (value ``got``, slope -ds), or nan.

    Within a piece sum b(lambda) is convex and decreasing, but its shape depends on the regime: linear
    in lambda where I >> n0 B, ~exp(-lambda) where I << n0 B at high SINR, ~lambda^(-1/2) at low SINR.
    Newton's step is taken in the model (sum b, ln sum b or ln sum b against ln lambda) whose tangent
    best predicts the previous point; without one, the linear model from the right (it lands left of
    the root) and the exponential one from the left.  Candidates outside the bracket are skipped."""
    if not ds > 0.0 or not got > 0.0:
        return math.nan
    log_ratio = math.log(got / total)
    elasticity = lam * ds / got  # -d ln S / d ln lambda
    steps = {
        "lin": lam + (got - total) / ds,
        "exp": lam + log_ratio * got / ds,
        "pow": lam * math.exp(min(log_ratio / elasticity, 700.0)),
    }
    if previous is not None and previous[1] > 0.0:
        lam_p, got_p = previous
        predicted = {
            "lin": got - ds * (lam_p - lam),
            "exp": got * math.exp(max(min(-ds / got * (lam_p - lam), 700.0), -700.0)),
            "pow": got * math.exp(max(min(-elasticity * math.log(lam_p / lam), 700.0), -700.0)),
        }
        order = sorted(steps, key=lambda k: abs(math.log(predicted[k] / got_p)) if predicted[k] > 0.0
                       else math.inf)
    else:
        order = ["exp", "lin"] if got > total else ["lin", "exp"]
    for key in order:
        if lo < steps[key] < hi:
            return steps[key]
    return math.nan


def _split_with_interference(s, cap, interference, n0, total):
    """The KKT split for I > 0 (nodes that can use band only; sum cap > B)."""
    y = s / interference
    scale = interference / n0  # b = scale * expm1(v)
    v_cap = np.log1p(cap / scale)
    p0, dp0 = _marginal(np.zeros_like(y), y)
    p_cap, _ = _marginal(v_cap, y)

    # a point on each node's curve P(v): the tangent there predicts a start left of the root (convexity)
    v_ref, p_ref, dp_ref = np.zeros_like(y), p0, dp0

    def band_at(lam):
        """b(lambda) and -db_i/dlambda: every node with p_cap < lambda < p0 solves P(v) = lambda."""
        nonlocal v_ref, p_ref, dp_ref
        interior = (lam < p0) & (lam > p_cap)
        v = np.clip(v_ref + (lam - p_ref) / dp_ref, 0.0, v_cap)
        for _ in range(60):
            p, dp = _marginal(v, y)
            v_next = np.clip(v - (p - lam) / dp, 0.0, v_cap)  # moves right: v starts left of the root
            # quadratic convergence: after a step of 1e-7 the error is ~1e-14 (relative, and in b);
            # v itself is only defined to ~eps |P / P'| (it matters when I >> n0 B: P hardly changes)
            settled = np.abs(v_next - v) <= 1e-7 * np.minimum(v_next, 1.0) + 8.0 * _EPS * np.abs(p / dp)
            v = v_next
            if np.all(settled | ~interior):
                break
        v = np.where(interior, v, np.where(lam >= p0, 0.0, v_cap))
        p, dp = _marginal(v, y)
        v_ref, p_ref, dp_ref = v, p, dp  # a point on each curve, for the next start
        return scale * np.expm1(v), scale * np.exp(v) / -dp

    def newton_slope(lam, slope, resid):
        """-d(sum b)/dlambda on the side the root is: a node exactly at a breakpoint counts if it moves
        that way (leaves its cap going up, gets band going down)."""
        moving = (lam < p0) & (lam > p_cap)
        moving |= (lam == p_cap) if resid > 0.0 else (lam == p0)
        return float(slope[moving].sum()), moving

    # sum b(lambda) is continuous and decreasing; the active set changes only at the breakpoints
    # p0 (a node starts to get band) and p_cap (a node leaves its cap).  Safeguarded Newton: keep a
    # bracket, and split it (at a breakpoint if one is inside) when Newton leaves it or stalls.
    breaks = np.unique(np.concatenate((p0, p_cap)))
    lo, hi = float(breaks[0]), float(breaks[-1])
    b_lo, b_hi = cap, np.zeros_like(cap)  # b(lo): every node capped, sum > B; b(hi): no band, sum < B
    # start: the best node's linear response at b = 0 (exact when I >> n0 B)
    lam = hi - total / (scale / -float(dp0[int(np.argmax(p0))]))
    newton, bisect, last_resid, previous = False, False, math.inf, None
    b, lam_b, resolved = b_hi, hi, False
    for _ in range(200):
        if bisect or not lo < lam < hi:
            inside = breaks[(breaks > lo) & (breaks < hi)]
            if inside.size == 0 and not np.any((p_cap <= lo) & (p0 >= hi)):
                break  # sum b is constant inside: the root is at lo or hi (a node whose marginal does
                # not change over its whole range, to double precision: I >> n0 B)
            lam = float(inside[inside.size // 2]) if inside.size else math.sqrt(lo * hi)
            newton = False
            if not lo < lam < hi:  # the bracket is down to adjacent doubles
                break
        b, slope = band_at(lam)
        lam_b = lam  # the lambda that b belongs to
        got = float(b.sum())
        resid = got - total
        if abs(resid) <= 1e-10 * total:  # the final linear correction leaves ~(1e-10)^2 relative
            resolved = True
            break
        if resid > 0.0:
            lo, b_lo = lam, b
        else:
            hi, b_hi = lam, b
        if hi - lo <= 16.0 * _EPS * hi:  # lambda is resolved to rounding (I >> n0 B: b is not, there)
            break
        bisect = newton and abs(resid) > 0.25 * last_resid  # a Newton step that did not cut it by 4
        last_resid = abs(resid)
        ds, _ = newton_slope(lam_b, slope, resid)
        lam, newton = _newton_candidate(lam_b, got, ds, total, lo, hi, previous), True
        previous = (lam_b, got)
        if abs(lam - lam_b) <= 4.0 * _EPS * lam_b:
            # the step is below rounding (a node whose marginal hardly changes takes it all): try the
            # adjacent double; if the root lies in between, the bracket collapses and we interpolate
            lam = math.nextafter(lam_b, math.inf if resid > 0.0 else -math.inf)
            newton = False
    if resolved:
        # spread the last residual by the moving nodes' linear response
        resid = float(b.sum()) - total
        ds, moving = newton_slope(lam_b, slope, resid)
        if ds > 0.0:
            b = np.clip(b - np.where(moving, slope, 0.0) * (resid / ds), 0.0, cap)
    else:
        # lambda cannot be resolved further: interpolate between the bracket's ends (each b_i is
        # monotone in lambda, so this stays within [0, cap]); what lies in between is equivalent to
        # rounding, as the marginals there agree to the last digits
        got_lo, got_hi = float(b_lo.sum()), float(b_hi.sum())
        w = (total - got_hi) / (got_lo - got_hi)
        b = b_hi + min(max(w, 0.0), 1.0) * (b_lo - b_hi)
    # a capped node's band went through v = log1p(cap / scale) and back (scale * expm1(v)), which
    # can land an ulp below its cap, short of emptying it: give it the cap itself
    b = np.where(b >= cap * (1.0 - 1e-12), cap, b)
    free = (b > 0.0) & (b < cap)
    if not free.any():  # the rounding goes to a node the whole band cannot empty, so the caps stay exact
        free = (b > 0.0) & (cap >= total)
    if not free.any():
        free = np.ones(b.size, dtype=bool)
    return _rescale_free(b, free, total)
