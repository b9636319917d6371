"""Controllers: each law against an independent evaluation of the paper's equations, validation,
LQR closed forms, and the closed-loop analysis against finite differences."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import dipc
from dipc import kernels
from dipc.analysis.linear import closed_loop, closed_loop_fd_jacobian, g2_at, g2_zero_phi1, sliding_eigenvalues
from dipc.controllers import DBSMC, LQR, SMC, NoControl, ackermann_surface, lqr_design, make_controller
from dipc.tables import paper_x0

P = dipc.DIPCParams()
PAPER_X0 = paper_x0()


def _sat(v):
    return float(np.clip(v, -1.0, 1.0))


def dbsmc_by_hand(x, c: DBSMC, model: dipc.DIPCParams) -> float:
    """Eq. (10)-(25) evaluated directly, with f2, g2 from the matrix form (LAPACK solve)."""
    e0, e1, e2 = x[0] - c.yd0, x[2] - c.yd1, x[4] - c.yd2
    s0 = c.c0 * e0 + x[1]  # eq. 14
    zD1 = _sat(s0 / c.Dz1) * c.zu1  # eq. 22
    sd1 = c.c1 * (e1 - zD1) + x[3]  # eq. 21
    zD2 = _sat(sd1 / c.Dz2) * c.zu2  # eq. 24
    sd2 = c.c2 * (e2 - zD2) + x[5]  # eq. 23
    f, g = dipc.model.affine_terms(x, model)
    f2, g2 = f[2], g[2]
    sw = _sat(sd2 / c.Delta) if c.Delta > 0 else float(np.sign(sd2))
    return (-f2 - e2 - c.c2 * x[5]) / g2 + (0.0 - c.c3 * sd2) / g2 - c.C * sw / g2  # eq. 25


STATES = [
    PAPER_X0,
    np.array([0.1, -0.2, 0.05, 0.3, -0.04, -0.5]),
    np.array([-0.5, 1.0, -0.2, -1.0, 0.1, 2.0]),  # s0 outside its boundary layer -> z saturates
    np.array([2.0, 3.0, 0.15, 2.0, -0.1, 1.0]),
]


@pytest.mark.parametrize("x", STATES)
@pytest.mark.parametrize("Delta", [5.0, 0.0, 0.5])
def test_dbsmc_matches_paper_equations(x, Delta):
    c = DBSMC(Delta=Delta)
    assert abs(dipc.model.affine_terms(x, P)[1][2]) > c.g2_min  # guard inactive at these states
    assert c(0.0, x) == pytest.approx(dbsmc_by_hand(x, c, P), rel=1e-12, abs=1e-12)


def test_dbsmc_signals_and_saturation_bound():
    c = DBSMC()
    x = np.array([-0.5, 1.0, -0.2, -1.0, 0.1, 2.0])
    s = c.signals(x)
    assert s["s0"] == pytest.approx(0.2 * -0.5 + 1.0)
    assert abs(s["z_D1"]) <= c.zu1 and abs(s["z_D2"]) <= c.zu2
    big = np.array([100.0, 50.0, 0.0, 0.0, 0.0, 0.0])
    assert c.signals(big)["z_D1"] == pytest.approx(c.zu1)  # saturated at its bound


def test_dbsmc_cart_setpoint_shifts_the_law():
    x = np.array([0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert DBSMC(yd0=0.3)(0.0, x) == pytest.approx(0.0, abs=1e-12)
    assert DBSMC()(0.0, x) != pytest.approx(0.0, abs=1e-6)


def test_dbsmc_uses_its_own_model_not_the_plant():
    heavy = dataclasses.replace(P, m_c=1.6)
    x = STATES[1]
    a, b = DBSMC()(0.0, x), DBSMC(model=heavy)(0.0, x)
    assert a != pytest.approx(b, rel=1e-3)
    assert b == pytest.approx(dbsmc_by_hand(x, DBSMC(model=heavy), heavy), rel=1e-12)


def test_delta_zero_is_sign_law_and_delta_positive_is_boundary_layer():
    x = STATES[1]
    c_sign, c_bl = DBSMC(Delta=0.0), DBSMC(Delta=5.0)
    sd2 = c_sign.signals(x)["s_d2"]
    g2 = c_sign.signals(x)["g2"]
    # the two laws differ exactly by C (sign(s) - sat(s/Delta)) / g2
    diff = c_sign(0.0, x) - c_bl(0.0, x)
    assert diff == pytest.approx(-c_sign.C * (np.sign(sd2) - _sat(sd2 / 5.0)) / g2, rel=1e-10)
    # inside the layer the boundary-layer law is continuous in s_d2, the sign law jumps
    eps = 1e-9
    for c, jumps in ((c_sign, True), (c_bl, False)):
        # find a state with s_d2 = 0 by solving for phi2_dot
        base = np.array([0.0, 0.0, 0.05, 0.0, 0.02, 0.0])
        s = c.signals(base)["s_d2"]
        x0 = base.copy()
        x0[5] -= s
        assert c.signals(x0)["s_d2"] == pytest.approx(0.0, abs=1e-12)
        up, dn = x0.copy(), x0.copy()
        up[5] += eps
        dn[5] -= eps
        jump = abs(c(0.0, up) - c(0.0, dn))
        if jumps:
            assert jump == pytest.approx(2 * c.C / c.signals(x0)["g2"], rel=1e-6)
        else:
            assert jump < 1e-6


def test_g2_guard_no_nan_no_inf_bounded():
    """Where g2 -> 0 (and changes sign) the law stays finite and bounded by its floor."""
    c = DBSMC()
    root = g2_zero_phi1(0.1, P)
    assert root is not None and 0.3 < root < 0.45
    for phi1 in np.linspace(root - 1e-3, root + 1e-3, 41):
        x = np.array([0.0, 0.0, phi1, 0.0, 0.1, 0.0])
        u = c(0.0, x)
        assert np.isfinite(u)
        s = c.signals(x)
        if abs(s["g2"]) < c.g2_min:
            f2 = dipc.model.affine_terms(x, P)[0][2]
            num = -f2 - s["e2"] - c.c2 * x[5] - c.c3 * s["s_d2"] - c.C * _sat(s["s_d2"] / c.Delta)
            assert abs(u) == pytest.approx(abs(num) / c.g2_min, rel=1e-12)
    # exactly at the root: g2 = 0 is finite too
    x = np.array([0.0, 0.0, root, 0.0, 0.1, 0.0])
    assert np.isfinite(c(0.0, x))


def test_guarded_inverse_is_exact_above_floor():
    assert kernels.guarded_inverse(0.5, 0.05) == 2.0
    assert kernels.guarded_inverse(-0.5, 0.05) == -2.0
    assert kernels.guarded_inverse(0.01, 0.05) == pytest.approx(20.0)
    assert kernels.guarded_inverse(-0.01, 0.05) == pytest.approx(-20.0)
    assert kernels.guarded_inverse(0.0, 0.05) == pytest.approx(20.0)


def test_g2_sign_matches_closed_form_cofactor():
    """g2 = (rho2 rho5 cos(phi1) cos(phi1-phi2) - rho3 rho4 cos(phi2)) / det D at rest."""
    r1, r2, r3, r4, r5, r6 = P.rho
    for phi1, phi2 in [(0.0, 0.0), (0.2, 0.1), (0.4, 0.1), (-0.3, 0.2)]:
        D = dipc.model.mass_matrix(phi1, phi2, P)
        cof = r2 * r5 * np.cos(phi1) * np.cos(phi1 - phi2) - r3 * r4 * np.cos(phi2)
        assert float(g2_at(phi1, phi2, P)) == pytest.approx(cof / np.linalg.det(D), rel=1e-10)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"c0": 0.0}, "c0 must be positive"),
        ({"c2": -1.0}, "c2 must be positive"),
        ({"c3": float("nan")}, "c3 must be finite"),
        ({"C": -1.0}, "C must be non-negative"),
        ({"Delta": -0.1}, "Delta must be non-negative"),
        ({"Dz1": 0.0}, "Dz1 must be positive"),
        ({"zu1": 1.0}, "0 < zu1 < 1"),
        ({"zu2": 0.0}, "0 < zu2 < 1"),
        ({"g2_min": 0.0}, "g2_min must be positive"),
        ({"yd0": float("inf")}, "yd0 must be finite"),
    ],
)
def test_dbsmc_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        DBSMC(**kwargs)


def test_paper_gain_defaults():
    c = DBSMC()
    assert (c.c0, c.c1, c.c2, c.c3, c.C, c.Delta, c.Dz1, c.Dz2, c.zu1, c.zu2) == (
        0.2,
        1.0,
        6.5,
        1.0,
        6.0,
        5.0,
        5.0,
        5.0,
        0.92,
        0.92,
    )


def test_controllers_are_stateless_and_frozen():
    c = DBSMC()
    x = STATES[1]
    u1 = c(0.0, x)
    dipc.simulate(c, PAPER_X0, t_final=0.5)
    assert c(0.0, x) == u1
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.c0 = 1.0  # type: ignore[misc]
    assert c(5.0, x) == u1  # time-invariant


# ---------------------------------------------------------------- LQR


def test_lqr_scalar_closed_form():
    # x_dot = a x + b u:  S = R (a + sqrt(a^2 + b^2 Q / R)) / b^2,  K = b S / R
    for a, b, q, r in [(0.0, 1.0, 4.0, 1.0), (1.0, 2.0, 3.0, 0.5), (-2.0, 1.0, 1.0, 10.0)]:
        d = lqr_design([[a]], [[b]], [[q]], [[r]])
        S = r * (a + np.sqrt(a * a + b * b * q / r)) / (b * b)
        assert d.S[0, 0] == pytest.approx(S, rel=1e-10)
        assert d.K[0, 0] == pytest.approx(b * S / r, rel=1e-10)
        assert d.poles[0].real == pytest.approx(-np.sqrt(a * a + b * b * q / r), rel=1e-10)


def test_lqr_law_and_riccati():
    c = LQR()
    x = STATES[1]
    assert c(0.0, x) == pytest.approx(-float(c.K @ x), rel=1e-13)
    A, B = dipc.model.linearize(P)
    S = c.design.S
    Q, R = np.diag(c.Q), c.R
    residual = A.T @ S + S @ A - S @ B @ B.T @ S / R + Q
    assert np.abs(residual).max() < 1e-6 * np.abs(S).max()
    assert np.all(np.linalg.eigvals(A - B @ c.K[None, :]).real < 0)
    assert LQR(yd0=0.5)(0.0, np.array([0.5, 0, 0, 0, 0, 0])) == pytest.approx(0.0, abs=1e-12)


def test_lqr_settings_and_errors():
    c = make_controller("lqr", {"Q": "1,1,1,1,1,1", "R": "0.1"})
    assert c.Q == (1.0,) * 6 and c.R == 0.1
    with pytest.raises(ValueError, match="Q needs 6"):
        make_controller("lqr", {"Q": "1,2"})
    with pytest.raises(ValueError, match="R must be positive"):
        LQR(R=0.0)
    with pytest.raises(ValueError, match="unknown parameter 'q'"):
        make_controller("lqr", {"q": "1"})
    with pytest.raises(ValueError, match="unknown controller"):
        make_controller("pid")


# ---------------------------------------------------------------- SMC


def test_smc_surface_has_requested_sliding_poles():
    c = SMC(poles=(-1.0, -2.0, -3.0, -4.0, -5.0))
    A, B = dipc.model.linearize(P)
    assert float(c.S @ B[:, 0]) == pytest.approx(1.0, rel=1e-10)
    ev = np.sort(sliding_eigenvalues(c.S, P).real)
    np.testing.assert_allclose(ev, [-5, -4, -3, -2, -1], rtol=1e-6)


def test_smc_law_reaching_condition():
    """On the model itself, s_dot = -lam s - eta sat(s/phi) exactly (nonlinear equivalent control)."""
    c = SMC()
    for x in STATES[:3]:
        u = c(0.0, x)
        xdot = dipc.model.dynamics(x, u, P)
        s = float(c.S @ x)
        assert float(c.S @ xdot) == pytest.approx(-c.lam * s - c.eta * _sat(s / c.phi), rel=1e-9, abs=1e-9)


def test_smc_validation():
    with pytest.raises(ValueError, match="must be negative"):
        SMC(poles=(-1.0, -2.0, 0.5, -3.0, -4.0))
    with pytest.raises(ValueError, match="poles needs 5"):
        SMC(poles=(-1.0, -2.0))
    with pytest.raises(ValueError, match="poles needs 5"):
        ackermann_surface(*dipc.model.linearize(P), [-1.0])


# ---------------------------------------------------------------- closed-loop analysis


@pytest.mark.parametrize("controller", [DBSMC(), DBSMC(Delta=1.0, c0=0.5), LQR(), SMC()], ids=lambda c: c.name)
def test_closed_loop_matches_finite_difference_of_vector_field(controller):
    cl = closed_loop(controller, P)
    J = closed_loop_fd_jacobian(controller, P, h=1e-6)
    np.testing.assert_allclose(J, cl.A_cl, rtol=1e-6, atol=1e-6 * np.abs(cl.A_cl).max())


@pytest.mark.parametrize("controller", [DBSMC(), LQR(), SMC()], ids=lambda c: c.name)
def test_closed_loop_eigenvalues_match_simulated_flow(controller):
    """Finite-difference Jacobian of the simulated map x(0) -> x(T) versus expm(A_cl T)."""
    from scipy.linalg import expm

    T, h = 0.05, 1e-6
    cl = closed_loop(controller, P)
    J = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        xp = dipc.simulate(controller, e, t_final=T, dt=1e-4).x[-1]
        xm = dipc.simulate(controller, -e, t_final=T, dt=1e-4).x[-1]
        J[:, j] = (xp - xm) / (2 * h)
    M = expm(cl.A_cl * T)
    np.testing.assert_allclose(J, M, atol=2e-3 * np.abs(M).max())
    ev_sim = np.sort_complex(np.log(np.linalg.eigvals(J).astype(complex)) / T)
    ev_lin = np.sort_complex(cl.eigenvalues)
    # the slow modes (the ones that set convergence) agree to a few per cent
    slow_sim = ev_sim[np.argsort(-ev_sim.real)][:2]
    slow_lin = ev_lin[np.argsort(-ev_lin.real)][:2]
    np.testing.assert_allclose(np.sort(slow_sim.real), np.sort(slow_lin.real), rtol=0.05)


def test_paper_dbsmc_linearization_is_stable_but_slow_and_not_sliding():
    """The finding the docs report: stable, slowest pair ~ -0.21 +/- 0.22j; s_d2 = 0 dynamics unstable."""
    cl = closed_loop(DBSMC(), P)
    assert cl.stable
    assert -0.25 < cl.slowest.real < -0.15
    assert np.max(cl.sliding.real) > 1.0  # unstable motion on s_d2 = 0


def test_nocontrol_is_the_open_loop():
    """NoControl runs exactly as controller=None (no force), on both backends and in a batch."""
    x0 = np.array([0.1, 0.0, 0.05, 0.0, -0.02, 0.0])
    a = dipc.simulate(NoControl(), x0, t_final=0.5, backend="numpy")
    b = dipc.simulate(None, x0, t_final=0.5, backend="compiled")
    np.testing.assert_array_equal(a.x, b.x)
    assert np.all(a.u == 0.0) and a.controller == "none"
    batch = dipc.simulate_batch([NoControl(), dipc.DBSMC()], np.stack([x0, x0]), t_final=0.5)
    np.testing.assert_array_equal(batch.x_final[0], b.x[-1])
    assert closed_loop(LQR()).stable
