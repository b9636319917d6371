"""Friction of the cart and the joints (docs/model.md, section 6): it dissipates, the power balance
``dE/dt = u x0_dot - P_diss`` holds, joint 2's friction does no work on a rigid rotation, the
viscous terms enter the linearization, and the documented range is stiff-stable for RK4 at 1 ms.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.integrate import solve_ivp

import dipc
from dipc import model
from dipc.model import dissipated_power, friction_slope, friction_vector, power_input

FRICTION = {"b0": 0.8, "b1": 0.004, "b2": 0.003, "cf0": 1.5, "cf1": 0.01, "cf2": 0.008}
#: The top of the range documented in docs/model.md, section 6.
DOCUMENTED_TOP = {"b0": 5.0, "b1": 0.05, "b2": 0.05, "cf0": 10.0, "cf1": 0.05, "cf2": 0.05}


def _grad_energy(x, p, eps=1e-6):
    grad = np.empty(6)
    for i in range(6):
        e = np.zeros(6)
        e[i] = eps
        grad[i] = (model.energy(x + e, p) - model.energy(x - e, p)) / (2 * eps)
    return grad


def test_no_friction_by_default(params, rng, make_state):
    for _ in range(20):
        x = make_state(rng)
        assert np.array_equal(friction_vector(x, params), np.zeros(3))
        assert dissipated_power(x, params) == 0.0


def test_friction_opposes_each_rate(params):
    """Each coefficient alone: the force/torque opposes its own joint's relative rate."""
    x = np.array([0.0, 0.3, 0.1, -0.7, 0.2, 0.4])  # w = phi2_dot - phi1_dot = 1.1
    for name, idx, sign in (("b0", 0, -1), ("cf0", 0, -1), ("b1", 1, +1), ("cf1", 1, +1)):
        Q = friction_vector(x, params.replace(**{name: 1.0}))
        assert np.sign(Q[idx]) == sign and np.count_nonzero(Q) == 1, (name, Q)
    for name in ("b2", "cf2"):  # joint 2: -T2 on link 2, +T2 on link 1 (equal and opposite)
        Q = friction_vector(x, params.replace(**{name: 1.0}))
        assert Q[0] == 0.0 and Q[2] < 0.0 and Q[1] == -Q[2], (name, Q)


def test_coulomb_regularisation_values(params):
    from dipc.params import COULOMB_V0

    for v, frac in ((COULOMB_V0, 2**-0.5), (10 * COULOMB_V0, 10 / np.sqrt(101)), (-1.0, -1 / np.sqrt(1 + 1e-4))):
        Q = friction_vector(np.array([0, v, 0, 0, 0, 0.0]), params.replace(cf0=2.0))
        assert Q[0] == pytest.approx(-2.0 * frac, rel=1e-14)


def test_power_balance_with_friction(rng, make_params, make_state):
    """``dE/dt = grad(E) . F(x, u) = u x0_dot - P_diss`` pointwise, and ``P_diss >= 0``."""
    for _ in range(200):
        p = make_params(rng).replace(**{k: v * rng.uniform(0, 2) for k, v in FRICTION.items()})
        x = make_state(rng, rate=3.0)
        if rng.uniform() < 0.3:
            x[[1, 3, 5]] *= 1e-2  # near rest (the Coulomb regularisation)
        u = rng.uniform(-30.0, 30.0)
        terms = _grad_energy(x, p) * model.dynamics(x, u, p)
        pd = dissipated_power(x, p)
        assert pd >= 0.0
        scale = np.sum(np.abs(terms)) + abs(u * x[1]) + pd
        assert abs(terms.sum() - (power_input(x, u) - pd)) <= 1e-7 * scale
        assert pd == pytest.approx(-friction_vector(x, p) @ x[[1, 3, 5]], rel=1e-12, abs=1e-15)


def test_joint2_friction_no_work_on_rigid_rotation(rng, params):
    """``phi1 = phi2``, ``phi1_dot = phi2_dot``: joint 2 does not turn; its friction is zero."""
    p2 = params.replace(b2=0.5, cf2=0.2)
    for _ in range(50):
        a, w = rng.uniform(-1.0, 1.0), rng.uniform(-3.0, 3.0)
        x = np.array([rng.uniform(-1, 1), rng.uniform(-2, 2), a, w, a, w])
        u = rng.uniform(-10, 10)
        assert np.array_equal(friction_vector(x, p2), np.zeros(3))
        assert dissipated_power(x, p2) == 0.0
        assert np.array_equal(model.dynamics(x, u, p2), model.dynamics(x, u, params))
    # but it does work when the joint turns
    assert dissipated_power(np.array([0, 0, 0.1, 1.0, 0.1, 0.5]), p2) > 0.0


def test_energy_never_rises_unforced():
    """u = 0, friction on, a tumbling start: E(t) is non-increasing along an accurate solution."""
    p = dipc.DIPCParams(**FRICTION)
    x0 = np.array([0.0, 1.0, 2.5, -3.0, -2.0, 4.0])
    sol = solve_ivp(lambda _t, y: model.dynamics(y, 0.0, p), (0.0, 5.0), x0, method="DOP853", rtol=1e-11, atol=1e-11)
    assert sol.success
    ts = np.linspace(0.0, 5.0, 2001)
    sol = solve_ivp(
        lambda _t, y: model.dynamics(y, 0.0, p), (0.0, 5.0), x0, method="DOP853", rtol=1e-11, atol=1e-11, t_eval=ts
    )
    E = np.array([model.energy(x, p) for x in sol.y.T])
    assert np.all(np.diff(E) <= 1e-9), np.max(np.diff(E))
    assert E[-1] < E[0] - 1.0  # and it dissipates a lot
    # the frictionless plant conserves it (so the decrease is the friction's)
    p0 = p.without_friction()
    sol0 = solve_ivp(lambda _t, y: model.dynamics(y, 0.0, p0), (0.0, 5.0), x0, method="DOP853", rtol=1e-11, atol=1e-11)
    assert abs(model.energy(sol0.y[:, -1], p0) - model.energy(x0, p0)) < 1e-7


def _fd_jacobian(p, eps=1e-7):
    A = np.empty((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = eps
        A[:, j] = (model.dynamics(e, 0.0, p) - model.dynamics(-e, 0.0, p)) / (2 * eps)
    return A


@pytest.mark.parametrize("fr", [FRICTION, {"b0": 2.0, "b1": 0.02, "b2": 0.01}, {"cf0": 1.0, "cf2": 0.01}])
def test_linearize_with_friction(params, fr):
    p = params.replace(**fr)
    A, B = model.linearize(p)
    np.testing.assert_allclose(A, _fd_jacobian(p), rtol=1e-6, atol=1e-6)
    A0, B0 = model.linearize(params)
    assert np.array_equal(B, B0)
    assert np.array_equal(A[:, [0, 2, 4]], A0[:, [0, 2, 4]])  # friction only in the velocity columns
    assert not np.array_equal(A[:, [1, 3, 5]], A0[:, [1, 3, 5]])
    # viscous friction damps: the stable modes are faster, the free cart mode becomes stable
    assert np.max(np.linalg.eigvals(A).real) <= np.max(np.linalg.eigvals(A0).real) + 1e-12


def test_linearize_without_friction_unchanged(params):
    A, _ = model.linearize(params)
    assert not np.any(np.signbit(A[:, [1, 3, 5]]))  # no -0.0 from a zero friction term


def test_friction_stiffness_in_documented_range(params, rng):
    """docs/model.md: with every coefficient at the top of the documented range, the fastest
    friction mode has ``h |lambda| <= 1.2`` at h = 1 ms (RK4's real-axis limit is 2.785)."""
    p = params.replace(**DOCUMENTED_TOP)
    worst = 0.0
    for _ in range(500):
        a, b = rng.uniform(-np.pi / 2, np.pi / 2, 2)
        lam = np.max(np.abs(sl.eigvals(friction_slope(p), model.mass_matrix(a, b, params))))
        worst = max(worst, lam * 1e-3)
    assert 1.0 < worst <= 1.2


def test_zero_coulomb_terms_are_skipped_without_changing_a_bit():
    """friction_torques skips a Coulomb term whose coefficient is 0; the sums are bit for bit those
    with the term added (a signed zero), for rates of both signs, zero and -0.0, and in the engine."""
    from dipc.kernels.friction import coulomb, friction_torques
    from dipc.params import COULOMB_V0, COULOMB_W

    rng = np.random.default_rng(4)
    rates = list(rng.normal(0, 0.05, 40)) + [0.0, -0.0, 1e-300, -1e-300]
    for b in (0.0, 0.5):
        F = (b, b / 100, b / 100, 0.0, 0.0, 0.0)
        for v0, w1, w2 in zip(rates, rates[::-1], rng.permutation(rates)):
            w = w2 - w1
            full = (
                F[0] * v0 + coulomb(F[3], v0, COULOMB_V0),
                F[1] * w1 + coulomb(F[4], w1, COULOMB_W),
                F[2] * w + coulomb(F[5], w, COULOMB_W),
            )
            assert np.array(friction_torques(v0, w1, w2, F)).tobytes() == np.array(full).tobytes()
    p = dipc.DIPCParams(b0=0.5, b1=0.002, b2=0.002)
    x0 = np.array([0.0, 0.0, 0.2, 0.0, 0.1, 0.0])
    a, c = (dipc.simulate(dipc.DBSMC(), x0, params=p, t_final=1.0, backend=be) for be in ("numpy", "compiled"))
    assert a.x.tobytes() == c.x.tobytes()
