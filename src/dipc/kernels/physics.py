"""The DIPC plant (paper eq. 7-9) as scalar kernels: D, C, G, the affine form and ``x_dot = F(x, u)``.

Plain Python that numba compiles (:func:`numba.extending.register_jitable`): the numpy path calls
the Python source, the compiled engine inlines the same source.  ``P`` is the packed parameter
vector of :meth:`dipc.DIPCParams.as_array`, indexed by the names ``P_*`` of :mod:`dipc.params`.
``F`` is the plant's friction, ``None`` (none: the paper's plant) or the six coefficients of
:meth:`dipc.DIPCParams.friction` (:mod:`dipc.kernels.friction`).  ``F is None`` is decided when numba
compiles a function (it prunes the friction's branch), so the frictionless code is what it was.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

from .. import params as _params
from ..params import P_G
from .friction import friction_forces

__all__ = [
    "rho_constants",
    "params_tuple",
    "trig",
    "mass_entries_t",
    "coriolis_entries_t",
    "gravity_entries_t",
    "mass_entries",
    "coriolis_entries",
    "gravity_entries",
    "affine_terms",
    "eliminate",
    "numerators",
    "solve",
    "affine_terms_t",
    "derivative_t",
    "derivative",
    "derivative_f",
    "state_derivative",
    "energy",
]


#: rho_1 .. rho_6 of eq. (7) from the packed parameters (the one definition, in :mod:`dipc.params`).
rho_constants = register_jitable(_params.rho_constants)

if _params.P_RIGID != 10:  # params_tuple spells the entries out
    raise ImportError(f"params_tuple expects 10 rigid-body parameters, dipc.params.P_RIGID is {_params.P_RIGID}")


@register_jitable
def params_tuple(P):
    """The packed rigid-body parameters ``P`` (:meth:`dipc.DIPCParams.as_array`) as a tuple, the same
    numbers.  A compiled loop that passes the tuple to the kernels holds values it cannot change,
    so LLVM may compute what depends on them alone (rho_1 .. rho_6 of eq. (7), ``1 / d11``) once,
    before the loop; an array's entries it must read again in every RK4 stage, since a store to
    another array might have changed them (``docs/performance.md``)."""
    return (P[0], P[1], P[2], P[3], P[4], P[5], P[6], P[7], P[8], P[9])


@register_jitable
def trig(phi1, phi2):
    """``(sin phi1, cos phi1, sin phi2, cos phi2, sin(phi1 - phi2), cos(phi1 - phi2))``.

    The difference angle comes from the angle-sum identities (four libm calls, not six).
    """
    s1 = math.sin(phi1)
    c1 = math.cos(phi1)
    s2 = math.sin(phi2)
    c2 = math.cos(phi2)
    return s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2


@register_jitable
def mass_entries_t(c1, c2, c12, P):
    """Upper triangle of D from the cosines (see :func:`mass_entries`)."""
    rho1, rho2, rho3, rho4, rho5, rho6 = rho_constants(P)
    return rho1, rho2 * c1, rho3 * c2, rho4, rho5 * c12, rho6


@register_jitable
def coriolis_entries_t(s1, s2, s12, phi1_dot, phi2_dot, P):
    """Non-zero entries of C from the sines (see :func:`coriolis_entries`)."""
    _, rho2, rho3, _, rho5, _ = rho_constants(P)
    return -rho2 * s1 * phi1_dot, -rho3 * s2 * phi2_dot, rho5 * s12 * phi2_dot, -rho5 * s12 * phi1_dot


@register_jitable
def gravity_entries_t(s1, s2, P):
    """Non-zero entries of G from the sines (see :func:`gravity_entries`)."""
    _, rho2, rho3, _, _, _ = rho_constants(P)
    g = P[P_G]
    return -rho2 * g * s1, -rho3 * g * s2


@register_jitable
def mass_entries(phi1, phi2, P):
    """Upper triangle ``(d11, d12, d13, d22, d23, d33)`` of D(phi), eq. (7).

    ``d13 = rho3 cos(phi2)``: the matrix form is right here; the scalar first equation of
    section 2 prints ``sin(phi2)`` (a typo, see ``docs/model.md``).
    """
    s1, c1, s2, c2, s12, c12 = trig(phi1, phi2)
    return mass_entries_t(c1, c2, c12, P)


@register_jitable
def coriolis_entries(phi1, phi1_dot, phi2, phi2_dot, P):
    """Non-zero entries ``(c12, c13, c23, c32)`` of C(phi, phi_dot), eq. (7)."""
    s1, c1, s2, c2, s12, c12 = trig(phi1, phi2)
    return coriolis_entries_t(s1, s2, s12, phi1_dot, phi2_dot, P)


@register_jitable
def gravity_entries(phi1, phi2, P):
    """Non-zero entries ``(G2, G3)`` of G(phi), eq. (7) (``G1 = 0``)."""
    s1, c1, s2, c2, s12, c12 = trig(phi1, phi2)
    return gravity_entries_t(s1, s2, P)


@register_jitable
def affine_terms(x, P):
    """Drift and input gain of eq. (9): ``(f0, f1, f2, g0, g1, g2)``.

    ``qdd = f + g u`` with ``f = D^{-1}(-C qd - G)`` and ``g = D^{-1} H`` (eq. 8), obtained by
    Gaussian elimination for both right-hand sides at once (no inverse is formed): ``x0_ddot``
    is eliminated with the pivot ``d11 = rho1`` (a constant), which leaves the 2x2 Schur
    complement system of the two angles, solved by elimination with one division by its
    determinant; back substitution gives ``x0_ddot``.  This keeps a single division on the
    state-dependent critical path (the engine's speed) and is exact to rounding for the
    symmetric positive definite D (tested against LAPACK and SymPy).
    """
    s1, c1, s2, c2, s12, c12 = trig(x[2], x[4])
    return affine_terms_t(x, P, s1, c1, s2, c2, s12, c12)


@register_jitable
def eliminate(x, P, s1, c1, s2, c2, s12, c12):
    """D, the right-hand side ``b = -C qd - G`` and the elimination of ``x0_ddot`` (pivot ``d11``).

    Returns ``(d12, d13, inv11, e2, e3, s22, s23, s33, idet, b1, b2, b3, det)`` with ``S`` the 2x2
    Schur complement of ``d11`` in D, ``det = det S > 0`` and ``idet = 1 / det``.
    """
    phi1_dot = x[3]
    phi2_dot = x[5]
    d11, d12, d13, d22, d23, d33 = mass_entries_t(c1, c2, c12, P)
    k12, k13, k23, k32 = coriolis_entries_t(s1, s2, s12, phi1_dot, phi2_dot, P)
    G2, G3 = gravity_entries_t(s1, s2, P)
    # b = -C qd - G  (qd = (x0_dot, phi1_dot, phi2_dot); C's first column is 0)
    b1 = -(k12 * phi1_dot + k13 * phi2_dot)
    b2 = -(k23 * phi2_dot) - G2
    b3 = -(k32 * phi1_dot) - G3
    inv11 = 1.0 / d11
    e2 = d12 * inv11
    e3 = d13 * inv11
    s22 = d22 - e2 * d12
    s23 = d23 - e2 * d13
    s33 = d33 - e3 * d13
    det = s22 * s33 - s23 * s23
    idet = 1.0 / det
    return d12, d13, inv11, e2, e3, s22, s23, s33, idet, b1, b2, b3, det


@register_jitable
def numerators(el, h1, h2, h3):
    """``(n1, n2)`` with ``(a1, a2) = (n1, n2) / det S`` for ``D a = (h1, h2, h3)``."""
    e2, e3, s22, s23, s33 = el[3], el[4], el[5], el[6], el[7]
    r2 = h2 - e2 * h1
    r3 = h3 - e3 * h1
    return s33 * r2 - s23 * r3, s22 * r3 - s23 * r2


@register_jitable
def solve(el, h1, h2, h3):
    """Solve ``D a = (h1, h2, h3)`` with the elimination ``el`` of :func:`eliminate`."""
    n1, n2 = numerators(el, h1, h2, h3)
    a1 = n1 * el[8]
    a2 = n2 * el[8]
    a0 = (h1 - el[0] * a1 - el[1] * a2) * el[2]
    return a0, a1, a2


@register_jitable
def affine_terms_t(x, P, s1, c1, s2, c2, s12, c12):
    """:func:`affine_terms` with the trigonometric functions of the angles given (see :func:`trig`)."""
    el = eliminate(x, P, s1, c1, s2, c2, s12, c12)
    f0, f1, f2 = solve(el, el[9], el[10], el[11])
    g0, g1, g2 = solve(el, 1.0, 0.0, 0.0)
    return f0, f1, f2, g0, g1, g2


@register_jitable
def derivative_t(x, u, P, s1, c1, s2, c2, s12, c12, F):
    """``x_dot`` with the trigonometric functions given: one solve ``D q_ddot = b + H u + Q_f``
    (``Q_f``: the friction's generalized forces, :func:`dipc.kernels.friction.friction_forces`;
    none when ``F is None``)."""
    el = eliminate(x, P, s1, c1, s2, c2, s12, c12)
    h1 = el[9] + u
    h2 = el[10]
    h3 = el[11]
    if F is not None:
        q0, q1, q2 = friction_forces(x[1], x[3], x[5], F)
        h1 += q0
        h2 += q1
        h3 += q2
    a0, a1, a2 = solve(el, h1, h2, h3)
    return x[1], a0, x[3], a1, x[5], a2


@register_jitable
def derivative(x, u, P):
    """``x_dot = F(x, u)`` (eq. 9, paper order) of the frictionless plant as a 6-tuple, from one solve
    ``D q_ddot = -C qd - G + H u`` (``x`` may be a tuple; the compiled engine keeps it in registers)."""
    s1, c1, s2, c2, s12, c12 = trig(x[2], x[4])
    return derivative_t(x, u, P, s1, c1, s2, c2, s12, c12, None)


@register_jitable
def derivative_f(x, u, P, F):
    """:func:`derivative` with the friction ``F`` (``None``: none)."""
    s1, c1, s2, c2, s12, c12 = trig(x[2], x[4])
    return derivative_t(x, u, P, s1, c1, s2, c2, s12, c12, F)


@register_jitable
def state_derivative(x, u, P, out):
    """Write ``x_dot = F(x, u)`` (eq. 9, paper order) into ``out`` (length 6) and return it."""
    out[0], out[1], out[2], out[3], out[4], out[5] = derivative(x, u, P)
    return out


@register_jitable
def energy(x, P):
    """Total mechanical energy ``T + V`` [J]; ``V = 0`` with both pivots' heights as reference."""
    d11, d12, d13, d22, d23, d33 = mass_entries(x[2], x[4], P)
    _, rho2, rho3, _, _, _ = rho_constants(P)
    v0, v1, v2 = x[1], x[3], x[5]
    kinetic = 0.5 * (
        d11 * v0 * v0 + d22 * v1 * v1 + d33 * v2 * v2 + 2.0 * (d12 * v0 * v1 + d13 * v0 * v2 + d23 * v1 * v2)
    )
    potential = P[P_G] * (rho2 * math.cos(x[2]) + rho3 * math.cos(x[4]))
    return kinetic + potential
