"""dipc.analysis.margins: closed-form loops, the eigenvalue meaning of the gain margins, and the delay
margin against simulated delay sweeps (a linear loop with an exact input delay, and dipc.simulate on
the nonlinear plant with the realism delay, dipc.Realism(delay=...))."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.linalg

import dipc
from dipc.analysis.margins import MARGIN_KEYS, controller_margins, loop_polynomials, margins

CONTROLLERS = ("dbsmc", "lqr", "smc")


@pytest.mark.parametrize(("a", "k"), [(1.0, 3.0), (2.0, 2.5), (0.5, 10.0)])
def test_unstable_first_order_loop_closed_form(a, k):
    """L(s) = k / (s - a), k > a > 0 (x' = a x - k x(t - tau)): stable for gains above a/k, at any
    larger gain; crossover w = sqrt(k^2 - a^2), phase margin atan(w / a), delay margin
    arccos(a / k) / w (the classical result for x' = a x - k x(t - tau))."""
    m = margins([[a]], [1.0], [k])
    w = math.sqrt(k * k - a * a)
    assert m.stable
    assert m.gain_lower == pytest.approx(a / k, rel=1e-12)
    assert m.gain_upper == math.inf
    assert m.crossover_rad_s == pytest.approx((w,), rel=1e-10)
    assert m.phase_deg == pytest.approx(math.degrees(math.atan(w / a)), rel=1e-10)
    assert m.delay_s == pytest.approx(math.acos(a / k) / w, rel=1e-10)


def test_third_order_loop_gain_interval_routh():
    """L(s) = 8 / ((s - 1)(s + 2)(s + 3)): the characteristic polynomial s^3 + 4 s^2 + s - 6 + 8 g is
    Hurwitz (Routh) exactly for 6 < 8 g < 10, with the phase crossover at w = 1."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [6.0, -1.0, -4.0]])  # companion of (s-1)(s+2)(s+3)
    m = margins(A, [0.0, 0.0, 1.0], [8.0, 0.0, 0.0])
    assert m.gain_lower == pytest.approx(0.75, rel=1e-12)
    assert m.gain_upper == pytest.approx(1.25, rel=1e-12)
    assert m.phase_crossover_rad_s == pytest.approx((0.0, 1.0), abs=1e-12)


def test_stable_third_order_loop():
    """L(s) = K / (s + 1)^3: stable for -1 < g K < 8 (phase crossover at sqrt(3))."""
    K = 2.0
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -3.0, -3.0]])
    m = margins(A, [0.0, 0.0, 1.0], [K, 0.0, 0.0])
    assert m.gain_lower == pytest.approx(-1.0 / K, rel=1e-12)
    assert m.gain_upper == pytest.approx(8.0 / K, rel=1e-12)
    w = math.sqrt(K ** (2 / 3) - 1.0)  # |L| = 1
    assert m.crossover_rad_s == pytest.approx((w,), rel=1e-10)
    assert m.phase_deg == pytest.approx(180.0 - 3 * math.degrees(math.atan(w)), rel=1e-10)


def test_loop_polynomials_match_the_transfer_function(rng):
    A = rng.normal(size=(4, 4))
    b, c = rng.normal(size=4), rng.normal(size=4)
    N, D = loop_polynomials(A, b, c)
    for s in (0.3j, 1.0 + 2.0j, -0.5 + 0.1j):
        direct = c @ np.linalg.solve(s * np.eye(4) - A, b)
        assert np.polynomial.polynomial.polyval(s, N) / np.polynomial.polynomial.polyval(s, D) == pytest.approx(direct)


def test_unstable_closed_loop_has_no_margins():
    m = margins([[1.0]], [1.0], [0.5])  # k < a: unstable at gain 1
    assert not m.stable and all(v is None for v in (m.to_dict()[k] for k in MARGIN_KEYS))


@pytest.mark.parametrize("name", CONTROLLERS)
def test_gain_margins_are_where_eigenvalues_cross(name):
    ctrl = dipc.make_controller(name)
    A, B = dipc.model.linearize(ctrl.model)
    K = ctrl.gain_at_upright()
    m = controller_margins(ctrl)
    assert m.stable and 0.0 < m.gain_lower < 1.0

    def abscissa(g):
        return float(np.max(np.linalg.eigvals(A + g * np.outer(B[:, 0], K)).real))

    assert abscissa(m.gain_lower * 1.001) < 0 < abscissa(m.gain_lower * 0.999)
    for g in np.linspace(m.gain_lower * 1.001, min(m.gain_upper, 5.0) * 0.999, 50):
        assert abscissa(g) < 0
    if math.isfinite(m.gain_upper):
        assert abscissa(m.gain_upper * 1.001) > 0
    d = m.to_dict()
    assert set(MARGIN_KEYS) <= set(d) and d["gain_upper"] == (None if math.isinf(m.gain_upper) else m.gain_upper)


def _delayed_linear_growth(A, B, K, tau, h=1e-4, t_final=10.0) -> float:
    """Amplitude ratio (last second / first second) of x' = A x + B K x(t - tau), ZOH at h."""
    n = A.shape[0]
    M = scipy.linalg.expm(np.block([[A, B], [np.zeros((1, n + 1))]]) * h)
    Ad, Bd = M[:n, :n], M[:n, n:] @ K[None, :]
    d = int(round(tau / h))
    steps = int(round(t_final / h))
    x = np.zeros((steps + 1, n))
    x[0, 2] = 1e-3
    for k in range(steps):
        x[k + 1] = Ad @ x[k] + Bd @ x[max(k - d, 0)]
    per_s = int(round(1.0 / h))
    return float(np.max(np.abs(x[-per_s:])) / np.max(np.abs(x[:per_s])))


@pytest.mark.parametrize("name", CONTROLLERS)
def test_delay_margin_against_a_linear_delay_sweep(name):
    """The linear loop with an exact input delay (sampled at 0.1 ms) decays below the delay margin
    and grows above it."""
    ctrl = dipc.make_controller(name)
    A, B = dipc.model.linearize(ctrl.model)
    tau = controller_margins(ctrl).delay_s
    assert 0.0 < tau < 1.0
    assert _delayed_linear_growth(A, B, ctrl.gain_at_upright(), 0.9 * tau) < 1.0
    assert _delayed_linear_growth(A, B, ctrl.gain_at_upright(), 1.1 * tau) > 1.0


@pytest.mark.parametrize("name", CONTROLLERS)
def test_delay_margin_against_simulated_delay_sweep(name):
    """dipc.simulate on the nonlinear plant with the realism delay (the controller sees the state
    measured a whole number of 1 ms periods earlier) from a small tilt: it settles with a delay of
    0.8 x the margin and falls with 1.2 x the margin."""
    ctrl = dipc.make_controller(name)
    tau = controller_margins(ctrl).delay_s
    x0 = np.array([0.0, 0.0, 0.01, 0.0, 0.0, 0.0])
    outcome = {}
    for f in (0.8, 1.2):
        delay = round(f * tau / 1e-3) * 1e-3
        run = dipc.simulate(ctrl, x0, t_final=10.0, realism=dipc.Realism(delay=delay))
        outcome[f] = (run.status, float(np.max(np.abs(run.x[-1000:, 2]))))
    assert outcome[0.8][0] == "ok" and outcome[0.8][1] < 1e-3, outcome
    assert outcome[1.2][0] == "fell", outcome


@pytest.mark.parametrize("name", CONTROLLERS)
def test_delay_sweep_brackets_the_margin_to_a_period(name):
    """Sweeping the realism delay period by period (1 ms periods; the zero-order hold adds about half
    a period of lag): the loop stops settling at the first delay within one period of the margin."""
    ctrl = dipc.make_controller(name)
    tau = controller_margins(ctrl).delay_s
    x0 = np.array([0.0, 0.0, 0.01, 0.0, 0.0, 0.0])
    settles = {}
    for periods in range(int(tau / 1e-3) - 2, int(tau / 1e-3) + 3):
        run = dipc.simulate(ctrl, x0, t_final=20.0, realism=dipc.Realism(delay=periods * 1e-3))
        late, early = np.max(np.abs(run.x[-2000:, 2])), np.max(np.abs(run.x[:2000, 2]))
        settles[periods] = run.status == "ok" and late < early
    first_bad = min(p for p, ok in settles.items() if not ok)
    assert all(settles[p] for p in settles if p < first_bad), settles
    assert abs((first_bad - 0.5) * 1e-3 - tau) <= 1e-3, (first_bad, tau, settles)


def test_dipc_analyze_reports_the_margins(tmp_path, capsys):
    from dipc.cli import main

    out = tmp_path / "a.json"
    assert main(["analyze", "--controller", "smc", "--no-run", "--json", str(out)]) == 0
    printed = capsys.readouterr().out
    m = controller_margins(dipc.make_controller("smc"))
    assert (
        f"gain x{m.gain_lower:.4g} .. x{m.gain_upper:.4g}" in printed and f"delay {1e3 * m.delay_s:.2f} ms" in printed
    )
    doc = json.loads(out.read_text())["margins"]
    assert {k: doc[k] for k in MARGIN_KEYS} == {k: getattr(m, k) for k in MARGIN_KEYS}
    assert main(["analyze", "--controller", "lqr", "--no-run", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["margins"]["gain_upper"] is None  # unbounded
    assert "x0.1295 .. xinf" in capsys.readouterr().out


def test_dipc_analyze_unstable_loop_has_no_margins(capsys):
    from dipc.analysis.summary import analyze_controller
    from dipc.cli import main

    assert main(["analyze", "--controller", "dbsmc", "--set", "Delta=1", "--no-run"]) == 0
    assert "none, the linearized closed loop is unstable" in capsys.readouterr().out
    doc = analyze_controller(dipc.DBSMC(Delta=1.0), dipc.DIPCParams())["margins"]
    assert doc["stable"] is False and all(doc[k] is None for k in MARGIN_KEYS)
