"""The single-run driver: the zero-order-hold closed loop of one run, compiled.

It mirrors :func:`dipc.simulate.simulate`'s numpy loop line for line and calls the same kernels,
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
from ..controllers.base import ControllerBase, NoControl
from .cache import jit
from .noise import disturbance
from .summaries import acc_init, acc_update, u_update, write_summary

__all__ = ["supports", "controller_spec", "rk4", "rk4_step", "failure_code", "run_one", "simulate_one"]


def supports(controller) -> bool:
    """True for ``None`` and dipc's own controllers (whose law is a kernel)."""
    return controller is None or isinstance(controller, ControllerBase)


def controller_spec(controller) -> tuple[int, np.ndarray]:
    """``(kind, packed parameters)`` of a dipc controller (``None`` -> no control)."""
    if controller is None:
        controller = NoControl()
    return controller.kind, np.ascontiguousarray(controller.packed(), dtype=np.float64)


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
def failure_code(x, track_limit):
    """:func:`dipc.kernels.failure_code` of an array state."""
    return kernels.failure_code((x[0], x[1], x[2], x[3], x[4], x[5]), track_limit)


@jit(inline="always")
def _sense_command(kind, cp, x, k, dt, rp, qp, sseed, nb, mem, cbuf, nd, s1, c1, s2, c2):
    """Measure ``x_k``, evaluate the law on it and return ``(the command of sample max(k - d, 0),
    the measurement y_k, the sensor's memory)``.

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
    y, t, mem = kernels.sense(x, k, dt, rp, qp, n, mem, s1, c1, s2, c2)
    u = kernels.control_law_t(kind, cp, y, t[0], t[1], t[2], t[3])
    if nd == 0:
        return u, y, mem
    if k == 0:
        for i in range(nd):
            cbuf[i] = u
        return u, y, mem
    i = k % nd
    out = cbuf[i]
    cbuf[i] = u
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
    kind, cp, x0, P, F, rp, qp, n, dt, substeps, d_row, dp, seed, u_max, track_limit, bands, dec, xs, us, ucs, ys, summ
):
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
        code = kernels.failure_code(x, track_limit)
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
            uc = kernels.control_law_t(kind, cp, x, s1, c1, s2, c2)
        else:
            if sens:  # the controller sees the measurement of sample max(k - d, 0)
                uc, y, mem = _sense_command(kind, cp, x, k, dt, rp, qp, sseed, nb, mem, cbuf, nd, s1, c1, s2, c2)
                if rec_y:
                    _record_seen(ys, y, k, nd, n, dec, yph, yrow, k_tail)
                yph += 1
                if yph == dec:
                    yph = 0
                    yrow += 1
            else:
                uc = kernels.control_law_t(kind, cp, x, s1, c1, s2, c2)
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
            uc = kernels.control_law(kind, cp, x)
        else:
            if sens:
                s1, c1, s2, c2 = math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4])
                uc, y, mem = _sense_command(kind, cp, x, n, dt, rp, qp, sseed, nb, mem, cbuf, nd, s1, c1, s2, c2)
                if rec_y:
                    _record_seen(ys, y, n, nd, n, dec, yph, yrow, k_tail)
            else:
                uc = kernels.control_law(kind, cp, x)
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


_EMPTY1 = np.empty(0)
_EMPTY2 = np.empty((0, 6))


def _outputs(rows, measured):
    """The run's records ``(xs, us, ucs, ys)`` (``ys`` empty unless ``measured``), views of one block.

    One allocation, not four: glibc returns the top of its heap to the system when more than its trim
    threshold (twice the largest block it has freed from a mapping) is free there, and the four arrays
    of a realistic run (1.1 MB at 10^4 samples) freed together crossed it: every run of a loop faulted
    its pages in afresh (about 200 faults per run, tested).  One block raises the threshold to its own
    size (``docs/performance.md``); a record kept alone keeps it alive (<= 14 floats per sample)."""
    blk = np.empty(rows * (14 if measured else 8))
    xs = blk[: 6 * rows].reshape(rows, 6)
    us = blk[6 * rows : 7 * rows]
    ucs = blk[7 * rows : 8 * rows]
    ys = blk[8 * rows :].reshape(rows, 6) if measured else _EMPTY2
    return xs, us, ucs, ys


def simulate_one(
    controller, x0, params, n, dt, substeps, d, u_max, track_limit, realism=None, seed=0, record_every=1, measured=True
):
    """Compiled counterpart of the numpy loop of :func:`dipc.simulate` (same arguments and returns).

    ``d``: the disturbance samples (``n``, or 0 for none).  Stores every ``record_every``-th sample
    and the last one (:func:`dipc.runargs.recorded_samples`): returns ``(xs, us, ucs, code, k_last,
    ys)`` with one row per stored sample; ``ys``: the measured states when ``realism`` has a sensor
    effect and ``measured`` (default), else ``None`` (the same run, without that record).
    """
    kind, cp = controller_spec(controller)
    rows = n // record_every + 2  # the grid and a tail row for an off-grid last sample
    rp = None if realism is None or realism.is_ideal else realism.packed(dt, substeps, n)
    xs, us, ucs, ys = _outputs(rows, measured and rp is not None and realism.has_sensor)
    args = (
        kind,
        cp,
        np.ascontiguousarray(x0, dtype=np.float64),
        params.as_array(),
        params.friction() if params.has_friction else None,
        rp,
        kernels.quantizing(rp),
        int(n),
        float(dt),
        int(substeps),
        np.ascontiguousarray(d, dtype=np.float64),
        _EMPTY1,
        np.uint64(seed),
        -1.0 if u_max is None else float(u_max),
        -1.0 if track_limit is None else float(track_limit),
        np.zeros(3),
        int(record_every),
        xs,
        us,
        ucs,
        ys,
        _EMPTY1,
    )
    code, k_last = run_one(*args)
    k_last = int(k_last)
    m = k_last // record_every + 1 + (k_last % record_every != 0)
    return xs[:m], us[:m], ucs[:m], int(code), k_last, (ys[:m] if ys.shape[0] else None)
