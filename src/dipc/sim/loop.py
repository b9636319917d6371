"""The numpy zero-order-hold loop of :func:`dipc.simulate` and :func:`dipc.simulate_reference`:
the semantics of :mod:`dipc.sim.single` in readable Python, on the same kernels as the compiled
engine (and never importing it).  How a period is integrated is the loop's ``integrator``:
:class:`RK4` on the kernels (:func:`dipc.simulate`), or ``solve_ivp`` on the matrix form
(:class:`dipc.sim.reference.SolveIVP`, :func:`dipc.simulate_reference`).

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

__all__ = ["rk4_step", "simulate_numpy", "RealismLoop", "applied_force", "advance", "RK4"]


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


class RK4:
    """The integrator of :func:`dipc.simulate`: over a period, ``substeps`` RK4 steps of
    ``dt / substeps`` on the kernels (:func:`advance`: the compiled engine's arithmetic, a lagging
    actuator's force at the stage times, the periodic flush).  ``params``: a :class:`dipc.DIPCParams`
    or anything with its ``as_array``, ``has_friction`` and ``friction``.

    An integrator of :func:`simulate_numpy` has a ``name`` (``settings["integrator"]``) and
    ``period(x, ucmd, dk, k, real)``: the state at the end of period ``k`` from ``x`` under the
    saturated command ``ucmd`` plus the disturbance ``dk`` (``real``: the :class:`RealismLoop`, or
    ``None``); :class:`dipc.sim.reference.SolveIVP` is the other one.
    """

    name = "rk4"

    def __init__(self, params, dt: float, substeps: int = 1):
        self.P = params.as_array()
        self.F = params.friction() if params.has_friction else None
        self.h = dt / substeps
        self.substeps = substeps

    def period(self, x, ucmd, dk, k, real=None) -> np.ndarray:
        return advance(x, ucmd, dk, self.P, self.F, self.h, self.substeps, k, real)


class _Rows:
    """The stored rows of a run: sample ``k`` of every ``every``-th and the last
    (:func:`dipc.sim.arguments.recorded_samples`), in a grid and a tail row."""

    def __init__(self, x, n: int, every: int, measured: bool):
        rows = n // every + 2
        self.every = every
        self.xs = np.empty((rows, 6))
        self.us = np.empty(rows)
        self.ucs = np.empty(rows)
        self.ys = np.full((rows, 6), np.nan) if measured else None
        self.xs[0] = x

    def row(self, k: int) -> int:
        """The row of sample ``k`` (a grid row, or the tail row after the last grid row)."""
        return k // self.every if k % self.every == 0 else k // self.every + 1

    def seen(self, k: int, y, last: bool = False) -> None:
        """What the controller saw at sample ``k``, where ``k`` is stored (and at the ``last``)."""
        if self.ys is not None and (last or k % self.every == 0):
            self.ys[self.row(k)] = y

    def sample(self, k: int, uc: float, ua: float) -> None:
        """The command and the applied force at sample ``k``, where ``k`` is stored."""
        if k % self.every == 0:
            self.ucs[k // self.every], self.us[k // self.every] = uc, ua

    def state(self, k: int, x) -> None:
        """The state at sample ``k``, where ``k`` is stored."""
        if k % self.every == 0:
            self.xs[k // self.every] = x

    def end(self, k: int, x, uc: float, ua: float, code: int):
        """The run ends at sample ``k`` (state ``x``, command ``uc``, force ``ua``), with ``code``:
        ``(xs, us, ucs, code, k, ys)`` up to its row."""
        r = self.row(k)
        self.xs[r], self.ucs[r], self.us[r] = x, uc, ua
        cut = slice(r + 1)
        return self.xs[cut], self.us[cut], self.ucs[cut], code, k, None if self.ys is None else self.ys[cut]


def simulate_numpy(
    controller, x, params, n, dt, substeps, d, u_max, track_limit, realism=None, seed=0, record_every=1,
    fall_angle=FALL_ANGLE, integrator=None,
):  # fmt: skip
    """The numpy zero-order-hold loop.

    ``d``: ``n`` disturbance samples, or none (length 0).  Returns ``(xs, us, ucs, code, k_last,
    ys)`` with one row per stored sample (every ``record_every``-th and the last,
    :func:`dipc.sim.arguments.recorded_samples`), as :func:`dipc.engine.simulate_one`; ``ys``: the
    measured states the controller saw, or ``None`` without a sensor effect.  ``fall_angle``: the
    fall check [rad] (:func:`dipc.tasks.fall_angle`; ``inf``: none).  ``integrator``: how a period
    is integrated (default :class:`RK4` with ``substeps``).
    """
    step = RK4(params, dt, substeps) if integrator is None else integrator
    real = None if realism is None or realism.is_ideal else RealismLoop(realism, x, n, dt, substeps, seed)
    rec = _Rows(x, n, record_every, real is not None and real.sens)
    u_lim = -1.0 if u_max is None else u_max
    code = _code(x, track_limit, fall_angle)
    if code:
        return rec.end(0, x, 0.0, 0.0, code)
    for k in range(n):
        y, trig = (x, None) if real is None else real.measure(k, x)
        rec.seen(k, y)
        uc = _command(controller, k * dt, y, trig)
        ucmd = kernels.saturate(uc, u_lim)
        dk = d[k] if d.size else 0.0
        ua = applied_force(ucmd, dk, real)  # with a lagging actuator: its state, plus the disturbance
        rec.sample(k, uc, ua)
        if not math.isfinite(ua):
            return rec.end(k + 1, np.nan, uc, ua, int(Status.DIVERGED))
        x = step.period(x, ucmd, dk, k, real)
        code = _code(x, track_limit, fall_angle)
        if code:
            return rec.end(k + 1, x, uc, ua, code)
        rec.state(k + 1, x)
    return _last(controller, x, n, dt, d, u_lim, real, rec)


def _last(controller, x, n, dt, d, u_lim, real, rec: _Rows):
    """Sample ``n`` of a run that completed: what the controller sees and commands at the final
    state, and the force it would apply (recorded, not applied)."""
    y, trig = (x, None) if real is None else real.measure(n, x)
    rec.seen(n, y, last=True)
    uc = _command(controller, n * dt, y, trig)
    ua = real.u_state if real is not None and real.act else kernels.saturate(uc, u_lim)
    return rec.end(n, x, uc, ua + (d[-1] if d.size else 0.0), int(Status.OK))
