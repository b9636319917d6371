"""The integrator: one classical RK4 step of ``x_dot = F(x, u)`` with ``u`` held.

The ``*3`` forms take the force at the stage times ``0, h/2, h`` (``u1, u2, u4``: the applied force
of a lagging actuator, :mod:`dipc.kernels.actuator`) and the plant's friction ``F`` (``None``: none);
the plain forms are those with ``u1 = u2 = u4 = u`` and ``F = None`` -- the same operations, so
the same numbers.

The sines and cosines of the stage angles come from those at the start of the step by a short
Taylor series (:func:`shift_sincos_poly`) while the stage offsets are small, so a step calls libm
four times instead of sixteen; the result equals the textbook step to rounding (tested).
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

from .physics import derivative_t

__all__ = [
    "SHIFT_POLY_MAX",
    "shift_sincos_poly",
    "rk4_stages",
    "rk4_stages3",
    "rk4_step",
    "rk4_step_t",
    "rk4_step3",
    "rk4_step3_t",
]


#: Largest stage offset ``|d|`` [rad] for which :func:`shift_sincos_poly` is used.
SHIFT_POLY_MAX = 0.05


@register_jitable
def shift_sincos_poly(s, c, d):
    """``(sin(a + d), cos(a + d))`` from ``s = sin a``, ``c = cos a`` and the Taylor series of
    ``sin d`` to ``d^9`` and ``cos d`` to ``d^10``: for ``|d| < SHIFT_POLY_MAX`` the truncation
    is below 2e-22, far under rounding.  Branch-free (the batch engine evaluates it on SIMD lanes).
    """
    d2 = d * d
    sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0 - d2 * (1.0 / 362880.0)))))
    cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0 - d2 * (1.0 / 3628800.0)))))
    return s * cd + c * sd, c * cd - s * sd


@register_jitable
def _derivative_at(x, u, P, F, s1, c1, s2, c2):
    return derivative_t(x, u, P, s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2, F)


@register_jitable
def _stage_trig(s, c, phi, d, exact):
    """sin/cos of the stage angle ``phi = a + d``: libm (``exact``) or :func:`shift_sincos_poly`."""
    if exact:
        return math.sin(phi), math.cos(phi)
    return shift_sincos_poly(s, c, d)


@register_jitable
def rk4_stages(x, u, P, h, s1, c1, s2, c2, exact):
    """:func:`rk4_stages3` with the force ``u`` held and no friction."""
    return rk4_stages3(x, u, u, u, P, None, h, s1, c1, s2, c2, exact)


@register_jitable
def rk4_stages3(x, u1, u2, u4, P, F, h, s1, c1, s2, c2, exact):
    """One classical RK4 step and the largest stage offset of the angles (forces ``u1`` at the
    start, ``u2`` at the midpoint, ``u4`` at the end; friction ``F``).

    Returns ``(x_next, m)`` with ``m = max |a h k_i|`` over the six angle offsets of stages 2-4.
    With ``exact`` the stage sines and cosines come from libm (the textbook step); otherwise from
    those at ``x`` by :func:`shift_sincos_poly`, which is accurate to rounding only when
    ``m < SHIFT_POLY_MAX`` (:func:`rk4_step_t` checks it; the batch engine's SIMD lanes redo a
    step exactly where it fails).
    """
    hh = 0.5 * h
    k1 = _derivative_at(x, u1, P, F, s1, c1, s2, c2)
    d1 = hh * k1[2]
    d2 = hh * k1[4]
    m = max(abs(d1), abs(d2))
    t = (x[0] + hh * k1[0], x[1] + hh * k1[1], x[2] + d1, x[3] + hh * k1[3], x[4] + d2, x[5] + hh * k1[5])
    a1, b1 = _stage_trig(s1, c1, t[2], d1, exact)
    a2, b2 = _stage_trig(s2, c2, t[4], d2, exact)
    k2 = _derivative_at(t, u2, P, F, a1, b1, a2, b2)
    d1 = hh * k2[2]
    d2 = hh * k2[4]
    m = max(m, max(abs(d1), abs(d2)))
    t = (x[0] + hh * k2[0], x[1] + hh * k2[1], x[2] + d1, x[3] + hh * k2[3], x[4] + d2, x[5] + hh * k2[5])
    a1, b1 = _stage_trig(s1, c1, t[2], d1, exact)
    a2, b2 = _stage_trig(s2, c2, t[4], d2, exact)
    k3 = _derivative_at(t, u2, P, F, a1, b1, a2, b2)
    d1 = h * k3[2]
    d2 = h * k3[4]
    m = max(m, max(abs(d1), abs(d2)))
    t = (x[0] + h * k3[0], x[1] + h * k3[1], x[2] + d1, x[3] + h * k3[3], x[4] + d2, x[5] + h * k3[5])
    a1, b1 = _stage_trig(s1, c1, t[2], d1, exact)
    a2, b2 = _stage_trig(s2, c2, t[4], d2, exact)
    k4 = _derivative_at(t, u4, P, F, a1, b1, a2, b2)
    h6 = h / 6.0
    return (
        x[0] + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        x[1] + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        x[2] + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        x[3] + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
        x[4] + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4]),
        x[5] + h6 * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5]),
    ), m


@register_jitable
def rk4_step(x, u, P, h):
    """One classical RK4 step of ``x_dot = F(x, u)`` with ``u`` held; ``x`` a 6-sequence, returns a 6-tuple.

    The single definition of the integrator step for the numpy path and the compiled engine.
    The sines and cosines of the stage angles ``phi + a h k`` are obtained from those at ``x``
    by :func:`shift_sincos_poly` (the stage offsets are small), so a step calls libm four times
    instead of sixteen; where an offset reaches ``SHIFT_POLY_MAX`` the step is redone with libm
    at every stage.  The result equals the textbook step to rounding (tested).
    """
    return rk4_step_t(x, u, P, h, math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4]))


@register_jitable
def rk4_step_t(x, u, P, h, s1, c1, s2, c2):
    """:func:`rk4_step` with ``sin``/``cos`` of ``phi1 = x[2]`` and ``phi2 = x[4]`` given."""
    return rk4_step3_t(x, u, u, u, P, None, h, s1, c1, s2, c2)


@register_jitable
def rk4_step3(x, u1, u2, u4, P, F, h):
    """One RK4 step with the stage forces ``u1, u2, u4`` (times ``0, h/2, h``) and friction ``F``."""
    return rk4_step3_t(x, u1, u2, u4, P, F, h, math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4]))


@register_jitable
def rk4_step3_t(x, u1, u2, u4, P, F, h, s1, c1, s2, c2):
    """:func:`rk4_step3` with ``sin``/``cos`` of the angles at ``x`` given (the polynomial stage
    shifts, redone with libm where an offset reaches ``SHIFT_POLY_MAX``, as :func:`rk4_step`)."""
    r, m = rk4_stages3(x, u1, u2, u4, P, F, h, s1, c1, s2, c2, False)
    if m < SHIFT_POLY_MAX:
        return r
    r, m = rk4_stages3(x, u1, u2, u4, P, F, h, s1, c1, s2, c2, True)
    return r
