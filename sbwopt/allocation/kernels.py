"""Compiled loops of the batched fast path: one pass over motors × samples.

:meth:`sbwopt.allocation.batched._Motors.step` solves, for each motor of a
chunk at its multiplier μ, every sample's Lagrangian with the motor unbounded
and then re-solves the (motor, sample) pairs whose torque left its bounds.  As
numpy, the first part is some 35 array operations per motor and sample, each
reading and writing memory; here the whole pass is one loop that keeps a
sample's numbers in registers and writes only what the search keeps (the
minimisers, the brake current, the residual's rate and the piece model's
entries) and the per-motor sums (PI, its slope, the piece model).  The
least-error split, the metric rows' sums and the piece models' roots are loops
of their own.

The loops compute the same floating-point operations in the same order as the
numpy code they stand for (the tests check the pass's arrays and the
least-error split for equality); the sums over samples are taken in order
rather than pairwise, which changes the PI, its slope and the metrics by a few
units in the last place, and each motor's Newton steps on its piece model stop
where its own settle.

The kernels are compiled by numba on first use and cached next to this file
(or in numba's cache folder where that is not writable), so a process pays the
compilation once per machine (about 6.5 s) and a load of about 0.35 s after
that.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["chunk_pass", "search_motors", "least_error_split", "metric_sums", "piece_roots"]


def _cache_works() -> bool:
    """Whether numba finds a writable place for its cache (next to this file or in the
    user's cache folder); where it finds none, the loops are compiled per process."""
    try:
        nb.njit(cache=True)(lambda: 0)
    except RuntimeError:  # numba: "cannot cache function ...: no locator available"
        return False
    return True


#: numpy's floating-point semantics (inf and NaN, no ZeroDivisionError), no fast-math
_jit = nb.njit(cache=_cache_works(), nogil=True, error_model="numpy")


@nb.njit(inline="always")
def _max(a, b):
    """``np.maximum`` of two floats (NaN wins, the first of two equal values)."""
    return a if (a >= b or a != a) else b


@nb.njit(inline="always")
def _min(a, b):
    """``np.minimum`` of two floats (NaN wins, the first of two equal values)."""
    return a if (a <= b or a != a) else b


@nb.njit(inline="always")
def _searchsorted(a, x, right):
    """``np.searchsorted(a, x, side="right" if right else "left")``: how many entries of
    sorted ``a`` are <= x (``right``) or < x."""
    lo, hi = 0, a.size
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < x or (right and a[mid] == x):
            lo = mid + 1
        else:
            hi = mid
    return lo


@nb.njit(inline="always")
def _searchsorted_clipped(a, x):
    """``clip(searchsorted(a, x, side="left"), 0, a.size - 1)``."""
    return min(max(_searchsorted(a, x, False), 0), a.size - 1)


@nb.njit(inline="never", error_model="numpy", nogil=True)
def _regimes_pair(e, s, lo, hi, wa, q, wr, full, i, h_lo, h_hi, one, j_one):
    """The minimiser (m, τ) of one (motor, sample) pair with the motor's bounds as three
    regimes, as :func:`sbwopt.allocation.separable.regime_candidates` and
    ``_Motors._regimes`` take it: per regime (at the lower bound, inside, at the
    upper bound) and segment the clipped stationary point, the first least value
    in that order.  Segments ``h_lo`` to ``h_hi`` of ``full`` (a, σ, start, end,
    valid, wr·σ², wr·σ·a per sample and segment), or with ``j_one`` >= 0 the one
    candidate segment ``one[:, j_one]`` (start, end, a, σ, wr·σ², wr·σ·a).
    """
    kappa = q / (wa + q)
    beta = wa * kappa
    r_lo = lo / kappa
    r_hi = hi / kappa
    inf_s = np.inf if s > 0 else -np.inf
    best_f = np.inf
    best_m = 0.0
    best_t = 0.0
    for regime in range(3):
        if regime == 0:
            x1, x2 = s * (e - r_lo), inf_s
        elif regime == 1:
            x1, x2 = s * (e - r_lo), s * (e - r_hi)
        else:
            x1, x2 = s * (e - r_hi), -inf_s
        reg_f = np.inf
        reg_m = 0.0
        reg_t = 0.0
        first = True
        for h in range(h_lo, h_hi):
            if j_one >= 0:
                seg_lo, seg_hi = one[0, j_one], one[1, j_one]
                a, sig = one[2, j_one], one[3, j_one]
                wrss, wrsa = one[4, j_one], one[5, j_one]
                valid0 = True
            else:
                a, sig = full[0, i, h], full[1, i, h]
                seg_lo, seg_hi = full[2, i, h], full[3, i, h]
                valid0 = full[4, i, h] != 0.0
                wrss, wrsa = full[5, i, h], full[6, i, h]
            lo_r = _max(seg_lo, _min(x1, x2))
            hi_r = _min(seg_hi, _max(x1, x2))
            valid = valid0 and lo_r <= hi_r
            if regime == 1:
                den = wrss + beta
                m_star = (beta * s * e - wrsa) / den if den > 0 else lo_r
            else:
                bnd = lo if regime == 0 else hi
                den = wrss + q
                m_star = (q * s * (e - bnd) - wrsa) / den if den > 0 else lo_r
            m_c = _min(_max(m_star, lo_r), hi_r)
            r = e - s * m_c
            if regime == 1:
                t_c = _min(_max(kappa * r, lo), hi)
            else:
                t_c = lo if regime == 0 else hi
            cur = a + sig * m_c
            if valid:
                res = r - t_c
                f = wr * cur * cur + wa * t_c * t_c + q * (res * res)
            else:
                f = np.inf
            # np.argmin over the regime's segments: the first least value
            if first or f < reg_f:
                reg_f, reg_m, reg_t = f, m_c, t_c
                first = False
        if reg_f < best_f:
            best_f, best_m, best_t = reg_f, reg_m, reg_t
    return best_m, best_t


@nb.njit(inline="never", error_model="numpy", nogil=True)
def _bounded_pair(
    k, i, ke, qk, kap, lo_k, hi_k, wa, e_p, r_off, s_p, m_lo, i_off, one, wr, key0, ws,
    n_off, n_one, full, brake, w_p,
):  # fmt: skip
    """A (motor ``k``, sample ``i``) pair whose unbounded motor torque left its bounds,
    solved again as ``_Motors._bounded_pairs`` solves it: at the brake's drag or on its
    one candidate segment where 0 is within the motor's bounds, else on every segment
    with the bounds as three regimes.  Returns the brake magnitude, motor torque,
    residual, brake current, −(dρ/dq)/ρ and the piece model's key and constant."""
    a1 = n_off + n_one
    zero_in = lo_k <= 0.0 and hi_k >= 0.0 and (n_one > 0 or n_off > 0)
    if zero_in and i < n_off:  # the brake stays at its drag
        mm = m_lo[i]
        rr = r_off[ke, i]
        tt = _min(_max(kap * rr, lo_k), hi_k)
        cur = i_off[i]
        dd = 0.0
        kk = key0[i] + 2 * ws
        cc = rr - tt
    else:
        w_a = wa[k, i]
        e_i = e_p[ke, i]
        # its one candidate segment, or every segment
        j_one = i - n_off if zero_in and i < a1 else -1
        h_hi = 1 if j_one >= 0 else full.shape[2]
        mm, tt = _regimes_pair(
            e_i, s_p[i], lo_k, hi_k, w_a, qk, wr[i], full, i, 0, h_hi, one, j_one
        )
        rr = e_i - s_p[i] * mm
        has_brake, knots, seg_hi, seg_a, seg_sigma, rss = brake
        motor_free = tt > lo_k and tt < hi_k and tt != 0.0
        if has_brake:
            at = _searchsorted_clipped(knots, mm)
            brake_free = knots[at] != mm and mm != m_lo[i]
            sg = _searchsorted_clipped(seg_hi, mm)
            ab = w_p[i] * rss[sg]
            cur = _max(seg_a[sg] + seg_sigma[sg] * mm, 0.0)
        else:
            brake_free = False
            sg = 0
            ab = 0.0
            cur = 0.0
        # residual_rate: −(dρ/dq)/ρ of the pair's regime
        wq = w_a + qk
        ratio = w_a / wq if wq > 0 else 0.0
        b_r = ratio * qk
        if motor_free:
            dd = 1.0 / wq + ratio * ratio / (ab + b_r) if brake_free else 1.0 / wq
        else:
            dd = 1.0 / (ab + qk) if brake_free else 0.0
        cat = (0 if motor_free else 2) + (1 if brake_free else 0)
        kk = key0[i] + cat * ws + (sg if brake_free else 0)
        beta_p = w_a * qk / (w_a + qk)
        base = rr if motor_free else rr - tt
        cc = base * (ab + (beta_p if motor_free else qk) if brake_free else 1.0)
    return mm, tt, rr, cur, dd, kk, cc


@nb.njit(error_model="numpy", nogil=True)
def _pass_motor(k, ke, row, qk, wa, t_lo, t_hi, grp, ws, model, n_off, n_one, out):
    """One motor's pass (:func:`chunk_pass`): motor row ``k`` of ``wa``, ``t_lo``,
    ``t_hi``, demand row ``ke``, written to row ``row`` of the outputs ``out`` (m, r,
    ib, d, t, key, c, sums); returns Σ (r − t)², Σ (r − t)²·d and how many pairs
    were solved again."""
    e_p, se_p, r_off, s_p, m_lo, i_off, one, one_seg, multi, multi_seg, wr, key0 = grp[:12]
    full, brake, w_p = grp[12:]
    m, r, ib, d, t, key, c, sums = out
    n = wa.shape[1]
    a1 = n_off + n_one
    width = multi.shape[2]
    bad = 0
    acc_pi = 0.0
    acc_sl = 0.0
    for i in range(n):
        w_a = wa[k, i]
        inv = 1.0 / (w_a + qk)
        kap = qk * inv
        if i < n_off:  # the brake at its drag
            mm = m_lo[i]
            rr = r_off[ke, i]
            cur = i_off[i]
            dd = inv
            kk = key0[i]
            cc = rr
        else:
            ratio = w_a * inv
            beta = w_a * kap
            if i < a1:  # one candidate segment
                j = i - n_off
                lo = one[0, j]
                hi = one[1, j]
                den = one[4, j] + beta
                mm = beta * se_p[ke, i]
                mm -= one[5, j]
                mm /= den
                free = mm > lo and mm < hi
                mm = _min(_max(mm, lo), hi)
                cur = one[2, j] + one[3, j] * mm
                seg = one_seg[j]
            else:  # the first least value over the candidates
                j = i - a1
                best = np.inf
                mm = 0.0
                cur = 0.0
                den = 1.0
                col = 0
                for h in range(width):
                    den_h = multi[4, j, h] + beta
                    m_h = beta * se_p[ke, i] - multi[5, j, h]
                    m_h /= den_h
                    m_h = _min(_max(m_h, multi[0, j, h]), multi[1, j, h])
                    r_h = e_p[ke, i] - s_p[i] * m_h
                    cur_h = multi[2, j, h] + multi[3, j, h] * m_h
                    f = wr[i] * cur_h * cur_h
                    f += (beta * r_h) * r_h
                    f += multi[6, j, h]
                    if h == 0 or f < best:
                        best = f
                        mm = m_h
                        cur = cur_h
                        den = den_h
                        col = h
                free = mm > multi[0, j, col] and mm < multi[1, j, col]
                seg = multi_seg[j, col]
            rr = e_p[ke, i] - s_p[i] * mm
            x = ratio * ratio
            x /= den
            dd = inv + x if free else inv + 0.0
            kk = key0[i] + ws + seg if free else key0[i]
            cc = rr * den if free else rr
        tt = kap * rr
        cur = _max(cur, 0.0)
        lo_k, hi_k = t_lo[k, i], t_hi[k, i]
        if tt < lo_k or tt > hi_k:  # the motor's bounds as three regimes
            bad += 1
            mm, tt, rr, cur, dd, kk, cc = _bounded_pair(
                k, i, ke, qk, kap, lo_k, hi_k, wa, e_p, r_off, s_p, m_lo, i_off, one,
                wr, key0, ws, n_off, n_one, full, brake, w_p,
            )  # fmt: skip
        m[row, i] = mm
        r[row, i] = rr
        ib[row, i] = cur
        d[row, i] = dd
        t[row, i] = tt
        res = rr - tt
        res *= res
        acc_pi += res
        acc_sl += res * dd
        if model:
            key[row, i] = kk
            c[row, i] = cc
            sums[row, kk] += cc * cc
    return acc_pi, acc_sl, bad


@_jit
def chunk_pass(q, wa, t_lo, t_hi, grp, ws, model, n_off, n_one, out, pi_sum, slope_sum):
    """One pass of the search, in place: every (motor, sample) pair solved with the
    motor unbounded, and the pairs whose motor torque then leaves its bounds
    solved again with its bounds as three regimes (``_Motors._bounded_pairs``).

    Parameters (samples in the search's order; ``k`` motors of the chunk)
    ----------
    q : (k,) μ/n per motor.
    grp : the group's arrays (e_p, se_p, r_off, s_p, m_lo, i_off, one, one_seg, multi,
        multi_seg, wr, key0, full, brake, w_p), described below; ``out`` the
        outputs (m, r, ib, d, t, key, c, sums).
    wa : (k, n) w·α per motor and sample.
    e_p, se_p : (k or 1, n) the demand e and s·e; ``r_off`` (k or 1, n_off) e − s·m_lo
        at the drag.
    s_p, m_lo : (n,) the brake's sign and drag; ``i_off`` (n_off,) its current at the drag.
    one : (6, n_one) the one candidate segment's start, end, a, σ, wr·σ², wr·σ·a;
        ``one_seg`` (n_one,) its index.
    multi : (7, n_multi, width) start, end, a, σ, wr·σ², wr·σ·a and 0 or inf (a
        column a sample does not use) of the candidates; ``multi_seg`` their indices.
    wr : (n,) w·R_b.
    key0 : (n,) the piece model's key with the motor free and the brake at a knot;
        ``ws`` the keys per kind; ``model`` whether to fill ``key``, ``c``, ``sums``.
    n_off, n_one : the samples at the drag and with one candidate.
    t_lo, t_hi : (k, n) the motor's bounds.
    m, r, ib, d, t, key, c : (k, n) outputs: brake magnitude, residual e − s·m, brake
        current, −(dρ/dq)/ρ, motor torque κ·r, the piece model's key and constant.
    full : (7, n, segments) every segment's a, σ, start, end, validity (1 or 0),
        wr·σ², wr·σ·a per sample (the pairs that take every segment).
    brake : the brake's map and knots: (has_brake, knots, seg_hi, seg_a, seg_sigma,
        rss), rss = R_b·σ² per segment; ``w_p`` (n,) the energy weights.
    pi_sum, slope_sum : (k,) outputs: Σ (r − t)² and Σ (r − t)²·d.
    sums : (k, 4·ws) output: Σ c² per key (``model`` only).

    Returns how many pairs were solved again.
    """
    nk = wa.shape[0]
    per = grp[0].shape[0] > 1
    bad = 0
    for k in range(nk):
        acc_pi, acc_sl, b = _pass_motor(
            k, k if per else 0, k, q[k], wa, t_lo, t_hi, grp, ws, model, n_off, n_one, out
        )
        pi_sum[k] = acc_pi
        slope_sum[k] = acc_sl
        bad += b
    return bad


@_jit
def least_error_split(
    e, t_lo, t_hi, alpha, s, m_lo, m_hi, r_brake, seg_a, seg_sigma, seg_lo, seg_hi,
    every, m_out, t_out,
):  # fmt: skip
    """The least-error allocation of motors × samples, in place: per pair the demand
    clipped to what brake and motor can add, split for least energy.

    ``e`` (k or 1, n) the demand; ``t_lo``, ``t_hi``, ``alpha`` (k, n) the motor's
    bounds and cost coefficient; ``s``, ``m_lo`` (n,) the brake's sign and least
    magnitude, ``m_hi`` its largest, ``r_brake`` its coil resistance; ``seg_*`` its
    map's segments (current a + σ·m on [start, end]).  With ``every`` each segment
    is tried; otherwise only those from the one that holds the least magnitude
    the motor's bounds allow to the last that starts at or below max(that,
    m_lo, s·T) (a rising map: the split's energy cannot fall above it), as
    :func:`sbwopt.allocation.separable.least_error_rows` takes them.  The first
    least value is kept, as ``np.argmin`` takes it.
    """
    nk, n = t_lo.shape
    per = e.shape[0] > 1
    n_seg = seg_lo.size
    for k in range(nk):
        ke = k if per else 0
        for i in range(n):
            si = s[i]
            lo, hi = t_lo[k, i], t_hi[k, i]
            if si > 0:
                b_lo, b_hi = m_lo[i], m_hi
            else:
                b_lo, b_hi = -m_hi, -m_lo[i]
            tot = _min(_max(e[ke, i], b_lo + lo), b_hi + hi)
            al = alpha[k, i]
            x1 = si * (tot - hi)
            x2 = si * (tot - lo)
            if every:
                first, last = 0, n_seg - 1
            else:
                low = _max(_min(x1, x2), m_lo[i])
                top = _max(low, _max(m_lo[i], si * tot))
                first = min(max(_searchsorted(seg_hi, low, False), 0), n_seg - 1)
                last = min(max(_searchsorted(seg_lo, top, True) - 1, 0), n_seg - 1)
                last = max(last, first)
            best = np.inf
            bm = 0.0
            bt = 0.0
            for h in range(first, last + 1):
                sl = _max(seg_lo[h], m_lo[i])
                sh = _min(seg_hi[h], m_hi)
                lo_i = _max(sl, _min(x1, x2))
                hi_i = _min(sh, _max(x1, x2))
                valid = lo_i <= hi_i + 1e-12
                hi_i = _max(hi_i, lo_i)
                sig, a = seg_sigma[h], seg_a[h]
                den = r_brake * sig * sig + al
                if den > 0:
                    m_star = (al * si * tot - r_brake * sig * a) / den
                else:
                    m_star = lo_i
                m_c = _min(_max(m_star, lo_i), hi_i)
                t_c = _min(_max(tot - si * m_c, lo), hi)
                cur = a + sig * m_c
                f = r_brake * cur * cur + al * t_c * t_c if valid else np.inf
                if h == first or f < best:
                    best, bm, bt = f, m_c, t_c
            m_out[k, i] = bm
            t_out[k, i] = bt


#: the columns of :func:`metric_sums`
METRIC_SUMS = (
    "sq_err", "peak_sbw", "peak_spring", "peak_brake", "peak_em", "peak_motor",
    "peak_brake_current", "sq_motor", "sq_em", "motor_copper_j", "motor_supply_j",
    "brake_sq_current_a2s", "brake_on", "motor_on", "peak_volts",
)  # fmt: skip


@_jit
def metric_sums(
    torque, tau_s, tau_b, tau_m, tau_e, i_m, i_b, r_m, ke_supply, ke_volt, speed, dt, on_a, out
):  # fmt: skip
    """The sums and peaks of a group's metric rows, one pass per design, in place.

    ``torque`` (n,) the demand; ``tau_s`` (k or 1, n) the spring's torque;
    ``tau_b``, ``tau_m``, ``tau_e``, ``i_m``, ``i_b`` (k, n) the brake's and the
    motor path's torques, the motor's electromagnetic torque and current and the
    brake's current; ``r_m``, ``ke_supply``, ``ke_volt`` (k,) the winding resistance
    and the back-EMF constants of the supply and of the voltage check; ``speed``
    (k or 1, n) the motor's shaft speed; ``dt`` the step; ``on_a`` the current
    above which a part counts as on.  ``out`` (k, len(METRIC_SUMS)): Σ err², the
    peaks |τ_sbw|, |τ_s|, |τ_b|, |τ_e|, |τ_m|, |i_b|, Σ τ_m², Σ τ_e², the
    trapezoids of R·i_m² and of max(0, R·i_m² − K_e·ω_m·i_m), that of i_b², the
    counts of |i_b| and |i_m| above ``on_a``, and the peak |R·i_m − K_e·ω_m|.
    NaN and inf propagate as in numpy's reductions.
    """
    nk, n = tau_m.shape
    per_s = tau_s.shape[0] > 1
    per_w = speed.shape[0] > 1
    for k in range(nk):
        ks = k if per_s else 0
        kw = k if per_w else 0
        r = r_m[k]
        kes = ke_supply[k]
        kev = ke_volt[k]
        sq_err = 0.0
        p_sbw = p_s = p_b = p_e = p_m = p_ib = p_v = 0.0
        sq_m = sq_e = 0.0
        cu_sum = sup_sum = ib_sum = 0.0
        cu_0 = cu_n = sup_0 = sup_n = ib_0 = ib_n = 0.0
        on_b = on_m = 0
        for i in range(n):
            ts, tb, tm, te = tau_s[ks, i], tau_b[k, i], tau_m[k, i], tau_e[k, i]
            im, ib = i_m[k, i], i_b[k, i]
            sbw = ts + tb
            sbw += tm
            err = torque[i] - sbw
            sq_err += err * err
            p_sbw = _max(p_sbw, abs(sbw))
            p_s = _max(p_s, abs(ts))
            p_b = _max(p_b, abs(tb))
            p_e = _max(p_e, abs(te))
            p_m = _max(p_m, abs(tm))
            p_ib = _max(p_ib, abs(ib))
            sq_m += tm * tm
            sq_e += te * te
            cu = im * im
            cu *= r
            sup = _max(cu - kes * speed[kw, i] * im, 0.0)
            ib2 = ib * ib
            cu_sum += cu
            sup_sum += sup
            ib_sum += ib2
            if i == 0:
                cu_0, sup_0, ib_0 = cu, sup, ib2
            if i == n - 1:
                cu_n, sup_n, ib_n = cu, sup, ib2
            if ib > on_a or ib < -on_a:
                on_b += 1
            if im > on_a or im < -on_a:
                on_m += 1
            p_v = _max(p_v, abs(r * im - kev * speed[kw, i]))
        out[k, 0] = sq_err
        out[k, 1] = p_sbw
        out[k, 2] = p_s
        out[k, 3] = p_b
        out[k, 4] = p_e
        out[k, 5] = p_m
        out[k, 6] = p_ib
        out[k, 7] = sq_m
        out[k, 8] = sq_e
        if n >= 2:
            out[k, 9] = dt * (cu_sum - 0.5 * (cu_0 + cu_n))
            out[k, 10] = dt * (sup_sum - 0.5 * (sup_0 + sup_n))
            out[k, 11] = dt * (ib_sum - 0.5 * (ib_0 + ib_n))
        else:
            out[k, 9] = out[k, 10] = out[k, 11] = 0.0
        out[k, 12] = on_b
        out[k, 13] = on_m
        out[k, 14] = p_v


@nb.njit(inline="always")
def _piece_model(q, sk, sums, alpha_k, w, h, s2, n):
    """The piece model's PI and dPI/dq at q, for a motor of cost coefficient ``alpha_k``
    and the sums ``sums[sk]`` (see :func:`piece_roots`)."""
    nw, ns = h.shape
    pi = 0.0
    dpi_1 = 0.0
    dpi_2 = 0.0
    dpi_3 = 0.0
    t3_sum = 0.0
    for a in range(nw):
        wa = alpha_k * w[a]
        inv = 1.0 / (wa + q)
        ratio = wa * inv
        r2 = ratio * ratio
        inner = sums[sk, 0, a, 0]
        t1d = 0.0
        for b in range(ns):
            d1 = h[a, b] + q * ratio
            d3 = h[a, b] + q
            t1 = sums[sk, 1, a, b] / (d1 * d1)
            t3 = sums[sk, 3, a, b] / (d3 * d3)
            inner += t1
            t1d += t1 / d1
            t3_sum += t3
            dpi_3 += t3 / d3
        pi += r2 * inner
        dpi_1 += -2.0 * r2 * inv * inner
        dpi_2 += r2 * r2 * t1d
    pi = (pi + s2 + t3_sum) / n
    dpi = (dpi_1 - 2.0 * dpi_2 - 2.0 * dpi_3) / n
    return pi, dpi


@nb.njit(error_model="numpy", nogil=True)
def _piece_root(sums, sk, alpha_k, q0, pi0, w, h, log_t, n):
    """log q where one motor's piece model meets exp(``log_t``), NaN where there is none
    (:func:`piece_roots`)."""
    s2 = 0.0
    for a in range(h.shape[0]):
        for b in range(h.shape[1]):
            s2 += sums[sk, 2, a, b]
    x = np.log(q0)
    pi, dpi = _piece_model(q0, sk, sums, alpha_k, w, h, s2, n)
    ok = np.isfinite(pi) and pi0 > 0.0 and abs(pi - pi0) <= 1e-9 * pi0
    for _ in range(30):
        if not ok:
            break
        f = np.log(pi) - log_t
        g = np.exp(x) * dpi / pi
        if not (np.isfinite(f) and np.isfinite(g) and g < 0.0):
            ok = False
            break
        if abs(f) <= 1e-14:
            break
        x -= min(max(f / g, -2.0), 2.0)
        pi, dpi = _piece_model(np.exp(x), sk, sums, alpha_k, w, h, s2, n)
    if ok:
        f = np.log(pi) - log_t
        ok = abs(f) <= 1e-13
    return x if ok else np.nan


@_jit
def piece_roots(sums, alpha, q0, pi0, w, h, target, n, out):
    """log q where each motor's piece model of PI meets ``target``, in place (NaN: none).

    ``sums`` (k, 4, weights, segments): the sums of c² of the four kinds of
    samples (motor free and brake at a knot, both free, motor at a bound, motor
    at a bound and brake free) per energy weight and segment; ``alpha`` (k,) the
    motors' cost coefficients; ``q0``, ``pi0`` (k,) the pass's q = μ/n and PI;
    ``w`` the energy weights, ``h`` (weights, segments) a_b = w·R_b·σ²; ``n``
    the samples.  Newton's method on log PI against log q from q0, as
    :meth:`sbwopt.allocation.batched._Motors.piece_roots` takes it (steps of at
    most 2 in log q, 30 at most): NaN where the model does not give the pass's
    PI back (to 1e-9), its slope is not negative, or it does not settle to 1e-13.
    """
    log_t = np.log(target)
    for k in range(alpha.size):
        out[k] = _piece_root(sums, k, alpha[k], q0[k], pi0[k], w, h, log_t, n)


#: the search's constants, as :mod:`sbwopt.allocation.batched` sets them
_SETTLE_RTOL = 1e-12
_AIM_RTOL = 1e-14
_MAX_ITER = 200
_MAX_JUMP = np.log(1e4)


@nb.njit(inline="always")
def _newton_target(x, f, slope):
    """:func:`sbwopt.allocation.separable.newton_target`: x − f/f' (NaN where there is none)."""
    if not (np.isfinite(slope) and slope != 0.0 and np.isfinite(f)):
        return np.nan
    return x - f / slope


@nb.njit(inline="always")
def _ratio_step(ratio):
    """:func:`sbwopt.allocation.separable._ratio_step`."""
    return np.log(min(max(1.3 * np.sqrt(max(ratio, 1.0)), 1.5), 1e4))


@nb.njit(inline="always")
def _bracketing_step(x_now, f_now, slope, up, lo_pi, hi_pi, budget, pi_min):
    """:func:`sbwopt.allocation.separable.bracketing_step`."""
    dx = _newton_target(x_now, f_now, slope) - x_now
    if up:
        if not dx > 0.0:
            dx = _ratio_step((lo_pi - pi_min) / max(budget - pi_min, 1e-300))
    elif not dx < 0.0:
        dx = -_ratio_step((budget - pi_min) / max(hi_pi - pi_min, 1e-300))
    return x_now + min(max(dx, -_MAX_JUMP), _MAX_JUMP)


@nb.njit(error_model="numpy", nogil=True)
def _probe(j, k, ke, x, do_model, st, budget, target, log_aim, pas, lo_sol, hi_sol):
    """One probe of motor ``k``'s search at x = log μ: its pass, the PI, the slope of log PI,
    the piece model's root (``do_model``), and the bracket's ends (``st``: lo_mu, lo_pi,
    hi_mu, hi_pi, whether a μ met the budget) with their solutions in row ``j`` of
    ``lo_sol`` and ``hi_sol`` (brake magnitude, motor torque, brake current)."""
    wa, t_lo, t_hi, grp, ws, n_off, n_one, w_vals, h, alpha, out = pas
    lo_mu, lo_pi, hi_mu, hi_pi, has_hi = st
    n = wa.shape[1]
    mu = np.exp(x)
    q = mu / n
    sums = out[7]
    if do_model:
        sums[0, :] = 0.0
    acc_pi, acc_sl, _ = _pass_motor(
        k, ke, 0, q, wa, t_lo, t_hi, grp, ws, do_model, n_off, n_one, out
    )
    val = acc_pi / n
    slope = -2.0 * q * acc_sl / (n * val) if val > 0.0 else np.nan
    x_root = np.nan
    if do_model:
        sums4 = sums.reshape((1, 4, w_vals.size, h.shape[1]))
        x_root = _piece_root(sums4, 0, alpha[k], q, val, w_vals, h, log_aim, n) + np.log(n)
    above = val > budget
    if above and mu > lo_mu:
        lo_mu, lo_pi = mu, val
        for i in range(n):
            lo_sol[0, j, i] = out[0][0, i]
            lo_sol[1, j, i] = out[4][0, i]
            lo_sol[2, j, i] = out[2][0, i]
    elif not above and mu < hi_mu:
        hi_mu, hi_pi, has_hi = mu, val, True
        for i in range(n):
            hi_sol[0, j, i] = out[0][0, i]
            hi_sol[1, j, i] = out[4][0, i]
            hi_sol[2, j, i] = out[2][0, i]
    fx = np.log(max(val, 1e-300)) - target
    return (lo_mu, lo_pi, hi_mu, hi_pi, has_hi), fx, above, slope, x_root


@_jit
def search_motors(
    ids, x0, budget, pi_min, pi0, model_first, model_every, wa, t_lo, t_hi, grp, ws,
    n_off, n_one, w_vals, h, alpha, sol0, lo_sol, hi_sol, state,
):  # fmt: skip
    """Each motor's whole search on x = log μ, as ``batched._search`` drives it.

    For motor ``ids[j]`` from ``x0[j]``: its first probe (with the piece model where
    ``model_first``), then while the budget is not bracketed the piece model's
    root where it lies toward the budget, else the bracketing step
    (:func:`sbwopt.allocation.separable.bracketing_step`), then the safeguarded
    Newton and Illinois steps of :class:`~sbwopt.allocation.separable.IllinoisBracket`
    (a bisection every fourth step) until the PI settles in
    B·(1 − 1e-12) <= PI <= B or the bracket closes.  Later probes take the piece
    model where ``model_every``.  ``pi_min``, ``pi0`` (per entry of ``ids``): the
    least-error PI and the PI at μ = 0, whose allocation ``sol0[:, j]`` (brake
    magnitude, motor torque, brake current) starts the bracket's lower end.
    Writes the ends' solutions to ``lo_sol`` and ``hi_sol`` (3, len(ids), n) and
    ``state[j]`` = (lo_mu, lo_pi, hi_mu, hi_pi, iterations, 1 if a μ met the budget).
    The other arguments are :func:`chunk_pass`'s for the whole group (every
    motor's row) and the piece model's (:func:`piece_roots`).
    """
    n = wa.shape[1]
    per = grp[0].shape[0] > 1
    target = np.log(budget) + np.log1p(-_AIM_RTOL)
    log_aim = np.log(budget * (1.0 - _AIM_RTOL))
    settle_at = budget * (1.0 - _SETTLE_RTOL)
    out = (
        np.empty((1, n)), np.empty((1, n)), np.empty((1, n)), np.empty((1, n)),
        np.empty((1, n)), np.empty((1, n), np.int64), np.empty((1, n)),
        np.zeros((1, 4 * ws)),
    )  # fmt: skip
    pas = (wa, t_lo, t_hi, grp, ws, n_off, n_one, w_vals, h, alpha, out)
    for j in range(ids.size):
        k = ids[j]
        ke = k if per else 0
        for c in range(3):
            for i in range(n):
                lo_sol[c, j, i] = sol0[c, j, i]
        st = (0.0, pi0[j], np.inf, -np.inf, False)
        x = x0[j]
        st, fx, above, slope, x_root = _probe(
            j, k, ke, x, model_first, st, budget, target, log_aim, pas, lo_sol, hi_sol
        )
        last_x, last_f, last_s = x, fx, slope
        it = 1
        while (
            it < _MAX_ITER and not (st[4] and st[3] >= settle_at) and (st[0] == 0.0 or not st[4])
        ):
            toward = x_root < x if st[4] else x_root > x  # where the budget lies
            if np.isfinite(x_root) and toward:
                x = x_root  # the piece model's root: exact where no sample changes regime
            else:
                x = _bracketing_step(last_x, last_f, last_s, not st[4], st[1], st[3], budget,
                                     pi_min[j])  # fmt: skip
            if x > 690.0 or x < -690.0:
                break
            st, fx, above, slope, x_root = _probe(
                j, k, ke, x, model_every, st, budget, target, log_aim, pas, lo_sol, hi_sol
            )
            last_x, last_f, last_s = x, fx, slope
            it += 1
        if st[4] and st[0] > 0.0 and not st[3] >= settle_at:
            # the safeguarded Newton and Illinois steps of separable.IllinoisBracket
            xa, fa = np.log(st[0]), np.log(st[1]) - target
            xb, fb = np.log(st[2]), np.log(max(st[3], 1e-300)) - target
            count, side, w_0, w_1 = it, 0, np.inf, np.inf
            for _ in range(_MAX_ITER - it):
                if not ((xb - xa) > 1e-13 * max(1.0, abs(xb))) or st[3] >= settle_at:
                    break
                count += 1
                x = np.nan
                if (xb - xa) <= 0.5 * w_0:
                    x = _newton_target(last_x, last_f, last_s)
                if not (xa < x and x < xb):
                    x = xb - fb * (xb - xa) / (fb - fa) if fb != fa else 0.5 * (xa + xb)
                    if not (xa < x and x < xb) or count % 4 == 0:
                        x = 0.5 * (xa + xb)
                w_0, w_1 = w_1, xb - xa
                st, fx, above, slope, x_root = _probe(
                    j, k, ke, x, model_every, st, budget, target, log_aim, pas, lo_sol,
                    hi_sol,
                )  # fmt: skip
                last_x, last_f, last_s = x, fx, slope
                if above:
                    xa, fa = x, fx
                    if side == -1:
                        fb *= 0.5
                    side = -1
                else:
                    xb, fb = x, fx
                    if side == 1:
                        fa *= 0.5
                    side = 1
            it = count
        state[j, 0], state[j, 1], state[j, 2], state[j, 3] = st[0], st[1], st[2], st[3]
        state[j, 4] = it
        state[j, 5] = 1.0 if st[4] else 0.0
