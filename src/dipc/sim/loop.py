"""The numpy reference loop of :func:`dipc.simulate`: the semantics of its module docstring in
readable Python, on the same kernels as the compiled engine (and never importing it).

The non-ideal parts (:class:`dipc.Realism`: the sensor with its delay buffer, the actuator lag)
call the same kernels, in the same order, as :func:`dipc.engine.single.run_one`.  With a sensor
effect, dipc's own controllers evaluate their law on the measurement with the sines and cosines the
sensor gives (:func:`dipc.kernels.sense`), as the compiled engine does; any other callable gets
``controller(t, y)``.
"""

from __future__ import annotations

import math

import numpy as np

from .. import kernels
from ..controllers.law import Law
from ..tables import FALL_ANGLE, Status

__all__ = ["rk4_step", "simulate_numpy", "RealismLoop", "applied_force", "advance"]


def rk4_step(x, u, P, h) -> np.ndarray:
    """One RK4 step (:func:`dipc.kernels.rk4_step`, shared with the engine) as an array."""
    return np.array(kernels.rk4_step(x, u, P, h))


class RealismLoop:
    """The non-ideal parts of the numpy loop: the sensor with its delay buffer, and the actuator.

    Public for drivers that step the loop one period at a time with the same kernels (the
    Gymnasium environment, :mod:`dipc.gym`).
    """

    def __init__(self, realism, x, n, dt, substeps, seed):
        self.rp = realism.packed(dt, substeps, n)
        self.qp = kernels.quantizing(self.rp)
        self.act = self.rp[kernels.RL_ACT] != 0.0
        self.sens = self.rp[kernels.RL_SENSE] != 0.0
        self.nd = int(self.rp[kernels.RL_DELAY])
        self.buf = np.empty((self.nd + 1, kernels.SLOT))
        self.mem = kernels.sense_init(x)
        self.dt = dt
        with np.errstate(over="ignore"):  # SplitMix64's uint64 arithmetic wraps by design
            self.sseed = kernels.sensor_seed(np.uint64(seed))
        self.u_state = 0.0  # the applied force before the first command: at rest

    def observe(self, k, x):
        """What the controller sees at sample ``k``: the measurement of sample ``max(k - d, 0)``."""
        return self.measure(k, x)[0]

    def measure(self, k, x):
        """``(y, trig)``: what the controller sees at sample ``k`` and the sines and cosines of its
        angles (``None`` without a sensor effect: ``y`` is the true state)."""
        if not self.sens:
            return x, None
        s1, c1, s2, c2 = math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4])
        with np.errstate(over="ignore"):
            n = kernels.sensor_noise(self.sseed, k, self.rp)
        y, t, self.mem = kernels.sense(x, k, self.dt, self.rp, self.qp, n, self.mem, s1, c1, s2, c2)
        w, r = kernels.delay_slots(k, self.nd)
        self.buf[w, :6] = y
        self.buf[w, 6:] = t
        return self.buf[r, :6].copy(), tuple(self.buf[r, 6:])

    def forces(self, ucmd, h):
        """The applied force at the stage times ``0, h/2, h`` of one RK4 step (and the state after)."""
        rp = self.rp
        u1 = self.u_state
        u2 = kernels.actuator_at(u1, ucmd, 0.5 * h, rp[kernels.RL_TAU], rp[kernels.RL_DUMAX], rp[kernels.RL_EH])
        u4 = kernels.actuator_at(u1, ucmd, h, rp[kernels.RL_TAU], rp[kernels.RL_DUMAX], rp[kernels.RL_EF])
        self.u_state = u4
        return u1, u2, u4


def applied_force(ucmd, dk, real=None) -> float:
    """The force on the cart at the start of a period: the (saturated) command ``ucmd``, or with a
    lagging actuator (``real``, a :class:`RealismLoop`) its state, plus the disturbance ``dk``."""
    if real is not None and real.act:
        return real.u_state + (0.0 + dk)
    return ucmd + dk


def advance(x, ucmd, dk, P, F, h, substeps, k, real=None) -> np.ndarray:
    """The state at the end of period ``k`` from ``x``: ``substeps`` RK4 steps of ``h`` with the held
    command (or the lagging actuator's force at the stage times) plus ``dk``, then the periodic
    flush of subnormal components.  One period of :func:`simulate_numpy`; public for drivers that
    step the loop one period at a time (the Gymnasium environment)."""
    act = real is not None and real.act
    dist = 0.0 + dk
    ua = ucmd + dk
    for _ in range(substeps):
        if act:
            u1, u2, u4 = real.forces(ucmd, h)
            x = np.array(kernels.rk4_step3(x, u1 + dist, u2 + dist, u4 + dist, P, F, h))
        else:
            x = np.array(kernels.rk4_step3(x, ua, ua, ua, P, F, h))
    if kernels.flush_due(k):
        x = np.array(kernels.flush_tiny(x))
    return x


def _command(controller, t, y, trig) -> float:
    """The controller's command at ``t`` for what it sees, ``y`` (``trig``: the sensor's sines and
    cosines of ``y``'s angles, used by dipc's own laws as the compiled engine uses them)."""
    if controller is None:
        return 0.0
    if trig is not None and isinstance(getattr(controller, "law", None), Law):
        return float(controller.law.py_t(t, y, controller.packed(), *trig))
    return float(controller(t, y.copy()))


def _code(x, track_limit, fall_angle) -> int:
    """:func:`dipc.kernels.failure_code`, shared with the engine."""
    return kernels.failure_code(x, -1.0 if track_limit is None else track_limit, fall_angle)


def _row(k: int, every: int) -> int:
    """The row of sample ``k`` among :func:`dipc.runargs.recorded_samples` (a grid or the tail row)."""
    return k // every if k % every == 0 else k // every + 1


def simulate_numpy(
    controller, x, params, n, dt, substeps, d, u_max, track_limit, realism=None, seed=0, record_every=1,
    fall_angle=FALL_ANGLE,
):  # fmt: skip
    """The reference Python loop.

    ``d``: ``n`` disturbance samples, or none (length 0).  Returns ``(xs, us, ucs, code, k_last,
    ys)`` with one row per stored sample (every ``record_every``-th and the last,
    :func:`dipc.runargs.recorded_samples`), as :func:`dipc.engine.simulate_one`; ``ys``: the measured
    states the controller saw, or ``None`` without a sensor effect.  ``fall_angle``: the fall check
    [rad] (:func:`dipc.tasks.fall_angle`; ``inf``: none).
    """
    every = record_every
    P = params.as_array()
    F = params.friction() if params.has_friction else None
    real = None if realism is None or realism.is_ideal else RealismLoop(realism, x, n, dt, substeps, seed)
    act = real is not None and real.act
    rows = n // every + 2
    xs = np.empty((rows, 6))
    us = np.empty(rows)
    ucs = np.empty(rows)
    ys = np.full((rows, 6), np.nan) if real is not None and real.sens else None
    xs[0] = x
    h = dt / substeps
    u_lim = -1.0 if u_max is None else u_max
    has_d = d.size > 0

    def out(r, code, k):
        return xs[: r + 1], us[: r + 1], ucs[: r + 1], code, k, (None if ys is None else ys[: r + 1])

    code = _code(x, track_limit, fall_angle)
    if code:
        us[0] = ucs[0] = 0.0
        return out(0, code, 0)
    for k in range(n):
        y, trig = (x, None) if real is None else real.measure(k, x)
        if ys is not None and k % every == 0:
            ys[k // every] = y
        uc = _command(controller, k * dt, y, trig)
        ucmd = kernels.saturate(uc, u_lim)
        dk = d[k] if has_d else 0.0
        ua = applied_force(ucmd, dk, real)  # with a lagging actuator: its state, plus the disturbance
        if k % every == 0:
            ucs[k // every] = uc
            us[k // every] = ua
        r = _row(k + 1, every)
        if not math.isfinite(ua):
            xs[r] = np.nan
            us[r] = ua
            ucs[r] = uc
            return out(r, int(Status.DIVERGED), k + 1)
        x = advance(x, ucmd, dk, P, F, h, substeps, k, real)
        code = _code(x, track_limit, fall_angle)
        if code or (k + 1) % every == 0:
            xs[r] = x
        if code:
            us[r] = ua
            ucs[r] = uc
            return out(r, code, k + 1)
    y, trig = (x, None) if real is None else real.measure(n, x)
    r = _row(n, every)
    if ys is not None:
        ys[r] = y
    uc = _command(controller, n * dt, y, trig)
    ua = real.u_state if act else kernels.saturate(uc, u_lim)
    xs[r] = x
    ucs[r] = uc
    us[r] = ua + (d[-1] if has_d else 0.0)
    return out(r, int(Status.OK), n)
