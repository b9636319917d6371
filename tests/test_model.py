"""Structural and physical properties of the plant model (dipc.model, dipc.kernels).

Each test checks a property that follows from mechanics, not from the implementation: the
inertia matrix is symmetric positive definite, ``D_dot - 2C`` is skew-symmetric, the energy
obeys ``dE/dt = u x0_dot``, the symmetries of the DIPC hold, the linearization equals finite
differences, the signs of the responses are the physical ones, and the single-pendulum limit is
the textbook cart-pole.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dipc
from dipc import kernels, model
from dipc.model import controllability_matrix, power_input

N = 200


def _D(x, p):
    return model.mass_matrix(x[2], x[4], p)


def _C(x, p):
    return model.coriolis_matrix(x[2], x[3], x[4], x[5], p)


# ---------------------------------------------------------------- inertia matrix


def test_mass_matrix_spd(rng, make_params, make_state):
    for _ in range(N):
        p = make_params(rng)
        x = make_state(rng)
        D = _D(x, p)
        assert np.array_equal(D, D.T)
        assert np.min(np.linalg.eigvalsh(D)) > 0.0


def test_mass_matrix_entries_table1(params):
    """Hand-computed D(0, 0) for Table 1 with r = L/2: rho = (1.6, .165, .03, .04425, .009, .009)."""
    D0 = model.mass_matrix(0.0, 0.0, params)
    expected = np.array([[1.6, 0.165, 0.03], [0.165, 0.04425, 0.009], [0.03, 0.009, 0.009]])
    np.testing.assert_allclose(D0, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(params.rho, (1.6, 0.165, 0.03, 0.04425, 0.009, 0.009), rtol=0, atol=1e-15)


def test_Ddot_minus_2C_skew(rng, make_params, make_state):
    """``D_dot - 2 C`` is skew-symmetric (C from Christoffel symbols); D_dot by central differences."""
    eps = 1e-6
    for _ in range(N):
        p = make_params(rng)
        x = make_state(rng)
        xp = x.copy()
        xm = x.copy()
        xp[[2, 4]] += eps * x[[3, 5]]
        xm[[2, 4]] -= eps * x[[3, 5]]
        Ddot = (_D(xp, p) - _D(xm, p)) / (2 * eps)
        N_ = Ddot - 2.0 * _C(x, p)
        scale = 1.0 + np.max(np.abs(Ddot))
        assert np.max(np.abs(N_ + N_.T)) <= 1e-7 * scale


def test_Ddot_minus_2C_nonzero_somewhere(params):
    """Guard against a vacuous skew test: the matrix is not identically zero."""
    x = np.array([0.0, 0.3, 0.4, 1.0, -0.3, 2.0])
    eps = 1e-6
    xp, xm = x.copy(), x.copy()
    xp[[2, 4]] += eps * x[[3, 5]]
    xm[[2, 4]] -= eps * x[[3, 5]]
    Ddot = (_D(xp, params) - _D(xm, params)) / (2 * eps)
    assert np.max(np.abs(Ddot - 2 * _C(x, params))) > 1e-2


# ---------------------------------------------------------------- energy


def _grad_energy(x, p, eps=1e-6):
    grad = np.empty(6)
    for i in range(6):
        e = np.zeros(6)
        e[i] = eps
        grad[i] = (model.energy(x + e, p) - model.energy(x - e, p)) / (2 * eps)
    return grad


def test_power_balance(rng, make_params, make_state):
    """``dE/dt = grad(E) . F(x, u) = u * x0_dot`` pointwise (no friction)."""
    for _ in range(N):
        p = make_params(rng)
        x = make_state(rng, rate=3.0)
        u = rng.uniform(-30.0, 30.0)
        terms = _grad_energy(x, p) * model.dynamics(x, u, p)
        dEdt = terms.sum()
        scale = np.sum(np.abs(terms)) + abs(u * x[1])
        assert abs(dEdt - power_input(x, u)) <= 1e-7 * scale, (dEdt, power_input(x, u))


def test_energy_values(params):
    """Energy at rest is the potential g (rho2 cos phi1 + rho3 cos phi2); pure cart motion is 1/2 M v^2."""
    rho = params.rho
    assert model.energy(np.zeros(6), params) == pytest.approx(params.g * (rho[1] + rho[2]), rel=1e-15)
    down = np.array([0.0, 0.0, math.pi, 0.0, math.pi, 0.0])
    assert model.energy(down, params) == pytest.approx(-params.g * (rho[1] + rho[2]), rel=1e-14)
    v = np.array([0.0, 2.0, 0.0, 0.0, 0.0, 0.0])
    total_mass = params.m_c + params.m_p1 + params.m_p2
    assert model.energy(v, params) - model.energy(np.zeros(6), params) == pytest.approx(0.5 * total_mass * 4.0)


def test_energy_is_half_qd_D_qd_plus_the_potential(rng, make_params, make_state):
    """model.energy (the kernel) against the matrix form T = q_dot^T D q_dot / 2 (D from model.mass_matrix),
    V = g (rho2 cos phi1 + rho3 cos phi2)."""
    for _ in range(N):
        p = make_params(rng)
        x = make_state(rng)
        qd = x[[1, 3, 5]]
        _, rho2, rho3, _, _, _ = p.rho
        ref = 0.5 * qd @ model.mass_matrix(x[2], x[4], p) @ qd + p.g * (rho2 * np.cos(x[2]) + rho3 * np.cos(x[4]))
        assert model.energy(x, p) == pytest.approx(ref, rel=1e-12, abs=1e-12)


# ---------------------------------------------------------------- equilibria and signs


@pytest.mark.parametrize("cart", [0.0, 1.7, -3.0])
def test_upright_equilibrium(params, cart):
    x = np.array([cart, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert np.array_equal(model.dynamics(x, 0.0, params), np.zeros(6))


def test_hanging_equilibrium(params):
    x = np.array([0.0, 0.0, math.pi, 0.0, -math.pi, 0.0])
    np.testing.assert_allclose(model.dynamics(x, 0.0, params), 0.0, atol=1e-13)


def test_physical_signs(params):
    """Sign convention: angles positive towards +x, u positive towards +x.

    * a pendulum tilted towards +x falls further towards +x and pushes the cart back (-x);
    * a push to +x accelerates the cart to +x and makes the lower link lag (phi1_ddot < 0).
    """
    xd = model.dynamics([0, 0, 0.1, 0, 0.1, 0], 0.0, params)
    assert xd[1] < 0 and xd[3] > 0
    xd = model.dynamics(np.zeros(6), 1.0, params)
    assert xd[1] > 0 and xd[3] < 0
    # tilting only link 2 to +x: it falls further to +x
    xd = model.dynamics([0, 0, 0.0, 0, 0.1, 0], 0.0, params)
    assert xd[5] > 0
    # a spinning link 1 (centrifugal): at phi1 > 0 the reaction pushes the cart to +x
    xd = model.dynamics([0, 0, 0.3, 5.0, 0.3, 5.0], 0.0, params)
    assert xd[1] > model.dynamics([0, 0, 0.3, 0.0, 0.3, 0.0], 0.0, params)[1]


# ---------------------------------------------------------------- symmetries


def test_mirror_symmetry(rng, make_params, make_state):
    """Reflection x -> -x of the whole plane: F(-x, -u) = -F(x, u)."""
    for _ in range(N):
        p = make_params(rng)
        x = make_state(rng)
        u = rng.uniform(-20, 20)
        np.testing.assert_allclose(model.dynamics(-x, -u, p), -model.dynamics(x, u, p), rtol=1e-12, atol=1e-12)


def test_cart_position_invariance(rng, make_params, make_state):
    for _ in range(N):
        p = make_params(rng)
        x = make_state(rng)
        u = rng.uniform(-20, 20)
        y = x.copy()
        y[0] += rng.uniform(-100, 100)
        np.testing.assert_allclose(model.dynamics(y, u, p), model.dynamics(x, u, p), rtol=1e-13, atol=1e-13)


def test_angle_periodicity(rng, make_params, make_state):
    for _ in range(N):
        p = make_params(rng)
        x = make_state(rng)
        u = rng.uniform(-20, 20)
        y = x.copy()
        y[2] += 2 * math.pi * rng.integers(-3, 4)
        y[4] += 2 * math.pi * rng.integers(-3, 4)
        np.testing.assert_allclose(model.dynamics(y, u, p), model.dynamics(x, u, p), rtol=1e-10, atol=1e-10)


def test_affine_in_u(rng, make_params, make_state):
    for _ in range(50):
        p = make_params(rng)
        x = make_state(rng)
        f, g = model.affine_terms(x, p)
        for u in (-7.0, 0.0, 13.0):
            np.testing.assert_allclose(model.dynamics(x, u, p)[[1, 3, 5]], f + g * u, rtol=1e-12, atol=1e-12)


def test_kernels_elimination_matches_lapack(rng, make_params, make_state):
    for _ in range(N):
        p = make_params(rng)
        x = make_state(rng)
        f, g = model.affine_terms(x, p)
        fk = np.array(kernels.affine_terms(x, p.as_array()))
        np.testing.assert_allclose(fk[:3], f, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(fk[3:], g, rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------- linearization


def _fd_jacobian(p, eps=1e-6):
    A = np.empty((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = eps
        A[:, j] = (model.dynamics(e, 0.0, p) - model.dynamics(-e, 0.0, p)) / (2 * eps)
    B = ((model.dynamics(np.zeros(6), eps, p) - model.dynamics(np.zeros(6), -eps, p)) / (2 * eps)).reshape(6, 1)
    return A, B


@pytest.mark.parametrize("seed", [None, 0, 1, 2])
def test_linearize_matches_finite_differences(seed, make_params):
    p = dipc.DIPCParams() if seed is None else make_params(np.random.default_rng(seed))
    A, B = model.linearize(p)
    A_fd, B_fd = _fd_jacobian(p)
    np.testing.assert_allclose(A, A_fd, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(B, B_fd, rtol=1e-7, atol=1e-7)


def test_linearize_table1_values(params):
    """Spot values for Table 1 (also printed in docs/model.md)."""
    A, B = model.linearize(params)
    assert A.shape == (6, 6) and B.shape == (6, 1)
    assert A[3, 2] == pytest.approx(70.0, rel=1e-12)
    assert A[1, 2] == pytest.approx(-6.3, rel=1e-12)
    assert B[1, 0] == pytest.approx(1.0173160173160174, rel=1e-12)
    for i in range(3):  # kinematic rows
        row = np.zeros(6)
        row[2 * i + 1] = 1.0
        assert np.array_equal(A[2 * i], row)
        assert B[2 * i, 0] == 0.0
    # the upright is unstable: an eigenvalue with positive real part
    assert np.max(np.linalg.eigvals(A).real) > 1.0


def test_controllable(rng, make_params):
    for p in [dipc.DIPCParams()] + [make_params(rng) for _ in range(20)]:
        A, B = model.linearize(p)
        ctrb = np.hstack([np.linalg.matrix_power(A, k) @ B for k in range(6)])
        assert np.linalg.matrix_rank(ctrb) == 6
        np.testing.assert_allclose(controllability_matrix(A, B), ctrb, rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------- single-pendulum limit


def test_single_pendulum_limit(rng):
    """With a vanishing second link, (x0, phi1) obey the classical cart-pole equations.

    Cart M, rod of mass m, COM at distance l from the pivot, centroidal inertia J:
    ``(M+m) xdd + m l cos(th) thdd - m l sin(th) thd^2 = u`` and
    ``m l cos(th) xdd + (J + m l^2) thdd - m g l sin(th) = 0``, solved in closed form.
    """
    for _ in range(50):
        M = rng.uniform(0.3, 2.0)
        m = rng.uniform(0.1, 1.0)
        L = rng.uniform(0.2, 1.0)
        l = rng.uniform(0.2, 1.0) * L
        J = rng.uniform(1e-3, 0.05)
        g = 9.81
        p = dipc.DIPCParams(m_c=M, m_p1=m, m_p2=1e-10, L1=L, L2=0.1, r1=l, r2=0.05, J1=J, J2=1e-10, g=g)
        th = rng.uniform(-1.4, 1.4)
        thd = rng.uniform(-3, 3)
        u = rng.uniform(-10, 10)
        x = np.array([0.0, rng.uniform(-1, 1), th, thd, rng.uniform(-1, 1), rng.uniform(-1, 1)])
        s, c = math.sin(th), math.cos(th)
        I = J + m * l * l
        den = (M + m) * I - (m * l * c) ** 2
        xdd = (I * (u + m * l * s * thd**2) - (m * l) ** 2 * g * s * c) / den
        thdd = ((M + m) * m * g * l * s - m * l * c * (u + m * l * s * thd**2)) / den
        xd = model.dynamics(x, u, p)
        assert xd[1] == pytest.approx(xdd, rel=1e-6, abs=1e-6)
        assert xd[3] == pytest.approx(thdd, rel=1e-6, abs=1e-6)
