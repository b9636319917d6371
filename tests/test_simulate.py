"""The simulator: RK4 accuracy and order, energy conservation, agreement with an independent
DOP853 reference, failure handling, numpy/compiled equivalence, saturation and disturbance,
argument validation and determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import dipc
from dipc import engine
from dipc.sim.loop import rk4_step as _rk4_step

#: A tumbling, chaotic motion (both links swing over the top): a demanding energy test.
TUMBLING = np.array([0.0, 0.3, 0.6, -1.0, -0.4, 1.5])
#: Oscillation about the hanging position: smooth, for the convergence order.
HANGING = np.array([0.0, 0.2, math.pi - 0.5, 0.5, math.pi + 0.4, -0.4])


def _integrate(x, u, P, h, n, path):
    """n fixed RK4 steps of the plant alone (no fall check), via the numpy or the compiled step."""
    x = np.array(x, dtype=np.float64)
    out = np.empty(6)
    for _ in range(n):
        if path == "compiled":
            engine.rk4_step(x, u, P, h, out)
            x = out.copy()
        else:
            x = _rk4_step(x, u, P, h)
    return x


# ---------------------------------------------------------------- energy


@pytest.mark.parametrize("path", ["numpy", "compiled"])
def test_energy_conserved_unforced(params, path):
    """u = 0: 10 s at h = 1 ms of a tumbling motion, relative energy drift <= 1e-7."""
    E0 = dipc.model.energy(TUMBLING, params)
    x = _integrate(TUMBLING, 0.0, params.as_array(), 1e-3, 10_000, path)
    assert abs(x[2] - TUMBLING[2]) > 1.0  # it really moved through large angles
    assert abs(dipc.model.energy(x, params) - E0) <= 1e-7 * abs(E0)


def test_energy_work_balance_constant_force(params):
    """Constant force u: E(T) - E(0) = u (x0(T) - x0(0)) (the integral of u x0_dot)."""
    u = 4.0
    E0 = dipc.model.energy(TUMBLING, params)
    x = _integrate(TUMBLING, u, params.as_array(), 1e-3, 10_000, "numpy")
    work = u * (x[0] - TUMBLING[0])
    assert abs(work) > 1.0
    assert abs((dipc.model.energy(x, params) - E0) - work) <= 1e-7 * (abs(E0) + abs(work))


# ---------------------------------------------------------------- convergence order


def _order(hs, errs):
    slope, _ = np.polyfit(np.log(hs), np.log(errs), 1)
    return slope


def test_rk4_order_plant(params):
    """Error at t = 2 s against a tight DOP853 solution scales as h^4."""
    T = 2.0
    sol = solve_ivp(
        lambda _t, y: dipc.model.dynamics(y, 0.0, params), (0.0, T), HANGING, method="DOP853", rtol=1e-13, atol=1e-13
    )
    ref = sol.y[:, -1]
    hs = np.array([0.01, 0.005, 0.0025, 0.00125])
    errs = [
        np.max(np.abs(_integrate(HANGING, 0.0, params.as_array(), h, int(round(T / h)), "numpy") - ref)) for h in hs
    ]
    assert abs(_order(hs, errs) - 4.0) <= 0.3, errs


@pytest.mark.parametrize("controller", [dipc.LQR(), dipc.DBSMC()], ids=["lqr", "dbsmc"])
def test_rk4_order_closed_loop(controller):
    """The simulator's substeps refine the same ZOH problem at order 4 (reference: DOP853)."""
    x0 = np.array([0.0, 0.0, 0.2, 0.0, 0.1, 0.0])
    xr = dipc.simulate_reference(controller, x0, t_final=1.0, dt=0.01).x
    subs = np.array([1, 2, 4, 8])
    errs = []
    for s in subs:
        r = dipc.simulate(controller, x0, t_final=1.0, dt=0.01, substeps=int(s))
        assert r.status == "ok"
        errs.append(np.max(np.abs(r.x - xr)))
    assert abs(_order(0.01 / subs, errs) - 4.0) <= 0.3, errs


@pytest.mark.parametrize("controller", [dipc.LQR(), dipc.DBSMC()], ids=["lqr", "dbsmc"])
def test_matches_dop853_reference(controller, paper_x0):
    """dipc.simulate (RK4, 1 ms) vs dipc.simulate_reference (DOP853 on dipc.model) over 1 s."""
    r = dipc.simulate(controller, paper_x0, t_final=1.0, dt=1e-3)
    ref = dipc.simulate_reference(controller, paper_x0, t_final=1.0, dt=1e-3)
    xr = ref.x
    assert r.status == "ok" and ref.status == "ok" and ref.settings["integrator"] == "dop853"
    np.testing.assert_array_equal(r.t, ref.t)
    assert np.max(np.abs(r.u - ref.u)) <= 1e-6
    assert np.max(np.abs(r.x - xr)) <= 1e-8
    assert np.max(np.abs(r.x[-1] - paper_x0)) > 0.1  # the run did something


# ---------------------------------------------------------------- failures


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_fell_when_pendulum_falls(backend):
    r = dipc.simulate(None, [0, 0, 0.1, 0, 0, 0], t_final=5.0, backend=backend)
    assert r.status == "fell" and not r.completed
    ang = np.abs(r.x[:, [2, 4]]).max(axis=1)
    assert ang[-1] > math.pi / 2
    assert np.all(ang[:-1] <= math.pi / 2)
    assert r.t_fail == r.t[-1]
    assert 0.0 < r.t_fail < 5.0
    assert len(r.t) == len(r.x) == len(r.u) == len(r.u_cmd)
    np.testing.assert_allclose(r.t, np.arange(len(r.t)) * 1e-3, rtol=0, atol=1e-12)


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_fell_on_track_limit(backend):
    r = dipc.simulate(dipc.LQR(), [0, 2.0, 0, 0, 0, 0], t_final=5.0, backend=backend, track_limit=0.1)
    assert r.status == "fell" and "track" in r.message
    assert abs(r.x[-1, 0]) > 0.1 and np.all(np.abs(r.x[:-1, 0]) <= 0.1)
    assert np.all(np.abs(r.x[:, [2, 4]]) <= math.pi / 2)
    assert r.t_fail == r.t[-1]
    # the same run without the limit completes
    assert dipc.simulate(dipc.LQR(), [0, 2.0, 0, 0, 0, 0], t_final=1.0, backend=backend).status == "ok"


def test_initial_state_beyond_fall_angle():
    r = dipc.simulate(None, [0, 0, 2.0, 0, 0, 0], t_final=1.0)
    assert r.status == "fell" and r.t_fail == 0.0 and len(r.t) == 1


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_diverged_on_non_finite_control(bad):
    r = dipc.simulate(lambda t, x: bad if t > 0.05 else 0.0, [0, 0, 0.01, 0, 0, 0], t_final=1.0)
    assert r.status == "diverged"
    assert r.t_fail is not None and 0.05 < r.t_fail < 0.06
    assert r.t_fail == r.t[-1]
    assert not np.all(np.isfinite(r.x[-1]))
    assert np.all(np.isfinite(r.x[:-1]))


# ---------------------------------------------------------------- numpy vs compiled


def _controllers():
    return [None, dipc.NoControl(), dipc.LQR(), dipc.DBSMC(), dipc.SMC()]


@pytest.mark.parametrize("controller", _controllers(), ids=["None", "none", "lqr", "dbsmc", "smc"])
@pytest.mark.parametrize("extras", ["plain", "disturbed"])
def test_numpy_and_compiled_identical(controller, extras, paper_x0, rng):
    kw = {"t_final": 1.0, "dt": 1e-3}
    if extras == "disturbed":
        kw.update(disturbance=rng.normal(0.0, 2.0, 1000), u_max=15.0, substeps=2, track_limit=5.0)
    a = dipc.simulate(controller, paper_x0, backend="numpy", **kw)
    b = dipc.simulate(controller, paper_x0, backend="compiled", **kw)
    assert a.settings["backend"] == "numpy" and b.settings["backend"] == "compiled"
    assert a.status == b.status and a.t_fail == b.t_fail
    assert a.x.shape == b.x.shape
    np.testing.assert_array_equal(a.t, b.t)
    for name in ("x", "u", "u_cmd"):
        assert np.max(np.abs(getattr(a, name) - getattr(b, name))) <= 1e-12, name


def test_compiled_rejects_foreign_controller():
    with pytest.raises(ValueError, match="compiled"):
        dipc.simulate(lambda t, x: 0.0, np.zeros(6), t_final=0.01, backend="compiled")


# ---------------------------------------------------------------- saturation and disturbance


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_saturation_then_disturbance(backend, paper_x0):
    def d(t):
        return 3.0 * math.sin(7.0 * t)

    r = dipc.simulate(dipc.DBSMC(), paper_x0, t_final=2.0, u_max=8.0, disturbance=d, backend=backend)
    assert r.status == "ok"
    n = len(r.t) - 1
    dk = np.array([d(tk) for tk in r.t[:n]])
    assert np.max(np.abs(r.u_cmd)) > 8.0  # the saturation is active somewhere
    np.testing.assert_array_equal(r.u[:n], np.clip(r.u_cmd[:n], -8.0, 8.0) + dk)
    # without the disturbance the applied force never exceeds u_max
    r0 = dipc.simulate(dipc.DBSMC(), paper_x0, t_final=2.0, u_max=8.0, backend=backend)
    assert np.max(np.abs(r0.u)) <= 8.0
    np.testing.assert_array_equal(r0.u, np.clip(r0.u_cmd, -8.0, 8.0))


def test_disturbance_changes_the_plant_not_the_command_law(paper_x0):
    """A constant disturbance force equals the same force added by the controller."""
    base = dipc.LQR()
    r1 = dipc.simulate(base, paper_x0, t_final=0.5, disturbance=lambda t: 1.5, backend="numpy")
    r2 = dipc.simulate(lambda t, x: base(t, x) + 1.5, paper_x0, t_final=0.5, backend="numpy")
    np.testing.assert_array_equal(r1.x, r2.x)


def test_unforced_open_loop_is_plant(params):
    """controller None over one period == one RK4 step of the plant with u = 0."""
    x0 = np.array([0.0, 0.1, 0.2, -0.1, 0.1, 0.3])
    r = dipc.simulate(None, x0, t_final=1e-3, dt=1e-3, backend="numpy")
    np.testing.assert_array_equal(r.x[1], _integrate(x0, 0.0, params.as_array(), 1e-3, 1, "numpy"))


# ---------------------------------------------------------------- validation


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"x0": np.zeros(5)}, "x0"),
        ({"x0": np.zeros((6, 1))}, "x0"),
        ({"x0": [0, 0, math.nan, 0, 0, 0]}, "x0"),
        ({"x0": [0, 0, 0, math.inf, 0, 0]}, "x0"),
        ({"t_final": 1.0005}, "t_final"),
        ({"t_final": 0.0}, "t_final"),
        ({"t_final": -1.0}, "t_final"),
        ({"t_final": math.inf}, "t_final"),
        ({"t_final": math.nan}, "t_final"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-3}, "dt"),
        ({"dt": math.nan}, "dt"),
        ({"substeps": 0}, "substeps"),
        ({"substeps": 1.5}, "substeps"),
        ({"u_max": 0.0}, "u_max"),
        ({"u_max": -1.0}, "u_max"),
        ({"u_max": math.nan}, "u_max"),
        ({"track_limit": 0.0}, "track_limit"),
        ({"track_limit": math.inf}, "track_limit"),
        ({"method": "euler"}, "method"),
        ({"backend": "euler"}, "backend"),
        ({"t_final": 1e308}, "t_final"),
        ({"dt": 1e-300}, "t_final"),
        ({"t_final": True}, "t_final"),
        ({"u_max": "5"}, "u_max"),
        ({"u_max": [1.0]}, "u_max"),
        ({"track_limit": "1"}, "track_limit"),
        ({"substeps": True}, "substeps"),
        ({"substeps": 2.0}, "substeps"),
        ({"record_every": 0}, "record_every"),
        ({"record_every": True}, "record_every"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"x0": [0, 0, [1, 2], 0, 0, 0]}, "x0"),
        ({"x0": [0, 0, 0]}, "x0"),
        ({"x0": "abc"}, "x0"),
        ({"params": {"m_c": 1.0}}, "params"),
        ({"controller": 3.0}, "controller"),
        ({"disturbance": np.zeros(10)}, "disturbance"),
        ({"disturbance": np.full(1000, math.nan)}, "disturbance"),
    ],
)
def test_bad_arguments(kwargs, name):
    args = {"controller": None, "x0": np.zeros(6), "t_final": 1.0, "dt": 1e-3}
    args.update(kwargs)
    controller = args.pop("controller")
    x0 = args.pop("x0")
    with pytest.raises(ValueError, match=name):
        dipc.simulate(controller, x0, **args)


# ---------------------------------------------------------------- determinism and bookkeeping


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_deterministic(backend, paper_x0):
    a = dipc.simulate(dipc.DBSMC(), paper_x0, t_final=1.0, backend=backend)
    b = dipc.simulate(dipc.DBSMC(), paper_x0, t_final=1.0, backend=backend)
    for name in ("t", "x", "u", "u_cmd"):
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes()
    assert a.to_dict() == b.to_dict()


def test_result_layout(paper_x0):
    r = dipc.simulate(dipc.LQR(), paper_x0, t_final=0.5, dt=1e-3, seed=7)
    assert r.status == "ok" and r.t_fail is None
    assert r.t.shape == (501,) and r.x.shape == (501, 6) and r.u.shape == (501,)
    assert r.t[-1] == pytest.approx(0.5, abs=1e-12)
    np.testing.assert_array_equal(r.x[0], paper_x0)
    np.testing.assert_array_equal(r.column("phi1"), r.x[:, 2])
    meta = r.metadata()
    assert meta["seed"] == 7 and meta["controller"]["name"] == "lqr"
    assert meta["plant"] == dipc.DIPCParams().to_dict()
    assert meta["integration"]["dt"] == 1e-3 and meta["integration"]["t_final"] == 0.5


def test_x0_not_modified(paper_x0):
    x0 = paper_x0.copy()
    dipc.simulate(dipc.DBSMC(), x0, t_final=0.1)
    np.testing.assert_array_equal(x0, paper_x0)
