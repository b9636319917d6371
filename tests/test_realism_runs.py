"""Realism in every path (numpy loop, compiled single run, batch): each effect off reproduces the
ideal run exactly, a delay of d periods shifts what the controller sees by exactly d samples, the
same seed gives the same noise everywhere, and each effect does what docs/realism.md says."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dipc
from dipc import Realism, kernels
from dipc.sim.batch import simulate_batch
from dipc.tables import PAPER_X0

X0 = np.array(PAPER_X0)
FRICTION = {"b0": 0.5, "b1": 0.002, "b2": 0.002, "cf0": 0.3, "cf1": 0.001, "cf2": 0.001}
ALL_ON = Realism(tau_u=0.005, du_max=2000.0, delay=0.002, noise_std=1e-4, velocity="diff", velocity_cutoff=100.0)


def _same(a, b):
    assert a.status == b.status
    assert a.x.tobytes() == b.x.tobytes() and a.u.tobytes() == b.u.tobytes() and a.u_cmd.tobytes() == b.u_cmd.tobytes()


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
@pytest.mark.parametrize(
    "realism",
    [Realism(), Realism(tau_u=0.0), Realism(delay=0.0), Realism(noise_std=0.0), Realism(noise_std=[0.0] * 6)],
)
def test_effect_off_is_the_ideal_run(backend, realism):
    ideal = dipc.simulate(dipc.DBSMC(), X0, t_final=1.0, backend=backend)
    run = dipc.simulate(dipc.DBSMC(), X0, t_final=1.0, backend=backend, realism=realism, seed=3)
    _same(run, ideal)
    assert run.y is None and "realism" not in run.settings
    zero_friction = dipc.simulate(dipc.DBSMC(), X0, t_final=1.0, backend=backend, params=dipc.DIPCParams(b0=0.0))
    _same(zero_friction, ideal)


def test_pipeline_with_every_effect_zero_is_the_ideal_run():
    """The realistic code path itself (the sensor stage and its delay buffer forced on, every
    effect 0) computes the ideal run bit for bit (the actuator is tested on its exact solution)."""
    from dipc import engine

    ctrl = dipc.LQR()
    ideal = dipc.simulate(ctrl, X0, t_final=1.0, backend="compiled")
    rp = Realism().packed(1e-3)
    rp[kernels.RL_SENSE] = 1.0
    n = 1000
    law, cp = engine.controller_spec(ctrl)
    xs, us, ucs, ys = np.empty((n + 1, 6)), np.empty(n + 1), np.empty(n + 1), np.empty((n + 1, 6))
    P = dipc.DIPCParams().as_array()
    args = (cp, X0, P, None, rp, None, n, 1e-3, 1, np.empty(0), np.empty(0), np.uint64(0), -1.0, -1.0)
    engine.for_law(law, cp.size).single.run_one(*args, math.pi / 2, np.zeros(3), 1, xs, us, ucs, ys, np.empty(0))
    assert xs.tobytes() == ideal.x.tobytes() and us.tobytes() == ideal.u.tobytes()
    assert ys.tobytes() == xs.tobytes()


@pytest.mark.parametrize("d", [1, 3, 10])
def test_delay_shifts_what_the_controller_sees(d):
    for backend in ("numpy", "compiled"):
        run = dipc.simulate(dipc.LQR(), X0, t_final=0.5, backend=backend, realism=Realism(delay=d * 1e-3))
        assert run.status == "ok"
        k = np.arange(run.t.size)
        assert np.array_equal(run.y, run.x[np.maximum(k - d, 0)])  # the first d+1 samples see x_0
        ctrl = dipc.LQR()
        assert all(run.u_cmd[i] == ctrl(0.0, run.y[i]) for i in (0, d, d + 5, run.t.size - 1))


@pytest.mark.parametrize("every", [1, 3])
@pytest.mark.parametrize(
    ("t_final", "d"), [(0.5, 0), (0.5, 2), (0.5, 3), (0.003, 2), (0.003, 3), (0.001, 0), (0.001, 1)]
)
def test_seen_measurements_are_the_same_on_both_paths(t_final, d, every):
    """What the controller saw (``run.y``), numpy loop against compiled run, on a grid of
    ``record_every``, for runs that settle, that fall (the failed sample saw nothing: NaN) and that
    are shorter than the delay (the compiled run delays the command, the numpy loop the measurement)."""
    realism = Realism(delay=d * 1e-3, noise_std=1e-4) if d else Realism(noise_std=1e-4)
    for x0, limit in ((X0, None), (np.array([0.0, 0.0, 0.5, 0.0, 0.5, 0.0]), 0.5)):
        runs = [
            dipc.simulate(
                dipc.LQR(),
                x0,
                t_final=t_final,
                realism=realism,
                seed=2,
                track_limit=limit,
                backend=b,
                record_every=every,
            )
            for b in ("numpy", "compiled")
        ]
        a, b = runs
        _same(a, b)
        assert a.y.shape == b.y.shape and np.array_equal(a.y, b.y, equal_nan=True)
        if a.status != "ok":
            assert np.all(np.isnan(b.y[-1]))


@pytest.mark.parametrize("realism", [ALL_ON, Realism(noise_std=[1e-3, 1e-2, 1e-3, 1e-2, 1e-3, 1e-2])])
def test_same_seed_same_noise_on_every_path(realism):
    p = dipc.DIPCParams(**FRICTION)
    seeds = dipc.sim.batch.derive_seeds(11, 3)
    runs = {}
    for backend in ("numpy", "compiled"):
        runs[backend] = [
            dipc.simulate(dipc.DBSMC(), X0, params=p, t_final=0.5, realism=realism, seed=int(s), backend=backend)
            for s in seeds
        ]
    for a, b in zip(runs["numpy"], runs["compiled"]):
        _same(a, b)
        assert a.y.tobytes() == b.y.tobytes()
    assert runs["compiled"][0].y.tobytes() != runs["compiled"][1].y.tobytes()  # different seeds differ
    batch = simulate_batch(dipc.DBSMC(), np.tile(X0, (3, 1)), params=p, t_final=0.5, realism=realism, seed=11)
    for i, r in enumerate(runs["compiled"]):
        assert batch.x_final[i].tobytes() == r.x[-1].tobytes()
    per_run = simulate_batch(
        dipc.DBSMC(), np.tile(X0, (3, 1)), params=p, t_final=0.5, realism=[realism, Realism(), realism], seed=11
    )
    assert per_run.x_final[0].tobytes() == batch.x_final[0].tobytes()
    ideal = dipc.simulate(dipc.DBSMC(), X0, params=p, t_final=0.5)
    assert per_run.x_final[1].tobytes() == ideal.x[-1].tobytes()


def test_noise_statistics_and_components():
    std = np.array([1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3])
    run = dipc.simulate(dipc.LQR(), X0, t_final=10.0, realism=Realism(noise_std=std), seed=5)
    e = run.y - run.x
    np.testing.assert_allclose(e.std(axis=0), std, rtol=0.03)
    assert np.all(np.abs(e.mean(axis=0)) < 4 * std / np.sqrt(e.shape[0]))
    c = np.corrcoef(e.T)
    assert np.max(np.abs(c - np.eye(6))) < 0.05
    with np.errstate(over="ignore"):
        rp = Realism(noise_std=std).packed(1e-3)
        ss = kernels.sensor_seed(np.uint64(5))
        assert np.allclose(e[7], kernels.sensor_noise(ss, 7, rp), rtol=1e-9, atol=1e-15)


def test_quantisation_and_differenced_velocities():
    q0, qp = 1e-4, 2 * np.pi / 4096
    run = dipc.simulate(dipc.DBSMC(), X0, t_final=2.0, realism=Realism(quant_x0=q0, quant_phi=qp, velocity="diff"))
    assert run.status == "ok"
    for col, q in ((0, q0), (2, qp), (4, qp)):
        assert np.allclose(run.y[:, col] / q, np.round(run.y[:, col] / q), atol=1e-6)
        assert np.max(np.abs(run.y[:, col] - run.x[:, col])) <= 0.5 * q * (1 + 1e-9)
        v = np.diff(run.y[:, col]) / 1e-3
        np.testing.assert_allclose(run.y[1:, col + 1], v, rtol=1e-12, atol=1e-9)
    assert np.array_equal(run.y[0, [1, 3, 5]], X0[[1, 3, 5]])
    # the low-pass: v_k = v_{k-1} + a (raw - v_{k-1}), a = 1 - exp(-2 pi fc dt)
    fc = 50.0
    filt = dipc.simulate(dipc.DBSMC(), X0, t_final=0.3, realism=Realism(velocity="diff", velocity_cutoff=fc))
    a = 1 - np.exp(-2 * np.pi * fc * 1e-3)
    raw = np.diff(filt.y[:, 2]) / 1e-3
    np.testing.assert_allclose(filt.y[1:, 3], filt.y[:-1, 3] + a * (raw - filt.y[:-1, 3]), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_differenced_velocity_is_the_difference_times_the_reciprocal(backend):
    """The documented arithmetic, bit for bit on both paths: ``raw = (p_k - p_{k-1}) * (1 / dt)``
    (the reciprocal rounded once, docs/realism.md), then ``v_k = v_{k-1} + a (raw - v_{k-1})``."""
    dt, fc = 1e-3, 80.0
    r = Realism(velocity="diff", velocity_cutoff=fc, noise_std=(1e-4, 0.0, 1e-4, 0.0, 1e-4, 0.0))
    run = dipc.simulate(dipc.DBSMC(), X0, t_final=0.5, dt=dt, realism=r, seed=3, backend=backend)
    a = r.packed(dt, 1, run.y.shape[0] - 1)[kernels.RL_ALPHA]
    for col in (0, 2, 4):
        p, v = run.y[:, col], run.y[:, col + 1]
        raw = (p[1:] - p[:-1]) * (1.0 / dt)
        assert np.array_equal(v[1:], v[:-1] + a * (raw - v[:-1]))
        assert not np.array_equal(raw, (p[1:] - p[:-1]) / dt)  # the two roundings do differ somewhere


def test_actuator_lag_and_slew_limit_exact():
    """A constant command: the applied force is the exact first-order response, the slew limit a ramp."""

    def push(_t, _x):
        return 2.0

    tau = 0.02
    run = dipc.simulate(push, np.zeros(6), t_final=0.1, realism=Realism(tau_u=tau), backend="numpy")
    t = run.t
    np.testing.assert_allclose(run.u, 2.0 * (1.0 - np.exp(-t / tau)), rtol=0, atol=1e-14)
    ramp = dipc.simulate(push, np.zeros(6), t_final=0.1, realism=Realism(du_max=50.0), backend="numpy")
    np.testing.assert_allclose(ramp.u, np.minimum(50.0 * t, 2.0), atol=1e-14)
    both = dipc.simulate(push, np.zeros(6), t_final=0.2, realism=Realism(tau_u=tau, du_max=50.0), backend="numpy")
    assert np.all(np.diff(both.u) <= 50.0 * 1e-3 * (1 + 1e-12))  # never faster than the slew limit
    assert np.all(np.diff(both.u) >= 0) and both.u[-1] == pytest.approx(2.0, abs=1e-3)
    # the lagged force drives the plant: the momentum conjugate to x0 (x0 is cyclic) gains the
    # impulse of the applied force, integral of 2 (1 - exp(-t / tau))
    run = dipc.simulate(push, np.zeros(6), t_final=0.1, realism=Realism(tau_u=tau), substeps=4, backend="numpy")
    impulse = 2.0 * (0.1 - tau * (1 - np.exp(-0.1 / tau)))
    x = run.x[-1]
    p = dipc.model.mass_matrix(x[2], x[4], dipc.DIPCParams())[0] @ x[[1, 3, 5]]
    assert p == pytest.approx(impulse, rel=1e-9)


def test_viscous_friction_run_agrees_with_dop853():
    p = dipc.DIPCParams(b0=0.8, b1=0.005, b2=0.004)
    ctrl = dipc.LQR()
    run = dipc.simulate(ctrl, X0, params=p, t_final=1.0)
    xr = dipc.simulate_reference(ctrl, X0, params=p, t_final=1.0).x  # a SimResult (issue 9)
    assert np.max(np.abs(run.x - xr)) < 1e-8
    assert np.max(np.abs(run.x - dipc.simulate(ctrl, X0, t_final=1.0).x)) > 1e-4  # the friction matters


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_friction_dissipates_along_rk4_runs(backend):
    """u = 0, friction at the top of the documented range, 1 ms RK4: the energy never rises (stable)."""
    top = {"b0": 5.0, "b1": 0.05, "b2": 0.05, "cf0": 10.0, "cf1": 0.05, "cf2": 0.05}
    for fr in (FRICTION, top, {"cf2": 0.05}, {"cf0": 10.0}):
        p = dipc.DIPCParams(**fr)
        x0 = np.array([0.0, 1.0, 1.0, -3.0, -1.0, 4.0])
        run = dipc.simulate(None, x0, params=p, t_final=2.0, backend=backend)
        E = np.array([dipc.model.energy(x, p) for x in run.x[: run.t.size]])
        assert np.all(np.diff(E) <= 1e-9), (fr, np.max(np.diff(E)))


def test_bad_realism_arguments():
    with pytest.raises(ValueError, match=r"Realism\.delay.*whole number"):
        dipc.simulate(dipc.LQR(), X0, t_final=0.1, realism=Realism(delay=0.0015))
    with pytest.raises(ValueError, match=r"Realism\.delay.*longer than the run"):
        dipc.simulate(dipc.LQR(), X0, t_final=0.01, realism=Realism(delay=0.02))
    with pytest.raises(ValueError, match="realism"):
        dipc.simulate(dipc.LQR(), X0, t_final=0.1, realism={"tau_u": 0.1})
    with pytest.raises(ValueError, match="seed"):
        simulate_batch(dipc.LQR(), X0, t_final=0.1, realism=Realism(noise_std=1e-3))


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_a_run_with_sensor_noise_needs_a_seed_as_a_batch_does(backend):
    noisy = Realism(noise_std=1e-3)
    with pytest.raises(ValueError, match=r"^seed is required for realism with noise_std > 0"):
        dipc.simulate(dipc.LQR(), X0, t_final=0.1, realism=noisy, backend=backend)
    assert dipc.simulate(dipc.LQR(), X0, t_final=0.1, realism=noisy, seed=0, backend=backend).seed == 0
    # no noise the controller sees: no seed needed (differenced velocities drop the velocities' noise)
    quiet = Realism(velocity="diff", noise_std=(0.0, 1e-3, 0.0, 1e-3, 0.0, 1e-3))
    assert not quiet.has_noise and noisy.has_noise
    assert dipc.simulate(dipc.LQR(), X0, t_final=0.1, realism=quiet, backend=backend).seed is None
    simulate_batch(dipc.LQR(), X0, t_final=0.1, realism=quiet)  # the batch's rule is the same


def test_metadata_and_json_record_the_realism():
    run = dipc.simulate(dipc.LQR(), X0, t_final=0.1, realism=ALL_ON, seed=2)
    meta = run.metadata()
    assert meta["integration"]["realism"] == ALL_ON.to_dict() and meta["seed"] == 2
    doc = run.to_dict()
    assert doc["phi1"] == run.x[:, 2].tolist() and doc["measured_phi1"] == run.y[:, 2].tolist()


def test_batch_lanes_with_friction_and_realism_equal_one_by_one():
    """A batch that mixes ideal runs (lock-step lanes) with runs with friction and realism (one by one)
    gives the single runs' summaries bit for bit, for mixed controllers, plants, realisms, substeps
    and lane refills, and the split is as documented."""
    rng = np.random.default_rng(0)
    N = 11
    x0s = np.tile(X0, (N, 1))
    x0s[:, 2] += rng.uniform(-0.2, 0.2, N)
    plants = [dipc.DIPCParams(**FRICTION) if i % 3 else dipc.DIPCParams() for i in range(N)]
    kinds = [Realism(), Realism(tau_u=0.01), Realism(delay=0.003), Realism(noise_std=1e-3), ALL_ON]
    reals = [kinds[i % len(kinds)] for i in range(N)]
    ctrls = [(dipc.DBSMC(), dipc.LQR(), dipc.SMC())[i % 3] for i in range(N)]
    kw = {"params": plants, "realism": reals, "t_final": 1.0, "seed": 5, "substeps": 2}
    a = simulate_batch(ctrls, x0s, **kw)
    b = simulate_batch(ctrls, x0s, lanes=1, **kw)
    c = simulate_batch(ctrls, x0s, lanes=3, **kw)
    for k in a.metrics:
        assert a.metrics[k].tobytes() == b.metrics[k].tobytes() == c.metrics[k].tobytes(), k
    assert a.x_final.tobytes() == b.x_final.tobytes() == c.x_final.tobytes()
    seeds = dipc.sim.batch.derive_seeds(5, N)
    for i in (0, 4, 7):
        r = dipc.simulate(
            ctrls[i], x0s[i], params=plants[i], t_final=1.0, substeps=2, realism=reals[i], seed=int(seeds[i])
        )
        assert a.x_final[i].tobytes() == r.x[-1].tobytes()


def test_realistic_runs_split():
    """engine.realistic_runs: friction in the plant or a non-ideal realism sends a run one by one."""
    from dipc.engine import realistic_runs

    Fs = np.zeros((4, 6))
    Fs[1, 3] = 0.1
    rps = np.stack([Realism().packed(1e-3), Realism().packed(1e-3), Realism(tau_u=0.01).packed(1e-3)] * 2)[:4]
    rps[3] = Realism(noise_std=1e-3).packed(1e-3)
    assert realistic_runs(4, Fs, rps).tolist() == [False, True, True, True]
    assert realistic_runs(4, None, None).tolist() == [False] * 4
    assert realistic_runs(3, Fs[:1], None).tolist() == [False] * 3  # a shared frictionless plant


def test_quantisation_is_compiled_only_where_a_run_quantises():
    """kernels.quantizing: the packed realism when an encoder quantises, else None (numba then leaves
    the rounding out); a batch mixing quantised and unquantised runs gives each its own single run."""
    plain, quant = Realism(noise_std=1e-4).packed(1e-3), Realism(quant_phi=1e-3).packed(1e-3)
    assert kernels.quantizing(None) is None and kernels.quantizing(plain) is None
    assert kernels.quantizing(quant) is quant
    both = np.stack([plain, quant])
    assert kernels.quantizing(both) is both and kernels.quantizing(both[:1]) is None
    reals = [Realism(noise_std=1e-4), Realism(quant_x0=1e-4), Realism(quant_phi=2e-3, delay=0.002), Realism()]
    x0s = np.array([X0 * s for s in (1.0, 0.5, -1.0, 0.8)])
    batch = simulate_batch(dipc.LQR(), x0s, t_final=1.0, realism=reals, seed=3)
    seeds = dipc.sim.batch.derive_seeds(3, 4)
    for i, r in enumerate(reals):
        run = dipc.simulate(dipc.LQR(), x0s[i], t_final=1.0, realism=r, seed=int(seeds[i]), backend="compiled")
        assert batch.x_final[i].tobytes() == run.x[-1].tobytes()
    quantised = dipc.simulate(dipc.LQR(), x0s[2], t_final=1.0, realism=reals[2], seed=int(seeds[2]))
    steps = quantised.y[:, [2, 4]] / 2e-3
    assert np.array_equal(steps, np.round(steps))  # the angles seen are whole encoder steps


def _random_realism(rng) -> dict:
    kw = {}
    if rng.random() < 0.5:
        kw["tau_u"] = float(rng.choice([0.002, 0.01]))
    if rng.random() < 0.3:
        kw["du_max"] = float(rng.choice([50.0, 2000.0]))
    if rng.random() < 0.5:
        kw["delay"] = float(rng.integers(1, 5)) * 1e-3
    if rng.random() < 0.5:
        kw["noise_std"] = float(rng.choice([1e-4, 1e-3]))
    if rng.random() < 0.3:
        kw["quant_x0"] = 1e-4
    if rng.random() < 0.3:
        kw["quant_phi"] = 2 * np.pi / 4096
    if rng.random() < 0.4:
        kw["velocity"] = "diff"
        if rng.random() < 0.5:
            kw["velocity_cutoff"] = 50.0
    return kw


def test_random_configurations_agree_on_every_path():
    """Random mixes of every effect, plant friction, saturation, track limit, record grid and
    controller (settling and falling runs): the numpy loop, the compiled run and the batch give the
    same trajectories, forces, commands, measurements and status bit for bit."""
    rng = np.random.default_rng(0)
    runs = []
    for trial in range(24):
        ctrl = (dipc.LQR(), dipc.DBSMC(), dipc.SMC())[trial % 3]
        x0 = np.array([0.0, 0.0, rng.uniform(-0.4, 0.4), 0.0, rng.uniform(-0.4, 0.4), 0.0])
        p = dipc.DIPCParams(b0=float(rng.choice([0.0, 0.5])), cf0=float(rng.choice([0.0, 0.3])), b2=0.002)
        kw = dict(
            t_final=float(rng.choice([0.05, 0.5])),
            realism=Realism(**_random_realism(rng)),
            seed=int(rng.integers(100)),
            params=p,
            u_max=float(rng.choice([20.0, 1e9])),
            track_limit=float(rng.choice([0.3, 5.0])),
        )
        every = int(rng.choice([1, 2, 7]))
        a, b = (dipc.simulate(ctrl, x0, backend=be, record_every=every, **kw) for be in ("numpy", "compiled"))
        _same(a, b)
        assert a.t.tobytes() == b.t.tobytes()
        assert (a.y is None) == (b.y is None) and (a.y is None or np.array_equal(a.y, b.y, equal_nan=True))
        runs.append((ctrl, x0, kw, b))
    assert {r[3].status for r in runs} >= {"ok", "fell"}
    for ctrl, x0, kw, single in runs[:12]:
        seed = kw.pop("seed")
        batch = simulate_batch(ctrl, x0[None, :], seeds=np.array([seed], dtype=np.uint64), **kw)
        assert batch.x_final[0].tobytes() == single.x[-1].tobytes()
        assert batch.status[0] == single.status


def test_the_measured_record_is_optional_and_changes_nothing_else():
    """``engine.simulate_one(..., measured=False)`` (the bench row's records): the same run, bit for
    bit, without the measured states."""
    from dipc import engine

    plant = dipc.DIPCParams().replace(**FRICTION)
    args = (dipc.DBSMC(), X0, plant, 500, 1e-3, 1, np.zeros(500), None, None, ALL_ON, 4)
    with_y = engine.simulate_one(*args)
    without = engine.simulate_one(*args, measured=False)
    assert with_y[5] is not None and with_y[5].shape == with_y[0].shape and without[5] is None
    for a, b in zip(with_y[:5], without[:5], strict=True):
        assert np.array_equal(a, b)
