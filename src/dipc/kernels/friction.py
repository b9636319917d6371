"""Friction of the cart and of the two joints: the single definition of its generalized forces.

A scalar kernel (``numba.extending.register_jitable``) like those of :mod:`dipc.kernels`: the numpy
model (:mod:`dipc.model`) calls it as Python, the compiled engine inlines the same source.  The
derivation is in ``docs/model.md`` (section 6).  The coefficients ``F = (b0, b1, b2, cf0, cf1, cf2)``
are :meth:`dipc.DIPCParams.friction` (a 6-sequence).

Each friction acts on its joint's *relative* rate: the cart on ``x0_dot``, joint 1 (cart to
link 1; the cart does not rotate) on ``phi1_dot``, joint 2 (link 1 to link 2) on
``w = phi2_dot - phi1_dot``, its torque acting on link 2 and, equal and opposite, on link 1.
Coulomb friction is regularised as ``cf v / sqrt(v^2 + v_s^2)`` (smooth, odd, slope ``cf / v_s``
at rest, ``0.995 cf`` at ``|v| = 10 v_s``), with ``v_s`` = :data:`dipc.params.COULOMB_V0` for the
cart and :data:`dipc.params.COULOMB_W` for the joints.  A square root and a division, not
``tanh``: no libm call.  A Coulomb term whose coefficient is 0 is skipped, which leaves every sum
bit for bit as it is (tested), so a viscous-only plant costs no square roots.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

from ..params import COULOMB_V0, COULOMB_W

__all__ = ["friction_torques", "friction_forces", "dissipated_power", "coulomb"]


@register_jitable
def coulomb(cf, v, vs):
    """Regularised Coulomb friction ``cf v / sqrt(v^2 + vs^2)`` (``0`` when ``cf == 0``)."""
    return cf * v / math.sqrt(v * v + vs * vs)


@register_jitable
def friction_torques(v0, w1, w2, F):
    """``(F0, T1, T2)``: the friction of the cart [N] and of joints 1 and 2 [N m], each with the
    sign of its own relative rate (``x0_dot``, ``phi1_dot``, ``phi2_dot - phi1_dot``)."""
    w = w2 - w1
    F0 = F[0] * v0
    T1 = F[1] * w1
    T2 = F[2] * w
    # a Coulomb term with a zero coefficient is skipped (it would add 0 * v / sqrt(...), a signed
    # zero, which leaves the sum as it is): viscous-only plants save the square roots and divisions
    if F[3] != 0.0:
        F0 += coulomb(F[3], v0, COULOMB_V0)
    if F[4] != 0.0:
        T1 += coulomb(F[4], w1, COULOMB_W)
    if F[5] != 0.0:
        T2 += coulomb(F[5], w, COULOMB_W)
    return F0, T1, T2


@register_jitable
def friction_forces(v0, w1, w2, F):
    """Generalized friction forces ``(Q0, Q1, Q2)`` on ``(x0, phi1, phi2)`` at the rates
    ``(x0_dot, phi1_dot, phi2_dot)``: ``Q = (-F0, T2 - T1, -T2)`` (``docs/model.md``, section 6)."""
    F0, T1, T2 = friction_torques(v0, w1, w2, F)
    return -F0, T2 - T1, -T2


@register_jitable
def dissipated_power(v0, w1, w2, F):
    """Power the friction takes out of the system, ``-Q . q_dot = F0 v0 + T1 w1 + T2 (w2 - w1) >= 0`` [W]."""
    F0, T1, T2 = friction_torques(v0, w1, w2, F)
    return F0 * v0 + T1 * w1 + T2 * (w2 - w1)
