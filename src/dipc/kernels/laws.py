"""dipc's own control laws as scalar kernels, in the form of every law: ``law(t, y, p) -> u`` [N].

``t`` [s] is the time, ``y`` what the controller sees (6 floats, the paper's state order) and ``p``
the law's parameter vector, whose layout is given by each law's ``*_`` index names and built by
its controller class's ``packed()`` method (:class:`dipc.Law`, ``docs/custom-controllers.md``).
Each law also has the engine's fast form ``law_t(t, y, p, s1, c1, s2, c2)``, which takes the sines
and cosines of ``y``'s two angles (computed once per step and shared with the RK4 step); the two
forms give the same number.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from ..params import P_RIGID
from .friction import friction_forces
from .physics import eliminate, energy, numerators, solve


@register_jitable
def no_control(t, y, p):
    """``u = 0`` (open loop)."""
    return 0.0


@register_jitable
def no_control_t(t, y, p, s1, c1, s2, c2):
    """:func:`no_control` in the engine's form."""
    return 0.0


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


#: Entries of a design model's friction in a packed vector: a flag (1.0 when the model has friction,
#: 0.0 when not), then the six coefficients ``(b0, b1, b2, cf0, cf1, cf2)`` of
#: :meth:`dipc.DIPCParams.friction`.
FRIC_LEN = 7


@register_jitable
def friction_at(cp, o):
    """The design model's friction entries ``cp[o : o + 7]`` (flag, then 6 coefficients) as a tuple.

    Read as a tuple in straight-line code, so that the compiled laws pass no array into the friction's
    branch (numba would count references to it there, on every call)."""
    return (cp[o], cp[o + 1], cp[o + 2], cp[o + 3], cp[o + 4], cp[o + 5], cp[o + 6])


@register_jitable
def design_rhs(x, el, fr):
    """The right-hand side of the design model's ``D q_ddot = b (+ H u)`` at ``x``: ``b = -C qd - G``
    of the elimination ``el`` (:func:`dipc.kernels.physics.eliminate`), plus the model's friction
    forces (:func:`dipc.kernels.friction.friction_forces`, as :func:`~dipc.kernels.physics.derivative_t`
    adds the plant's) when the flag ``fr[0]`` is set; ``fr`` is :func:`friction_at`'s tuple.
    With the flag 0 nothing is added: ``b`` is exactly the friction-free model's."""
    b1 = el[9]
    b2 = el[10]
    b3 = el[11]
    if fr[0] != 0.0:
        q0, q1, q2 = friction_forces(x[1], x[3], x[5], (fr[1], fr[2], fr[3], fr[4], fr[5], fr[6]))
        b1 += q0
        b2 += q1
        b3 += q2
    return b1, b2, b3


# DB-SMC packed layout
DB_YD0, DB_YD1, DB_YD2, DB_C0, DB_C1, DB_C2, DB_C3, DB_C, DB_DELTA = range(9)
DB_DZ1, DB_DZ2, DB_ZU1, DB_ZU2, DB_G2MIN = range(9, 14)
DB_MODEL = 14  # the P_RIGID model parameters follow
DB_IDZ1, DB_IDZ2, DB_IDELTA = (
    DB_MODEL + P_RIGID,
    DB_MODEL + P_RIGID + 1,
    DB_MODEL + P_RIGID + 2,
)  # 1/Dz1, 1/Dz2, 1/Delta (0 when Delta = 0)
DB_FRIC = DB_IDELTA + 1  # the model's friction: flag, then 6 coefficients (FRIC_LEN entries)
DB_LEN = DB_FRIC + FRIC_LEN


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
def dbsmc_law(t, x, cp):
    """The DB-SMC control force of eq. (25) [N]; see :func:`dbsmc_law_t`."""
    return dbsmc_law_t(t, x, cp, math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4]))


@register_jitable
def dbsmc_law_t(t, x, cp, s1, c1, s2, c2):
    """The DB-SMC control force of eq. (25) [N].

    ``cp`` layout: ``yd0, yd1, yd2, c0, c1, c2, c3, C, Delta, Dz1, Dz2, zu1, zu2, g2_min``, the
    controller's own 10 model parameters, then ``1/Dz1, 1/Dz2, 1/Delta``, then the model's friction
    (a flag and 6 coefficients, :func:`design_rhs`; built by :meth:`dipc.DBSMC.packed`).  ``Delta > 0`` replaces ``sign(s_d2)`` by ``sat(s_d2 / Delta)``;
    ``Delta == 0`` is eq. (25) as printed.

    The drift ``f`` is the design model's, friction included when the model has it
    (:func:`design_rhs`).  Evaluation: with ``f2 = n_f / det`` and ``g2 = n_g / det`` from the elimination of D (``det > 0``),
    ``u = (1/g2)(-f2 + w) = (w det - n_f) / n_g`` where ``w = -e2 - c2 e2_dot + yd2_ddot - c3 s_d2
    - C sw(s_d2)``: one division.  Where ``|g2| < g2_min`` the divisor ``g2`` is replaced by
    ``g2_min`` with the sign of ``g2`` (:func:`guarded_inverse`).
    """
    e0, e1, e2, s0, z1, sd1, z2, sd2 = dbsmc_signals(x, cp)
    Pm = model_at(cp, DB_MODEL)
    el = eliminate(x, Pm, s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2)
    b1, b2, b3 = design_rhs(x, el, friction_at(cp, DB_FRIC))
    nf1, nf2 = numerators(el, b1, b2, b3)
    ng1, ng2 = numerators(el, 1.0, 0.0, 0.0)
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
LQR_K, LQR_XREF = 0, 6
LQR_LEN = 12


@register_jitable
def lqr_law(t, x, cp):
    """``u = -K (x - x_ref)``; ``cp = (K_1..K_6, xref_1..xref_6)``."""
    u = 0.0
    for i in range(6):
        u -= cp[LQR_K + i] * (x[i] - cp[LQR_XREF + i])
    return u


@register_jitable
def lqr_law_t(t, x, cp, s1, c1, s2, c2):
    """:func:`lqr_law` in the engine's form (it needs no sine or cosine)."""
    return lqr_law(t, x, cp)


# classical SMC packed layout: S (6), x_ref (6), lam, eta, phi, den_min, model (10), model friction (7)
SMC_S, SMC_XREF, SMC_LAM, SMC_ETA, SMC_PHI, SMC_DENMIN, SMC_MODEL = 0, 6, 12, 13, 14, 15, 16
SMC_FRIC = SMC_MODEL + P_RIGID  # the model's friction: flag, then 6 coefficients (FRIC_LEN entries)
SMC_LEN = SMC_FRIC + FRIC_LEN


@register_jitable
def smc_law(t, x, cp):
    """Classical SMC (see :func:`smc_law_t`)."""
    return smc_law_t(t, x, cp, math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4]))


@register_jitable
def smc_law_t(t, x, cp, s1, c1, s2, c2):
    """Classical SMC on one linear surface ``s = S (x - x_ref)``.

    ``s_dot = S F(x) + (S G(x)) u``; the law makes ``s_dot = -lam s - eta sat(s / phi)``:
    ``u = -(S F + lam s + eta sat(s/phi)) / (S G)``, with ``1/(S G)`` guarded by ``den_min``.
    ``F`` is the design model's drift, friction included when the model has it (:func:`design_rhs`).
    """
    el = eliminate(x, model_at(cp, SMC_MODEL), s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2)
    b1, b2, b3 = design_rhs(x, el, friction_at(cp, SMC_FRIC))
    f0, f1, f2 = solve(el, b1, b2, b3)
    g0, g1, g2 = solve(el, 1.0, 0.0, 0.0)
    s = 0.0
    for i in range(6):
        s += cp[SMC_S + i] * (x[i] - cp[SMC_XREF + i])
    S = SMC_S
    sf = cp[S] * x[1] + cp[S + 1] * f0 + cp[S + 2] * x[3] + cp[S + 3] * f1 + cp[S + 4] * x[5] + cp[S + 5] * f2
    sg = cp[S + 1] * g0 + cp[S + 3] * g1 + cp[S + 5] * g2
    inv = guarded_inverse(sg, cp[SMC_DENMIN])
    return -inv * (sf + cp[SMC_LAM] * s + cp[SMC_ETA] * switching(s, cp[SMC_PHI]))


# MLP packed layout: L (layers), activation (0 tanh, 1 ReLU), u_scale [N], the L + 1 layer widths
# (the first 6), then for each layer its weights W (n_out x n_in, row-major) and biases b (n_out)
MLP_L, MLP_ACT, MLP_USCALE, MLP_SIZES = 0, 1, 2, 3


@register_jitable
def mlp_law(t, y, p):
    """A multilayer perceptron on what the controller sees: ``a_0 = y``, ``a_l = act(W_l a_{l-1} + b_l)``
    for the hidden layers (tanh or ReLU), a linear output layer of width 1, then
    ``u = u_scale clip(a_L, -1, 1)`` [N] (the Gym env's action and force, :class:`dipc.gym.DIPCEnv`).
    Each neuron sums ``b + W[r, 0] a[0] + W[r, 1] a[1] + ...`` in that order.  ``p``: see ``MLP_*``
    (built by :class:`dipc.controllers.MLP`)."""
    n_layers = int(p[MLP_L])
    relu = p[MLP_ACT] != 0.0
    width = 6
    for i in range(n_layers + 1):
        width = max(width, int(p[MLP_SIZES + i]))
    a = np.empty(width)
    b = np.empty(width)
    for i in range(6):
        a[i] = y[i]
    o = MLP_SIZES + n_layers + 1
    for layer in range(n_layers):
        n_in = int(p[MLP_SIZES + layer])
        n_out = int(p[MLP_SIZES + layer + 1])
        for r in range(n_out):
            s = p[o + n_out * n_in + r]
            for c in range(n_in):
                s += p[o + r * n_in + c] * a[c]
            if layer < n_layers - 1:
                s = max(s, 0.0) if relu else math.tanh(s)
            b[r] = s
        o += n_out * n_in + n_out
        a, b = b, a
    return p[MLP_USCALE] * min(1.0, max(-1.0, a[0]))


# swing-up packed layout: M (samples of the plan), dt [s], catch (0 LQR, 1 DB-SMC, 2 SMC, 3 its own), level,
# Lc (the catch's vector length), S (36: the catch's Lyapunov matrix), the catch's vector (Lc),
# then the plan at the control period: x_ref (M x 6), u_ref (M), the tracking gains K (M x 6)
SW_M, SW_DT, SW_CATCH, SW_LEVEL, SW_LC, SW_S = 0, 1, 2, 3, 4, 5
SW_HEAD = SW_S + 36


@register_jitable
def wrap_angle(a):
    """``a`` taken modulo 2 pi to ``[-pi, pi)``."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@register_jitable
def catch_distance(y, p, o):
    """``(w, w' S w)``: ``y`` with its angles modulo 2 pi, and its value of the catch's Lyapunov
    function, ``S`` the 36 entries of ``p`` from ``o`` (row-major)."""
    w = (y[0], y[1], wrap_angle(y[2]), y[3], wrap_angle(y[4]), y[5])
    v = 0.0
    for i in range(6):
        for j in range(6):
            v += w[i] * p[o + 6 * i + j] * w[j]
    return w, v


@register_jitable
def _catch(t, w, p, o, lc):
    c = p[o : o + lc]
    kind = p[SW_CATCH]
    if kind == 0.0:
        return lqr_law(t, w, c)
    if kind == 1.0:
        return dbsmc_law(t, w, c)
    return smc_law(t, w, c)


@register_jitable
def swingup_phase(t, y, p):
    """``(catching, w, k)`` of the swing-up at ``t``: whether the catch acts (from the plan's last
    sample on, or where ``w' S w <= level``), ``y`` with its angles modulo 2 pi, and the plan's
    sample ``k = floor(t / dt)``."""
    m = np.int64(p[SW_M])
    w, v = catch_distance(y, p, SW_S)
    k = np.int64(math.floor(t / p[SW_DT] + 1e-6))
    return k >= m - 1 or v <= p[SW_LEVEL], w, k


@register_jitable
def swingup_track(y, p, k):
    """The tracking force at the plan's sample ``k``: ``u_ref(k) - K_k (y - x_ref(k))`` (angle
    errors modulo 2 pi)."""
    m = np.int64(p[SW_M])
    ox = SW_HEAD + np.int64(p[SW_LC])
    ou = ox + 6 * m
    ok = ou + m
    u = p[ou + k]
    for i in range(6):
        e = y[i] - p[ox + 6 * k + i]
        if i == 2 or i == 4:
            e = wrap_angle(e)
        u -= p[ok + 6 * k + i] * e
    return u


@register_jitable
def swingup_law(t, y, p):
    """Track the plan with its time-varying LQR gains (:func:`swingup_track`) until the catch takes
    over (:func:`swingup_phase`); the catch (LQR, DB-SMC or SMC, by ``p[SW_CATCH]``) sees ``y`` with
    its angles modulo 2 pi.  ``p``: see ``SW_*`` (built by :class:`dipc.controllers.SwingUp`)."""
    catching, w, k = swingup_phase(t, y, p)
    if catching:
        return _catch(t, w, p, SW_HEAD, np.int64(p[SW_LC]))
    return swingup_track(y, p, k)


def swingup_law_with(catch):
    """:func:`swingup_law` with its own catch: ``catch(t, w, c)`` (a numba dispatcher, or a plain
    Python function for the numpy path) with ``c = p[SW_HEAD : SW_HEAD + p[SW_LC]]``, the catch's
    parameter vector (the layout of ``SW_*``, whatever ``p[SW_CATCH]`` holds)."""

    def swingup_catch(t, y, p):
        catching, w, k = swingup_phase(t, y, p)
        if catching:
            return catch(t, w, p[SW_HEAD : SW_HEAD + np.int64(p[SW_LC])])
        return swingup_track(y, p, k)

    return swingup_catch


# energy swing-up packed layout: k_e [1/J], u_pump [N], k_x [N/m], k_v [N s/m], E_up [J], level,
# S (36: the catch LQR's Lyapunov matrix), the catch LQR's vector (LQR_LEN), the model (P_RIGID)
EN_KE, EN_UPUMP, EN_KX, EN_KV, EN_EUP, EN_LEVEL, EN_S = 0, 1, 2, 3, 4, 5, 6
EN_CATCH = EN_S + 36
EN_MODEL = EN_CATCH + LQR_LEN
EN_LEN = EN_MODEL + P_RIGID


@register_jitable
def energy_law(t, y, p):
    """Energy pumping through the cart, then the LQR catch: inside ``w' S w <= level`` (``w``: ``y``
    with its angles modulo 2 pi) the catch LQR; elsewhere
    ``u = u_pump clip(k_e (E_up - E), -1, 1) sign(x0_dot) - k_x x0 - k_v x0_dot``, which raises the
    total energy ``E`` (:func:`dipc.kernels.energy` of the model) towards the upright's at rest while
    the last two terms hold the cart near the centre (``sign(0) = +1``: the first push).  ``p``: see
    ``EN_*`` (built by :class:`dipc.controllers.EnergySwingUp`)."""
    w, v = catch_distance(y, p, EN_S)
    if v <= p[EN_LEVEL]:
        u = 0.0
        for i in range(6):
            u -= p[EN_CATCH + LQR_K + i] * (w[i] - p[EN_CATCH + LQR_XREF + i])
        return u  # lqr_law of the catch's vector, read in place (p may be a tuple: no slices)
    o = EN_MODEL
    P = (p[o], p[o + 1], p[o + 2], p[o + 3], p[o + 4], p[o + 5], p[o + 6], p[o + 7], p[o + 8], p[o + 9])
    e = energy(y, P)
    gain = min(1.0, max(-1.0, p[EN_KE] * (p[EN_EUP] - e)))
    direction = 1.0 if y[1] >= 0.0 else -1.0
    return p[EN_UPUMP] * gain * direction - p[EN_KX] * y[0] - p[EN_KV] * y[1]
