"""The single scalar definition of the DIPC physics and of every control law.

Every function here is plain Python that numba can compile: it is decorated with
:func:`numba.extending.register_jitable`, so a call from Python runs the Python source
unchanged (the readable numpy path of :mod:`dipc.model` and :mod:`dipc.controllers`), and a
call from a ``numba.njit`` function compiles the *same* source inline (the fast path of
:mod:`dipc.engine`).  There is no second copy of any equation to drift.

Arguments
---------
x : sequence of 6 floats
    State in the paper's order ``(x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)``
    [m, m/s, rad, rad/s, rad, rad/s]; angles absolute, measured from upright, positive when
    the pendulum leans towards +x (``docs/model.md``).
P : sequence of 10 floats
    Packed plant parameters ``(m_c, m_p1, m_p2, L1, L2, r1, r2, J1, J2, g)``
    (:meth:`dipc.DIPCParams.as_array`).
cp : sequence of floats
    Packed controller parameters; the layout of each law is given in its docstring and built by
    the controller classes' ``packed()`` method.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

# Controller kinds understood by control_law (also used by dipc.engine).
KIND_NONE = 0
KIND_LQR = 1
KIND_DBSMC = 2
KIND_SMC = 3


@register_jitable
def rho_constants(P):
    """rho_1 .. rho_6 of eq. (7)."""
    mc, m1, m2, L1, r1, r2, J1, J2 = P[0], P[1], P[2], P[3], P[5], P[6], P[7], P[8]
    rho1 = mc + m1 + m2
    rho2 = m1 * r1 + m2 * L1
    rho3 = m2 * r2
    rho4 = m1 * r1 * r1 + m2 * L1 * L1 + J1
    rho5 = m2 * L1 * r2
    rho6 = m2 * r2 * r2 + J2
    return rho1, rho2, rho3, rho4, rho5, rho6


@register_jitable
def mass_entries(phi1, phi2, P):
    """Upper triangle ``(d11, d12, d13, d22, d23, d33)`` of D(phi), eq. (7).

    ``d13 = rho3 cos(phi2)``: the matrix form is right here; the scalar first equation of
    section 2 prints ``sin(phi2)`` (a typo, see ``docs/model.md``).
    """
    rho1, rho2, rho3, rho4, rho5, rho6 = rho_constants(P)
    return (
        rho1,
        rho2 * math.cos(phi1),
        rho3 * math.cos(phi2),
        rho4,
        rho5 * math.cos(phi1 - phi2),
        rho6,
    )


@register_jitable
def coriolis_entries(phi1, phi1_dot, phi2, phi2_dot, P):
    """Non-zero entries ``(c12, c13, c23, c32)`` of C(phi, phi_dot), eq. (7)."""
    _, rho2, rho3, _, rho5, _ = rho_constants(P)
    s12 = math.sin(phi1 - phi2)
    return (
        -rho2 * math.sin(phi1) * phi1_dot,
        -rho3 * math.sin(phi2) * phi2_dot,
        rho5 * s12 * phi2_dot,
        -rho5 * s12 * phi1_dot,
    )


@register_jitable
def gravity_entries(phi1, phi2, P):
    """Non-zero entries ``(G2, G3)`` of G(phi), eq. (7) (``G1 = 0``)."""
    _, rho2, rho3, _, _, _ = rho_constants(P)
    g = P[9]
    return -rho2 * g * math.sin(phi1), -rho3 * g * math.sin(phi2)


@register_jitable
def affine_terms(x, P):
    """Drift and input gain of eq. (9): ``(f0, f1, f2, g0, g1, g2)``.

    ``qdd = f + g u`` with ``f = D^{-1}(-C qd - G)`` and ``g = D^{-1} H`` (eq. 8), obtained by
    a Cholesky *solve* of the symmetric positive definite 3x3 system for both right-hand sides
    (no inverse is formed).
    """
    phi1 = x[2]
    phi1_dot = x[3]
    phi2 = x[4]
    phi2_dot = x[5]
    d11, d12, d13, d22, d23, d33 = mass_entries(phi1, phi2, P)
    c12, c13, c23, c32 = coriolis_entries(phi1, phi1_dot, phi2, phi2_dot, P)
    G2, G3 = gravity_entries(phi1, phi2, P)
    # right-hand side b = -C qd - G  (qd = (x0_dot, phi1_dot, phi2_dot); C's first column is 0)
    b1 = -(c12 * phi1_dot + c13 * phi2_dot)
    b2 = -(c23 * phi2_dot) - G2
    b3 = -(c32 * phi1_dot) - G3
    # Cholesky factor D = L L^T
    l11 = math.sqrt(d11)
    l21 = d12 / l11
    l31 = d13 / l11
    l22 = math.sqrt(d22 - l21 * l21)
    l32 = (d23 - l31 * l21) / l22
    l33 = math.sqrt(d33 - l31 * l31 - l32 * l32)
    # forward substitution L y = b, for b and for H = (1, 0, 0)
    y1 = b1 / l11
    y2 = (b2 - l21 * y1) / l22
    y3 = (b3 - l31 * y1 - l32 * y2) / l33
    h1 = 1.0 / l11
    h2 = (-l21 * h1) / l22
    h3 = (-l31 * h1 - l32 * h2) / l33
    # back substitution L^T a = y
    f2 = y3 / l33
    f1 = (y2 - l32 * f2) / l22
    f0 = (y1 - l21 * f1 - l31 * f2) / l11
    g2 = h3 / l33
    g1 = (h2 - l32 * g2) / l22
    g0 = (h1 - l21 * g1 - l31 * g2) / l11
    return f0, f1, f2, g0, g1, g2


@register_jitable
def derivative(x, u, P):
    """``x_dot = F(x, u)`` (eq. 9, paper order) as a 6-tuple (the compiled engine keeps the
    state in registers with it; ``x`` may be a tuple)."""
    f0, f1, f2, g0, g1, g2 = affine_terms(x, P)
    return x[1], f0 + g0 * u, x[3], f1 + g1 * u, x[5], f2 + g2 * u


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
        d11 * v0 * v0 + d22 * v1 * v1 + d33 * v2 * v2
        + 2.0 * (d12 * v0 * v1 + d13 * v0 * v2 + d23 * v1 * v2)
    )
    potential = P[9] * (rho2 * math.cos(x[2]) + rho3 * math.cos(x[4]))
    return kinetic + potential


# ----------------------------------------------------------------------------------------
# control laws
# ----------------------------------------------------------------------------------------


@register_jitable
def sat(v):
    """Unit saturation: ``v`` clipped to [-1, 1]."""
    if v > 1.0:
        return 1.0
    if v < -1.0:
        return -1.0
    return v


@register_jitable
def sign(v):
    """Signum with ``sign(0) = 0``."""
    if v > 0.0:
        return 1.0
    if v < 0.0:
        return -1.0
    return 0.0


@register_jitable
def switching(s, width):
    """``sat(s / width)`` for ``width > 0``; the pure ``sign(s)`` for ``width == 0``."""
    if width > 0.0:
        return sat(s / width)
    return sign(s)


@register_jitable
def guarded_inverse(g, g_min):
    """``1 / g`` with ``|g|`` floored at ``g_min`` (sign kept; ``g == 0`` counts as positive).

    For ``|g| >= g_min`` this is exactly ``1 / g``.
    """
    if abs(g) >= g_min:
        return 1.0 / g
    if g < 0.0:
        return -1.0 / g_min
    return 1.0 / g_min


# DB-SMC packed layout
DB_YD0, DB_YD1, DB_YD2, DB_C0, DB_C1, DB_C2, DB_C3, DB_C, DB_DELTA = range(9)
DB_DZ1, DB_DZ2, DB_ZU1, DB_ZU2, DB_G2MIN = range(9, 14)
DB_MODEL = 14  # 10 model parameters follow
DB_LEN = DB_MODEL + 10


@register_jitable
def dbsmc_signals(x, cp):
    """Internal signals of the DB-SMC (eq. 10-24).

    Returns ``(e0, e1, e2, s0, z_D1, s_d1, z_D2, s_d2)``.
    References are constants, so ``e_dot_i`` is the measured velocity.
    """
    e0 = x[0] - cp[DB_YD0]
    e1 = x[2] - cp[DB_YD1]
    e2 = x[4] - cp[DB_YD2]
    e0d = x[1]
    e1d = x[3]
    s0 = cp[DB_C0] * e0 + e0d  # eq. (14)
    z1 = sat(s0 / cp[DB_DZ1]) * cp[DB_ZU1]  # eq. (22)
    sd1 = cp[DB_C1] * (e1 - z1) + e1d  # eq. (21)
    z2 = sat(sd1 / cp[DB_DZ2]) * cp[DB_ZU2]  # eq. (24)
    sd2 = cp[DB_C2] * (e2 - z2) + x[5]  # eq. (23)
    return e0, e1, e2, s0, z1, sd1, z2, sd2


@register_jitable
def dbsmc_law(x, cp):
    """The DB-SMC control force of eq. (25) [N].

    ``cp`` layout: ``yd0, yd1, yd2, c0, c1, c2, c3, C, Delta, Dz1, Dz2, zu1, zu2, g2_min``
    then the controller's own 10 model parameters.  ``Delta > 0`` replaces ``sign(s_d2)`` by
    ``sat(s_d2 / Delta)``; ``Delta == 0`` is eq. (25) as printed.  ``1/g2`` is guarded by
    :func:`guarded_inverse` with ``g2_min``.
    """
    e0, e1, e2, s0, z1, sd1, z2, sd2 = dbsmc_signals(x, cp)
    f0, f1, f2, g0, g1, g2 = affine_terms(x, cp[DB_MODEL:DB_LEN])
    inv_g2 = guarded_inverse(g2, cp[DB_G2MIN])
    e2d = x[5]
    ydd2 = 0.0  # constant reference
    return inv_g2 * (
        -f2 - e2 - cp[DB_C2] * e2d + ydd2 - cp[DB_C3] * sd2 - cp[DB_C] * switching(sd2, cp[DB_DELTA])
    )


# LQR packed layout: K (6), x_ref (6)
LQR_LEN = 12


@register_jitable
def lqr_law(x, cp):
    """``u = -K (x - x_ref)``; ``cp = (K_1..K_6, xref_1..xref_6)``."""
    u = 0.0
    for i in range(6):
        u -= cp[i] * (x[i] - cp[6 + i])
    return u


# classical SMC packed layout: S (6), x_ref (6), lam, eta, phi, den_min, model (10)
SMC_S, SMC_XREF, SMC_LAM, SMC_ETA, SMC_PHI, SMC_DENMIN, SMC_MODEL = 0, 6, 12, 13, 14, 15, 16
SMC_LEN = SMC_MODEL + 10


@register_jitable
def smc_law(x, cp):
    """Classical SMC on one linear surface ``s = S (x - x_ref)``.

    ``s_dot = S F(x) + (S G(x)) u``; the law makes ``s_dot = -lam s - eta sat(s / phi)``:
    ``u = -(S F + lam s + eta sat(s/phi)) / (S G)``, with ``1/(S G)`` guarded by ``den_min``.
    """
    f0, f1, f2, g0, g1, g2 = affine_terms(x, cp[SMC_MODEL:SMC_LEN])
    s = 0.0
    for i in range(6):
        s += cp[SMC_S + i] * (x[i] - cp[SMC_XREF + i])
    sf = cp[0] * x[1] + cp[1] * f0 + cp[2] * x[3] + cp[3] * f1 + cp[4] * x[5] + cp[5] * f2
    sg = cp[1] * g0 + cp[3] * g1 + cp[5] * g2
    inv = guarded_inverse(sg, cp[SMC_DENMIN])
    return -inv * (sf + cp[SMC_LAM] * s + cp[SMC_ETA] * switching(s, cp[SMC_PHI]))


@register_jitable
def control_law(kind, cp, x):
    """Dispatch on the controller kind (``KIND_*``)."""
    if kind == KIND_LQR:
        return lqr_law(x, cp)
    if kind == KIND_DBSMC:
        return dbsmc_law(x, cp)
    if kind == KIND_SMC:
        return smc_law(x, cp)
    return 0.0
