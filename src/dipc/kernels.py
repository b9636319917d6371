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
    g = P[9]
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
def _eliminate(x, P, s1, c1, s2, c2, s12, c12):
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
def _numerators(el, h1, h2, h3):
    """``(n1, n2)`` with ``(a1, a2) = (n1, n2) / det S`` for ``D a = (h1, h2, h3)``."""
    e2, e3, s22, s23, s33 = el[3], el[4], el[5], el[6], el[7]
    r2 = h2 - e2 * h1
    r3 = h3 - e3 * h1
    return s33 * r2 - s23 * r3, s22 * r3 - s23 * r2


@register_jitable
def _solve(el, h1, h2, h3):
    """Solve ``D a = (h1, h2, h3)`` with the elimination ``el`` of :func:`_eliminate`."""
    n1, n2 = _numerators(el, h1, h2, h3)
    a1 = n1 * el[8]
    a2 = n2 * el[8]
    a0 = (h1 - el[0] * a1 - el[1] * a2) * el[2]
    return a0, a1, a2


@register_jitable
def affine_terms_t(x, P, s1, c1, s2, c2, s12, c12):
    """:func:`affine_terms` with the trigonometric functions of the angles given (see :func:`trig`)."""
    el = _eliminate(x, P, s1, c1, s2, c2, s12, c12)
    f0, f1, f2 = _solve(el, el[9], el[10], el[11])
    g0, g1, g2 = _solve(el, 1.0, 0.0, 0.0)
    return f0, f1, f2, g0, g1, g2


@register_jitable
def derivative_t(x, u, P, s1, c1, s2, c2, s12, c12):
    """``x_dot`` with the trigonometric functions given: one solve ``D q_ddot = b + H u``."""
    el = _eliminate(x, P, s1, c1, s2, c2, s12, c12)
    a0, a1, a2 = _solve(el, el[9] + u, el[10], el[11])
    return x[1], a0, x[3], a1, x[5], a2


@register_jitable
def derivative(x, u, P):
    """``x_dot = F(x, u)`` (eq. 9, paper order) as a 6-tuple, from one solve
    ``D q_ddot = -C qd - G + H u`` (``x`` may be a tuple; the compiled engine keeps it in registers)."""
    s1, c1, s2, c2, s12, c12 = trig(x[2], x[4])
    return derivative_t(x, u, P, s1, c1, s2, c2, s12, c12)


@register_jitable
def state_derivative(x, u, P, out):
    """Write ``x_dot = F(x, u)`` (eq. 9, paper order) into ``out`` (length 6) and return it."""
    out[0], out[1], out[2], out[3], out[4], out[5] = derivative(x, u, P)
    return out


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
def _derivative_at(x, u, P, s1, c1, s2, c2):
    return derivative_t(x, u, P, s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2)


@register_jitable
def _stage_trig(s, c, phi, d, exact):
    """sin/cos of the stage angle ``phi = a + d``: libm (``exact``) or :func:`shift_sincos_poly`."""
    if exact:
        return math.sin(phi), math.cos(phi)
    return shift_sincos_poly(s, c, d)


@register_jitable
def rk4_stages(x, u, P, h, s1, c1, s2, c2, exact):
    """One classical RK4 step and the largest stage offset of the angles.

    Returns ``(x_next, m)`` with ``m = max |a h k_i|`` over the six angle offsets of stages 2-4.
    With ``exact`` the stage sines and cosines come from libm (the textbook step); otherwise from
    those at ``x`` by :func:`shift_sincos_poly`, which is accurate to rounding only when
    ``m < SHIFT_POLY_MAX`` (:func:`rk4_step_t` checks it; the batch engine's SIMD lanes redo a
    step exactly where it fails).
    """
    hh = 0.5 * h
    k1 = _derivative_at(x, u, P, s1, c1, s2, c2)
    d1 = hh * k1[2]
    d2 = hh * k1[4]
    m = max(abs(d1), abs(d2))
    t = (x[0] + hh * k1[0], x[1] + hh * k1[1], x[2] + d1, x[3] + hh * k1[3], x[4] + d2, x[5] + hh * k1[5])
    a1, b1 = _stage_trig(s1, c1, t[2], d1, exact)
    a2, b2 = _stage_trig(s2, c2, t[4], d2, exact)
    k2 = _derivative_at(t, u, P, a1, b1, a2, b2)
    d1 = hh * k2[2]
    d2 = hh * k2[4]
    m = max(m, max(abs(d1), abs(d2)))
    t = (x[0] + hh * k2[0], x[1] + hh * k2[1], x[2] + d1, x[3] + hh * k2[3], x[4] + d2, x[5] + hh * k2[5])
    a1, b1 = _stage_trig(s1, c1, t[2], d1, exact)
    a2, b2 = _stage_trig(s2, c2, t[4], d2, exact)
    k3 = _derivative_at(t, u, P, a1, b1, a2, b2)
    d1 = h * k3[2]
    d2 = h * k3[4]
    m = max(m, max(abs(d1), abs(d2)))
    t = (x[0] + h * k3[0], x[1] + h * k3[1], x[2] + d1, x[3] + h * k3[3], x[4] + d2, x[5] + h * k3[5])
    a1, b1 = _stage_trig(s1, c1, t[2], d1, exact)
    a2, b2 = _stage_trig(s2, c2, t[4], d2, exact)
    k4 = _derivative_at(t, u, P, a1, b1, a2, b2)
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
    r, m = rk4_stages(x, u, P, h, s1, c1, s2, c2, False)
    if m < SHIFT_POLY_MAX:
        return r
    r, m = rk4_stages(x, u, P, h, s1, c1, s2, c2, True)
    return r


#: A pendulum beyond this angle from upright [rad] counts as fallen.
FALL_ANGLE = math.pi / 2


@register_jitable
def failure_code(x, track_limit):
    """The simulator's failure check of a state: 0 ok, 1 a pendulum beyond ``FALL_ANGLE``,
    2 the cart beyond ``track_limit`` (``<= 0``: no track limit), 3 non-finite."""
    # a sum of finite doubles of this size is finite; any NaN or inf makes it non-finite
    if not math.isfinite(x[0] + x[1] + x[2] + x[3] + x[4] + x[5]):
        return 3
    if abs(x[2]) > FALL_ANGLE or abs(x[4]) > FALL_ANGLE:
        return 1
    if track_limit > 0.0 and abs(x[0]) > track_limit:
        return 2
    return 0


@register_jitable
def saturate(u, u_max):
    """``u`` clipped to ``[-u_max, u_max]``; ``u_max <= 0`` means no saturation."""
    if u_max > 0.0:
        if u > u_max:
            return u_max
        if u < -u_max:
            return -u_max
    return u


@register_jitable
def energy(x, P):
    """Total mechanical energy ``T + V`` [J]; ``V = 0`` with both pivots' heights as reference."""
    d11, d12, d13, d22, d23, d33 = mass_entries(x[2], x[4], P)
    _, rho2, rho3, _, _, _ = rho_constants(P)
    v0, v1, v2 = x[1], x[3], x[5]
    kinetic = 0.5 * (
        d11 * v0 * v0 + d22 * v1 * v1 + d33 * v2 * v2 + 2.0 * (d12 * v0 * v1 + d13 * v0 * v2 + d23 * v1 * v2)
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


@register_jitable
def model_at(cp, o):
    """The 10 packed plant parameters ``cp[o : o + 10]`` as a tuple (a controller's design model;
    works for arrays and tuples alike)."""
    return (cp[o], cp[o + 1], cp[o + 2], cp[o + 3], cp[o + 4], cp[o + 5], cp[o + 6], cp[o + 7], cp[o + 8], cp[o + 9])


# DB-SMC packed layout
DB_YD0, DB_YD1, DB_YD2, DB_C0, DB_C1, DB_C2, DB_C3, DB_C, DB_DELTA = range(9)
DB_DZ1, DB_DZ2, DB_ZU1, DB_ZU2, DB_G2MIN = range(9, 14)
DB_MODEL = 14  # 10 model parameters follow
DB_IDZ1, DB_IDZ2, DB_IDELTA = 24, 25, 26  # 1/Dz1, 1/Dz2, 1/Delta (0 when Delta = 0)
DB_LEN = 27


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
    z1 = sat(s0 * cp[DB_IDZ1]) * cp[DB_ZU1]  # eq. (22): sat(s0 / Dz1) zu1
    sd1 = cp[DB_C1] * (e1 - z1) + e1d  # eq. (21)
    z2 = sat(sd1 * cp[DB_IDZ2]) * cp[DB_ZU2]  # eq. (24): sat(s_d1 / Dz2) zu2
    sd2 = cp[DB_C2] * (e2 - z2) + x[5]  # eq. (23)
    return e0, e1, e2, s0, z1, sd1, z2, sd2


@register_jitable
def dbsmc_law(x, cp):
    """The DB-SMC control force of eq. (25) [N]; see :func:`dbsmc_law_t`."""
    return dbsmc_law_t(x, cp, math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4]))


@register_jitable
def dbsmc_law_t(x, cp, s1, c1, s2, c2):
    """The DB-SMC control force of eq. (25) [N].

    ``cp`` layout: ``yd0, yd1, yd2, c0, c1, c2, c3, C, Delta, Dz1, Dz2, zu1, zu2, g2_min``, the
    controller's own 10 model parameters, then ``1/Dz1, 1/Dz2, 1/Delta`` (built by
    :meth:`dipc.DBSMC.packed`).  ``Delta > 0`` replaces ``sign(s_d2)`` by ``sat(s_d2 / Delta)``;
    ``Delta == 0`` is eq. (25) as printed.

    Evaluation: with ``f2 = n_f / det`` and ``g2 = n_g / det`` from the elimination of D (``det > 0``),
    ``u = (1/g2)(-f2 + w) = (w det - n_f) / n_g`` where ``w = -e2 - c2 e2_dot + yd2_ddot - c3 s_d2
    - C sw(s_d2)``: one division.  Where ``|g2| < g2_min`` the divisor ``g2`` is replaced by
    ``g2_min`` with the sign of ``g2`` (:func:`guarded_inverse`).
    """
    e0, e1, e2, s0, z1, sd1, z2, sd2 = dbsmc_signals(x, cp)
    Pm = model_at(cp, DB_MODEL)
    el = _eliminate(x, Pm, s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2)
    nf1, nf2 = _numerators(el, el[9], el[10], el[11])
    ng1, ng2 = _numerators(el, 1.0, 0.0, 0.0)
    det = el[12]
    if cp[DB_DELTA] > 0.0:
        sw = sat(sd2 * cp[DB_IDELTA])
    else:
        sw = sign(sd2)
    ydd2 = 0.0  # constant reference
    w = -e2 - cp[DB_C2] * x[5] + ydd2 - cp[DB_C3] * sd2 - cp[DB_C] * sw
    g2_min = cp[DB_G2MIN]
    if abs(ng2) >= g2_min * det:
        return (w * det - nf2) / ng2
    return guarded_inverse(ng2 * el[8], g2_min) * (w - nf2 * el[8])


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
    """Classical SMC (see :func:`smc_law_t`)."""
    return smc_law_t(x, cp, math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4]))


@register_jitable
def smc_law_t(x, cp, s1, c1, s2, c2):
    """Classical SMC on one linear surface ``s = S (x - x_ref)``.

    ``s_dot = S F(x) + (S G(x)) u``; the law makes ``s_dot = -lam s - eta sat(s / phi)``:
    ``u = -(S F + lam s + eta sat(s/phi)) / (S G)``, with ``1/(S G)`` guarded by ``den_min``.
    """
    f0, f1, f2, g0, g1, g2 = affine_terms_t(
        x, model_at(cp, SMC_MODEL), s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2
    )
    s = 0.0
    for i in range(6):
        s += cp[SMC_S + i] * (x[i] - cp[SMC_XREF + i])
    sf = cp[0] * x[1] + cp[1] * f0 + cp[2] * x[3] + cp[3] * f1 + cp[4] * x[5] + cp[5] * f2
    sg = cp[1] * g0 + cp[3] * g1 + cp[5] * g2
    inv = guarded_inverse(sg, cp[SMC_DENMIN])
    return -inv * (sf + cp[SMC_LAM] * s + cp[SMC_ETA] * switching(s, cp[SMC_PHI]))


#: The longest packed vector of any law (the batch engine's lanes hold this many entries per run).
CP_MAX = max(DB_LEN, LQR_LEN, SMC_LEN)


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


@register_jitable
def control_law_t(kind, cp, x, s1, c1, s2, c2):
    """:func:`control_law` with ``sin``/``cos`` of the two angles given (shared with the RK4 step)."""
    if kind == KIND_LQR:
        return lqr_law(x, cp)
    if kind == KIND_DBSMC:
        return dbsmc_law_t(x, cp, s1, c1, s2, c2)
    if kind == KIND_SMC:
        return smc_law_t(x, cp, s1, c1, s2, c2)
    return 0.0
