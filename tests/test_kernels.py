"""The integrator step's trigonometric shortcut and the kernels' algebraic forms, against the plain forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dipc
from dipc import kernels

P = dipc.DIPCParams().as_array()


@pytest.mark.parametrize("d", [0.0, 1e-9, -3e-4, 1e-3, 0.02, 0.0499, -0.0499])
def test_shift_sincos_poly_matches_libm_below_its_limit(d):
    assert abs(d) < kernels.SHIFT_POLY_MAX
    for a in np.linspace(-3.0, 3.0, 13):
        s, c = kernels.shift_sincos_poly(math.sin(a), math.cos(a), d)
        assert s == pytest.approx(math.sin(a + d), abs=4e-16)
        assert c == pytest.approx(math.cos(a + d), abs=4e-16)


def _textbook_rk4(x, u, h):
    f = lambda y: np.array(kernels.derivative(y, u, P))  # noqa: E731  (libm trig at every stage)
    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


@pytest.mark.parametrize("h", [1e-4, 1e-3, 1e-2, 0.05])
def test_rk4_step_equals_textbook_step(h, rng):
    for _ in range(50):
        x = rng.uniform([-1, -2, -1.5, -30, -1.5, -30], [1, 2, 1.5, 30, 1.5, 30])  # fast spins hit every branch
        u = rng.uniform(-50, 50)
        ours = np.array(kernels.rk4_step(x, u, P, h))
        ref = _textbook_rk4(x, u, h)
        np.testing.assert_allclose(ours, ref, rtol=1e-13, atol=1e-13 * (1 + np.abs(ref).max()))


def test_derivative_single_solve_equals_affine_form(rng):
    for _ in range(100):
        x = rng.uniform(-2, 2, 6)
        u = rng.uniform(-30, 30)
        f0, f1, f2, g0, g1, g2 = kernels.affine_terms(x, P)
        d = kernels.derivative(x, u, P)
        np.testing.assert_allclose([d[1], d[3], d[5]], [f0 + g0 * u, f1 + g1 * u, f2 + g2 * u], rtol=1e-12, atol=1e-12)


def test_dbsmc_one_division_form_equals_plain_form(rng):
    """u = (w det - n_f)/n_g is (1/g2)(w - f2) (eq. 25) to rounding, guard inactive and active."""
    for Delta in (5.0, 0.0):
        c = dipc.DBSMC(Delta=Delta)
        for _ in range(200):
            x = rng.uniform([-1, -1, -0.45, -2, -0.45, -2], [1, 1, 0.45, 2, 0.45, 2])
            s = c.signals(x)
            f, g = dipc.model.affine_terms(x, c.model)
            sw = np.clip(s["s_d2"] / Delta, -1, 1) if Delta > 0 else np.sign(s["s_d2"])
            w = -s["e2"] - c.c2 * x[5] - c.c3 * s["s_d2"] - c.C * sw
            g2 = g[2] if abs(g[2]) >= c.g2_min else math.copysign(c.g2_min, g[2])
            plain = (w - f[2]) / g2
            assert c(0.0, x) == pytest.approx(plain, rel=1e-10, abs=1e-10)


def test_rk4_step_with_large_stage_offsets_is_the_textbook_step():
    """Where a stage offset reaches SHIFT_POLY_MAX the step uses libm at every stage: it is then
    exactly the textbook RK4 step with `derivative` (which calls libm itself)."""
    P = dipc.DIPCParams().as_array()
    x = (0.1, -0.3, 0.2, 150.0, -0.1, 40.0)
    h = 1e-3
    r, m = kernels.rk4_stages(x, 5.0, P, h, math.sin(x[2]), math.cos(x[2]), math.sin(x[4]), math.cos(x[4]), False)
    assert m >= kernels.SHIFT_POLY_MAX
    k1 = kernels.derivative(x, 5.0, P)
    k2 = kernels.derivative(tuple(x[i] + 0.5 * h * k1[i] for i in range(6)), 5.0, P)
    k3 = kernels.derivative(tuple(x[i] + 0.5 * h * k2[i] for i in range(6)), 5.0, P)
    k4 = kernels.derivative(tuple(x[i] + h * k3[i] for i in range(6)), 5.0, P)
    ref = tuple(x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(6))
    assert kernels.rk4_step(x, 5.0, P, h) == ref


def test_rk4_step_with_small_offsets_matches_the_textbook_step():
    P = dipc.DIPCParams().as_array()
    x = (0.1, -0.3, 0.2, 1.5, -0.1, 0.4)
    h = 1e-3
    k1 = kernels.derivative(x, 5.0, P)
    k2 = kernels.derivative(tuple(x[i] + 0.5 * h * k1[i] for i in range(6)), 5.0, P)
    k3 = kernels.derivative(tuple(x[i] + 0.5 * h * k2[i] for i in range(6)), 5.0, P)
    k4 = kernels.derivative(tuple(x[i] + h * k3[i] for i in range(6)), 5.0, P)
    ref = np.array([x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(6)])
    got = np.array(kernels.rk4_step(x, 5.0, P, h))
    assert np.max(np.abs(got - ref) / np.maximum(1.0, np.abs(ref))) <= 4e-16
