"""The single-run driver: the zero-order-hold closed loop of one run, compiled.

The law is the one this module was compiled with (:mod:`dipc.engine.law`; one instance of the module
per law, :func:`dipc.engine.for_law`).  It mirrors the numpy loop (:func:`dipc.sim.loop.simulate_numpy`) line for line and calls the same kernels,
so the two agree to rounding (tested <= 1e-12, in practice bitwise), the realism of
:class:`dipc.Realism` (actuator lag and slew limit, sensor noise, quantisation, differenced
velocities, delay) and the plant's friction included.  One difference of form: with a delay of
``d`` periods the numpy loop holds the measurements in its ring and evaluates the law on the
delayed one; this loop evaluates the law on each measurement as it is taken and holds the
*command* (:func:`_sense_command`), the same number because the laws are pure functions of
what they see.
"""

from __future__ import annotations

import math

import numpy as np

from .. import kernels
from .cache import jit
from .law import LAW, LAW_T
from .noise import disturbance
from .summaries import acc_init, acc_update, u_update, write_summary

__all__ = ["rk4", "rk4_step", "failure_code", "run_one"]


@jit(inline="always")
def rk4(x, u, P, h):
    """One RK4 step on a 6-tuple state (kept in registers): :func:`dipc.kernels.rk4_step`."""
    return kernels.rk4_step(x, u, P, h)


@jit()
def rk4_step(x, u, P, h, out):
    """Array interface of one RK4 step: writes ``x(t + h)`` into ``out`` (and returns it)."""
    r = rk4((x[0], x[1], x[2], x[3], x[4], x[5]), u, P, h)
    for i in range(6):
        out[i] = r[i]
    return out


@jit()
def failure_code(x, track_limit, fall_angle):
    """:func:`dipc.kernels.failure_code` of an array state."""
    return kernels.failure_code((x[0], x[1], x[2], x[3], x[4], x[5]), track_limit, fall_angle)


@jit(inline="always")
def _sense_command(cp, x, k, dt, rp, qp, sseed, nb, mem, cbuf, nd, s1, c1, s2, c2):
    """Measure ``x_k``, evaluate the law on it and return ``(the command of sample k, which sees
    y_max(k - d, 0), the measurement y_k, the sensor's memory)``.  The law is evaluated at the time of
    the sample whose command it gives (``(k + d) dt``), as the numpy loop evaluates it on the delayed
    measurement at ``k dt``.

    The delay is applied to the command, not to the measurement: the laws are pure functions of
    what they see, so ``law(y_{k-d})`` is the same number whether ``y`` or the command waits in the
    ring, and a command is one float where a measurement is ten (``y`` and the sines and cosines of
    its angles, :func:`dipc.kernels.sense`).  ``cbuf``: the ring of the ``nd`` commands waiting,
    slot ``k mod nd`` holding that of sample ``k - nd``; it is read before the new command is
    written to it (a delay line), so the read never waits on the store of the same period, and the
    first ``nd`` samples see the command of ``y_0`` (filled at ``k = 0``).  ``qp``: see
    :func:`dipc.kernels.sense`; ``nb``: the noise block (:func:`dipc.kernels.noise_block`),
    refilled every ``NOISE_BLOCK`` samples."""
    b = k % kernels.NOISE_BLOCK
    if b == 0:
        kernels.noise_block(sseed, k, rp, nb)
    n = (nb[b, 0], nb[b, 1], nb[b, 2], nb[b, 3], nb[b, 4], nb[b, 5])
    y, tr, mem = kernels.sense(x, k, dt, rp, qp, n, mem, s1, c1, s2, c2)
    if nd == 0:
        return LAW_T(k * dt, y, cp, tr[0], tr[1], tr[2], tr[3]), y, mem
    if k == 0:  # the samples 1 .. d see y_0 too, each at its own time
        for m in range(1, nd + 1):
            cbuf[m % nd] = LAW_T(m * dt, y, cp, tr[0], tr[1], tr[2], tr[3])
        return LAW_T(0.0, y, cp, tr[0], tr[1], tr[2], tr[3]), y, mem
    i = k % nd
    out = cbuf[i]
    cbuf[i] = LAW_T((k + nd) * dt, y, cp, tr[0], tr[1], tr[2], tr[3])  # the command of sample k + d
    return out, y, mem


@jit(inline="always")
def _record_first(ys, y, nd, n, dec):
    """Store ``y_0`` in the rows of ``ys`` of the samples ``0 .. min(d, n)``, which all see it (the
    last sample ``n`` off the grid has the tail row ``n // dec + 1``)."""
    for m in range(min(nd, n) + 1):
        if m % dec == 0:
            row = m // dec
        elif m == n and ys.shape[0] > n // dec + 1:
            row = n // dec + 1
        else:
            continue
        for i in range(6):
            ys[row, i] = y[i]


@jit(inline="always")
def _record_seen(ys, y, k, nd, n, dec, yph, yrow, k_tail):
    """Store the measurement ``y_k`` in the row of ``ys`` of the sample ``k + d`` that sees it:
    ``yrow`` when on the record grid (``yph == 0``), the tail row ``yrow + 1`` when it is the last
    sample off the grid (``k == k_tail``), the rows of ``0 .. d`` for ``k = 0``."""
    if k == 0:
        _record_first(ys, y, nd, n, dec)
    elif yph == 0 and k + nd <= n:
        for i in range(6):
            ys[yrow, i] = y[i]
    elif k == k_tail:
        for i in range(6):
            ys[yrow + 1, i] = y[i]


@jit()
def run_one(
    cp, x0, P, F, rp, qp, n, dt, substeps, d_row, dp, seed, u_max, track_limit, fall_angle, bands, dec,
    xs, us, ucs, ys, summ,
):  # fmt: skip
    """The ZOH closed loop of one run (semantics of ``dipc.simulate``'s numpy loop).

    ``F``: the plant's friction (``None`` or 6 coefficients); ``rp``: the packed
    :class:`dipc.Realism` (``None``: the ideal loop); ``qp``: ``rp`` when its encoders quantise, else
    ``None`` (:func:`dipc.kernels.quantizing`).  All three are decided when numba compiles (it
    prunes the ``is None`` branches), so the ideal loop is the code it always was.
    ``d_row``: explicit disturbance samples (length n, or 0 for none), added to the in-kernel
    disturbance ``dp``.  Records every ``dec``-th sample into ``xs`` (rows, 6) / ``us`` / ``ucs`` /
    ``ys`` (the measurement the controller used) where they have rows; fills ``summ`` (length
    :data:`NSUMMARY`, or 0 to skip the metrics).  Returns ``(code, k_last)``.
    """
    h = dt / substeps
    Pt = kernels.params_tuple(P)  # values the loop cannot change (see there)
    x = (x0[0], x0[1], x0[2], x0[3], x0[4], x0[5])
    rec_x = xs.shape[0] > 0
    rec_u = us.shape[0] > 0
    rec_uc = ucs.shape[0] > 0
    rec_y = ys.shape[0] > 0
    do_sum = summ.shape[0] > 0
    has_d = d_row.shape[0] > 0
    # the disturbance only when there is one: inlined, it counts references to dp in every step (docs/performance.md)
    has_dp = dp.shape[0] > 0
    # metric accumulators of the signals x0, phi1, phi2 (states 0, 2, 4), see acc_update
    A0 = acc_init(x[0])
    A1 = acc_init(x[2])
    A2 = acc_init(x[4])
    u_peak = 0.0
    u_eff = 0.0
    u_tv = 0.0
    u_prev = 0.0
    # the realism: actuator state, sensor memory, delay buffer (see dipc.kernels.actuator / .sensor)
    act = False
    sens = False
    tau = 0.0
    dmax = 0.0
    eh = 0.0
    ef = 0.0
    u_state = 0.0  # the applied force before the first command: at rest
    ucmd = 0.0
    dist = 0.0
    if rp is not None:
        act = rp[kernels.RL_ACT] != 0.0
        sens = rp[kernels.RL_SENSE] != 0.0
        tau = rp[kernels.RL_TAU]
        dmax = rp[kernels.RL_DUMAX]
        eh = rp[kernels.RL_EH]
        ef = rp[kernels.RL_EF]
        nd = np.int64(rp[kernels.RL_DELAY])
        cbuf = np.empty(nd)
        yph = nd % dec  # phase and row on the record grid of sample k + d, the one that sees y_k
        yrow = nd // dec
        # the sample whose measurement the last sample n, when off the grid, sees (its tail row)
        k_tail = n - nd if n % dec != 0 and n - nd > 0 and ys.shape[0] > n // dec + 1 else -1
        nb = np.zeros((kernels.NOISE_BLOCK, 6))  # noise_block leaves the noiseless components 0
        mem = kernels.sense_init(x)
        sseed = kernels.sensor_seed(seed)

    code = 0
    k_last = n
    uc = 0.0
    ua = 0.0
    ph = 0  # the sample's phase and row on the record grid: k mod dec, k div dec, as counters
    row = 0
    for k in range(n + 1):
        grid = ph == 0
        r = row
        ph += 1
        if ph == dec:
            ph = 0
            row += 1
        # ---- sample k: record and measure the state x_k
        if rec_x and grid:
            for i in range(6):
                xs[r, i] = x[i]
        if do_sum:
            A0 = acc_update(A0, x[0], k, bands[0])
            A1 = acc_update(A1, x[2], k, bands[1])
            A2 = acc_update(A2, x[4], k, bands[2])
        # ---- failure check of x_k (x_0 included)
        code = kernels.failure_code(x, track_limit, fall_angle)
        if code != 0:
            k_last = k
            if k == 0:
                uc = 0.0
                ua = 0.0
            break
        if k == n:
            break
        # ---- control over [t_k, t_k+1)
        # sin/cos of the angles at x_k, shared by the control law and the first RK4 step
        s1 = math.sin(x[2])
        c1 = math.cos(x[2])
        s2 = math.sin(x[4])
        c2 = math.cos(x[4])
        if rp is None:
            uc = LAW_T(k * dt, x, cp, s1, c1, s2, c2)
        else:
            if sens:  # the controller sees the measurement of sample max(k - d, 0)
                uc, y, mem = _sense_command(cp, x, k, dt, rp, qp, sseed, nb, mem, cbuf, nd, s1, c1, s2, c2)
                if rec_y:
                    _record_seen(ys, y, k, nd, n, dec, yph, yrow, k_tail)
                yph += 1
                if yph == dec:
                    yph = 0
                    yrow += 1
            else:
                uc = LAW_T(k * dt, x, cp, s1, c1, s2, c2)
                if rec_y and grid:
                    for i in range(6):
                        ys[r, i] = x[i]
        ua = kernels.saturate(uc, u_max)
        if act:  # the force lags the (saturated) command; the disturbance adds to the applied force
            ucmd = ua
            dist = 0.0
            if has_d:
                dist += d_row[k]
            dist += disturbance(dp, seed, k, dt) if has_dp else 0.0
            ua = u_state + dist
        else:
            if has_d:
                ua += d_row[k]
            ua += disturbance(dp, seed, k, dt) if has_dp else 0.0
        if rec_u and grid:
            us[r] = ua
        if rec_uc and grid:
            ucs[r] = uc
        if do_sum:
            u_peak, u_eff, u_tv, u_prev = u_update(k, ua, u_peak, u_eff, u_tv, u_prev, dt)
        if not math.isfinite(ua):
            x = (np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)
            continue  # recorded and measured as sample k+1, then fails (code 3)
        # the substeps of the period: one RK4 step each (the first reuses the sin/cos of x_k)
        for j in range(substeps):
            if j > 0:
                s1, c1, s2, c2 = math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4])
            u1 = u2 = u4 = ua
            if act:  # the lagging force at the stage times 0, h/2, h, plus the disturbance
                u2 = kernels.actuator_at(u_state, ucmd, 0.5 * h, tau, dmax, eh)
                u4 = kernels.actuator_at(u_state, ucmd, h, tau, dmax, ef)
                u1, u2, u4, u_state = u_state + dist, u2 + dist, u4 + dist, u4
            x = kernels.rk4_step3_t(x, u1, u2, u4, Pt, F, h, s1, c1, s2, c2)
        if kernels.flush_due(k):
            x = kernels.flush_tiny(x)

    # ---- the entry at k_last: the held force on failure, the final command otherwise
    if code == 0:
        if rp is None:
            uc = LAW(n * dt, x, cp)
        else:
            if sens:
                s1, c1, s2, c2 = math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4])
                uc, y, mem = _sense_command(cp, x, n, dt, rp, qp, sseed, nb, mem, cbuf, nd, s1, c1, s2, c2)
                if rec_y:
                    _record_seen(ys, y, n, nd, n, dec, yph, yrow, k_tail)
            else:
                uc = LAW(n * dt, x, cp)
                if rec_y and n % dec == 0:
                    for i in range(6):
                        ys[n // dec, i] = x[i]
        ua = kernels.saturate(uc, u_max)
        if act:
            ua = u_state
        if n > 0:
            if has_d:
                ua += d_row[n - 1]
            ua += disturbance(dp, seed, n - 1, dt)
    if k_last % dec == 0:
        if rec_u:
            us[k_last // dec] = ua
        if rec_uc:
            ucs[k_last // dec] = uc
    first_unset = k_last // dec + 1
    if rec_x:
        for r in range(first_unset, xs.shape[0]):
            for i in range(6):
                xs[r, i] = np.nan
    if rec_u:
        for r in range(first_unset, us.shape[0]):
            us[r] = np.nan
    if rec_uc:
        for r in range(first_unset, ucs.shape[0]):
            ucs[r] = np.nan
    if rec_y:  # written up to the last sample's row (its tail row included); none at a failed sample
        if code == 0:
            y_unset = n // dec + 1 + (n % dec != 0)
        else:
            y_unset = k_last // dec + (k_last % dec != 0)
        for r in range(y_unset, ys.shape[0]):
            for i in range(6):
                ys[r, i] = np.nan
    # ---- a tail row (the caller allocated one more than n // dec + 1): the last sample, when off the grid
    if k_last % dec != 0:
        if rec_x and xs.shape[0] > n // dec + 1:
            for i in range(6):
                xs[first_unset, i] = x[i]
        if rec_u and us.shape[0] > n // dec + 1:
            us[first_unset] = ua
        if rec_uc and ucs.shape[0] > n // dec + 1:
            ucs[first_unset] = uc

    if do_sum:
        write_summary(code, k_last, x, A0, A1, A2, u_peak, u_eff, u_tv, dt, summ)
    return code, k_last
