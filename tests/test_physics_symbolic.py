"""Independent check of the plant: a Lagrangian derivation from first principles with SymPy.

Nothing here is taken from dipc: the geometry (docs/model.md, section "Geometry") is written
down, the kinetic energy of the cart and of both links (translation of each centre of mass plus
rotation about it, J centroidal), the potential energy, and the Euler-Lagrange equations with
the force u acting on x0 only.  The result is lambdified and compared with dipc's mass matrix,
bias terms, accelerations, affine form (both the LAPACK path of dipc.model and the elimination path
of dipc.kernels) and energy, over random states, inputs and random parameter sets.

Any wrong sign, a sin/cos swap (such as the paper's ``sin(phi2)`` in its first scalar equation),
a wrong rho or a J about the wrong point makes these comparisons fail.

Friction is derived the same way: the viscous part as ``-dR/dq_dot`` of the Rayleigh function of
the *relative* joint rates, the Coulomb part from the virtual work of each joint torque across its
joint (``docs/model.md``, section 6), and compared with ``dipc.model.friction_vector`` and with
the accelerations of a plant with friction.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import dipc
from dipc import kernels

N_POINTS = 240
#: Relative tolerance: |a - b| <= TOL * (1 + |b|) entrywise.
TOL = 1e-10

PARAM_ORDER = ("m_c", "m_p1", "m_p2", "L1", "L2", "r1", "r2", "J1", "J2", "g")


@pytest.fixture(scope="module")
def lagrange():
    """Derive D(q), the bias h(q, qd) (so that D qdd + h = H u) and E(q, qd), lambdified."""
    t = sp.symbols("t")
    m_c, m_p1, m_p2, L1, L2, r1, r2, J1, J2, g = sp.symbols(" ".join(PARAM_ORDER), positive=True)
    x0 = sp.Function("x0")(t)
    p1 = sp.Function("phi1")(t)
    p2 = sp.Function("phi2")(t)
    q = [x0, p1, p2]
    qd = [sp.diff(v, t) for v in q]
    qdd = [sp.diff(v, t, 2) for v in q]

    # geometry: absolute angles from the upward vertical, positive towards +x
    c1 = sp.Matrix([x0 + r1 * sp.sin(p1), r1 * sp.cos(p1)])  # COM of link 1
    j2 = sp.Matrix([x0 + L1 * sp.sin(p1), L1 * sp.cos(p1)])  # joint 2
    c2 = j2 + sp.Matrix([r2 * sp.sin(p2), r2 * sp.cos(p2)])  # COM of link 2
    v1 = c1.diff(t)
    v2 = c2.diff(t)
    T = (
        sp.Rational(1, 2) * m_c * qd[0] ** 2
        + sp.Rational(1, 2) * m_p1 * (v1.T * v1)[0]
        + sp.Rational(1, 2) * J1 * qd[1] ** 2
        + sp.Rational(1, 2) * m_p2 * (v2.T * v2)[0]
        + sp.Rational(1, 2) * J2 * qd[2] ** 2
    )
    V = g * (m_p1 * c1[1] + m_p2 * c2[1])
    L = T - V
    eqs = [sp.diff(sp.diff(L, qd[i]), t) - sp.diff(L, q[i]) for i in range(3)]  # = Q_i = (u, 0, 0)

    # replace the time functions by plain symbols
    X, XD, P1, P1D, P2, P2D = sp.symbols("X XD P1 P1D P2 P2D")
    A0, A1, A2 = sp.symbols("A0 A1 A2")
    subs = {qdd[0]: A0, qdd[1]: A1, qdd[2]: A2}
    subs2 = {qd[0]: XD, qd[1]: P1D, qd[2]: P2D}
    subs3 = {x0: X, p1: P1, p2: P2}

    def plain(expr):
        return sp.expand(expr.subs(subs).subs(subs2).subs(subs3))

    eqs = [plain(e) for e in eqs]
    acc = [A0, A1, A2]
    D = sp.Matrix(3, 3, lambda i, j: sp.simplify(sp.diff(eqs[i], acc[j])))
    h = sp.Matrix([sp.simplify(eqs[i] - sum(D[i, j] * acc[j] for j in range(3))) for i in range(3)])
    E = plain(T + V)
    # sanity of the derivation itself: the equations are linear in the accelerations
    for i in range(3):
        for j in range(3):
            assert sp.diff(D[i, j], A0) == 0 and sp.diff(D[i, j], A1) == 0 and sp.diff(D[i, j], A2) == 0

    pars = (m_c, m_p1, m_p2, L1, L2, r1, r2, J1, J2, g)
    args = (X, XD, P1, P1D, P2, P2D) + pars
    Qf = _friction_symbolic(XD, P1D, P2D)
    return {
        "D": sp.lambdify(args, D, "numpy"),
        "h": sp.lambdify(args, h, "numpy"),
        "E": sp.lambdify(args, E, "numpy"),
        "Q": sp.lambdify((XD, P1D, P2D, *FRICTION_SYMBOLS), Qf, "numpy"),
        "D_expr": D,
    }


FRICTION_ORDER = ("b0", "b1", "b2", "cf0", "cf1", "cf2")
FRICTION_SYMBOLS = sp.symbols(" ".join(FRICTION_ORDER), nonnegative=True)
#: Regularisation velocities (the documented constants of docs/model.md, section 6).
V_S0, V_S = 0.01, 0.02


def _friction_symbolic(XD, P1D, P2D):
    """Generalized friction forces: Rayleigh ``-dR/dq_dot`` (viscous) plus the virtual work of the
    regularised Coulomb torque of each joint across its *relative* rate (x0_dot; phi1_dot, the cart
    does not rotate; phi2_dot - phi1_dot)."""
    b0, b1, b2, cf0, cf1, cf2 = FRICTION_SYMBOLS
    qd = (XD, P1D, P2D)
    rel = (XD, P1D, P2D - P1D)  # the joints' relative rates
    R = sp.Rational(1, 2) * (b0 * rel[0] ** 2 + b1 * rel[1] ** 2 + b2 * rel[2] ** 2)
    coulomb = [cf * w / sp.sqrt(w**2 + vs**2) for cf, w, vs in zip((cf0, cf1, cf2), rel, (V_S0, V_S, V_S))]
    # virtual work of the Coulomb torques: sum_j -coulomb_j * d(rel_j)/d(qd_i) * delta q_i
    return sp.Matrix(
        [-sp.diff(R, qd[i]) - sum(coulomb[j] * sp.diff(rel[j], qd[i]) for j in range(3)) for i in range(3)]
    )


def _points(rng, make_params, make_state):
    for _ in range(N_POINTS):
        p = make_params(rng)
        x = make_state(rng, angle=np.pi, rate=6.0)
        u = rng.uniform(-50.0, 50.0)
        yield p, x, u


def _args(x, p):
    return (*x, *(getattr(p, n) for n in PARAM_ORDER))


def _close(a, b, what):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    err = np.max(np.abs(a - b) / (1.0 + np.abs(b)))
    assert err <= TOL, f"{what}: scaled error {err:.3e}\n dipc={a}\n sympy={b}"


def _reference_qdd(lagrange, x, u, p):
    D = np.array(lagrange["D"](*_args(x, p)), dtype=float)
    h = np.array(lagrange["h"](*_args(x, p)), dtype=float).reshape(3)
    rhs_u = np.array([u, 0.0, 0.0])
    qdd = np.linalg.solve(D, rhs_u - h)
    f = np.linalg.solve(D, -h)
    gvec = np.linalg.solve(D, np.array([1.0, 0.0, 0.0]))
    return D, h, qdd, f, gvec


def test_derivation_matches_paper_structure(lagrange):
    """The symbolic D has the structure of the paper's eq. (7) with cos(phi2) in D13 (not sin)."""
    D = lagrange["D_expr"]
    P1, P2 = sp.symbols("P1 P2")
    m_p1, m_p2, L1, r1, r2, J1 = sp.symbols("m_p1 m_p2 L1 r1 r2 J1", positive=True)
    assert sp.simplify(D[0, 2] - m_p2 * r2 * sp.cos(P2)) == 0
    assert sp.simplify(D[0, 1] - (m_p1 * r1 + m_p2 * L1) * sp.cos(P1)) == 0
    assert sp.simplify(D[1, 1] - (m_p1 * r1**2 + m_p2 * L1**2 + J1)) == 0
    assert sp.simplify(D[1, 2] - m_p2 * L1 * r2 * sp.cos(P1 - P2)) == 0
    assert sp.simplify(D - D.T) == sp.zeros(3, 3)


def test_mass_matrix(lagrange, rng, make_params, make_state):
    for p, x, _ in _points(rng, make_params, make_state):
        ref = np.array(lagrange["D"](*_args(x, p)), dtype=float)
        _close(dipc.model.mass_matrix(x[2], x[4], p), ref, "mass_matrix")


def test_bias_terms(lagrange, rng, make_params, make_state):
    """C(q, qd) qd + G(q) equals the symbolic bias h(q, qd)."""
    for p, x, _ in _points(rng, make_params, make_state):
        qd = x[[1, 3, 5]]
        ours = dipc.model.coriolis_matrix(x[2], x[3], x[4], x[5], p) @ qd + dipc.model.gravity_vector(x[2], x[4], p)
        ref = np.array(lagrange["h"](*_args(x, p)), dtype=float).reshape(3)
        _close(ours, ref, "C qd + G")


def test_dynamics_and_accelerations(lagrange, rng, make_params, make_state):
    for p, x, u in _points(rng, make_params, make_state):
        _, _, qdd, _, _ = _reference_qdd(lagrange, x, u, p)
        xdot = dipc.model.dynamics(x, u, p)
        _close(xdot[[0, 2, 4]], x[[1, 3, 5]], "dynamics (kinematic rows)")
        _close(xdot[[1, 3, 5]], qdd, "dynamics (accelerations)")
        _close(dipc.model.accelerations(x, u, p), qdd, "accelerations")


def test_affine_terms_model_and_kernels(lagrange, rng, make_params, make_state):
    for p, x, _ in _points(rng, make_params, make_state):
        _, _, _, f_ref, g_ref = _reference_qdd(lagrange, x, 0.0, p)
        f, gv = dipc.model.affine_terms(x, p)
        _close(f, f_ref, "model.affine_terms f")
        _close(gv, g_ref, "model.affine_terms g")
        fk = kernels.affine_terms(x, p.as_array())
        _close(fk[:3], f_ref, "kernels.affine_terms f")
        _close(fk[3:], g_ref, "kernels.affine_terms g")


def test_state_derivative_kernel(lagrange, rng, make_params, make_state):
    out = np.empty(6)
    for p, x, u in _points(rng, make_params, make_state):
        _, _, qdd, _, _ = _reference_qdd(lagrange, x, u, p)
        kernels.state_derivative(x, u, p.as_array(), out)
        _close(out[[1, 3, 5]], qdd, "kernels.state_derivative")
        _close(out[[0, 2, 4]], x[[1, 3, 5]], "kernels.state_derivative (kinematic rows)")


def test_energy(lagrange, rng, make_params, make_state):
    for p, x, _ in _points(rng, make_params, make_state):
        ref = float(lagrange["E"](*_args(x, p)))
        _close(dipc.model.energy(x, p), ref, "model.energy")
        _close(kernels.energy(x, p.as_array()), ref, "kernels.energy")


def test_table1_point(lagrange, params):
    """One deterministic point at Table 1 (so a failure is easy to reproduce by hand)."""
    x = np.array([0.1, -0.4, 0.3, 1.2, -0.2, -0.7])
    _, _, qdd, _, _ = _reference_qdd(lagrange, x, 3.0, params)
    _close(dipc.model.dynamics(x, 3.0, params)[[1, 3, 5]], qdd, "Table 1 point")


def _random_friction(rng):
    return dict(zip(FRICTION_ORDER, rng.uniform(0.0, 1.0, 6) * np.array([2.0, 0.05, 0.05, 5.0, 0.05, 0.05])))


def test_friction_forces(lagrange, rng, make_params, make_state):
    """dipc's Q_f and the accelerations with friction equal the symbolic derivation."""
    from dipc.params import COULOMB_V0, COULOMB_W

    assert (COULOMB_V0, COULOMB_W) == (V_S0, V_S)
    for p, x, u in _points(rng, make_params, make_state):
        fr = _random_friction(rng)
        if rng.uniform() < 0.3:  # near rest, where the regularisation matters
            x[[1, 3, 5]] *= 1e-2
        pf = p.replace(**fr)
        Q = np.array(lagrange["Q"](x[1], x[3], x[5], *fr.values()), dtype=float).reshape(3)
        _close(dipc.model.friction_vector(x, pf), Q, "friction_vector")
        D, h, _, _, _ = _reference_qdd(lagrange, x, u, p)
        qdd = np.linalg.solve(D, np.array([u, 0.0, 0.0]) - h + Q)
        _close(dipc.model.accelerations(x, u, pf), qdd, "accelerations with friction")
        f_ref = np.linalg.solve(D, -h + Q)
        _close(dipc.model.affine_terms(x, pf)[0], f_ref, "affine_terms f with friction")
