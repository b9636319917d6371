"""Issue 14 at the Python API: every bad input a ValueError that names it; bounded runs; long runs
that decay to tiny states stay fast (no subnormals); SimResult and BatchResult agree."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import dipc
from dipc import kernels
from dipc.sim import arguments
from dipc.sim.batch import KernelDisturbance, PackedControllers, simulate_batch, stack_controllers
from dipc.tables import Status, paper_x0

X0 = paper_x0()


# ---------------------------------------------------------------- bounded runs


def test_run_too_big_is_refused_before_allocating_and_names_the_option():
    with pytest.raises(ValueError, match=r"record_every.*t_final|GB") as exc:
        dipc.simulate(dipc.DBSMC(), X0, t_final=1e5, dt=1e-3)
    assert "record_every" in str(exc.value) and "GB" in str(exc.value)
    with pytest.raises(ValueError, match="record_every"):
        dipc.simulate(None, X0, t_final=1.0, dt=1e-9)


def test_batch_trajectories_too_big_are_refused():
    with pytest.raises(ValueError, match="summaries_only"):
        simulate_batch(dipc.DBSMC(), X0, t_final=1e4, n_runs=100, summaries_only=False)


def test_storage_limit_is_one_documented_number():
    assert arguments.MAX_STORED_FLOATS == 2e8
    arguments.check_storage(arguments.MAX_STORED_FLOATS, "x")
    with pytest.raises(ValueError, match="1.6 GB"):
        arguments.check_storage(arguments.MAX_STORED_FLOATS + 1, "x")


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
@pytest.mark.parametrize("every", [1, 7, 50])
def test_record_every_stores_every_kth_and_the_last_sample(backend, every):
    full = dipc.simulate(dipc.DBSMC(), X0, t_final=0.3, backend=backend)
    part = dipc.simulate(dipc.DBSMC(), X0, t_final=0.3, backend=backend, record_every=every)
    idx = arguments.recorded_samples(300, every)
    assert idx[-1] == 300 and part.settings["record_every"] == every
    for name in ("t", "x", "u", "u_cmd"):
        np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[idx])


@pytest.mark.parametrize("backend", ["numpy", "compiled"])
def test_record_every_keeps_the_failing_sample(backend):
    full = dipc.simulate(None, [0, 0, 0.3, 0, 0, 0], t_final=5.0, backend=backend)
    part = dipc.simulate(None, [0, 0, 0.3, 0, 0, 0], t_final=5.0, backend=backend, record_every=100)
    assert full.status == part.status == "fell" and full.t_fail == part.t_fail
    k = int(round(full.t_fail / 1e-3))
    assert k % 100 != 0
    np.testing.assert_array_equal(part.x[-1], full.x[-1])
    np.testing.assert_array_equal(part.u[-1], full.u[-1])
    np.testing.assert_array_equal(part.x[:-1], full.x[::100])


# ---------------------------------------------------------------- tiny states


def test_flush_tiny_leaves_normal_states_alone_and_zeroes_tiny_ones():
    x = (0.1, -2.0, 1e-79, -3e-81, 0.0, -0.0)
    y = kernels.flush_tiny(x)
    assert y[:3] == x[:3] and y[3] == 0.0 and str(y[5]) == "-0.0" and np.signbit(y[3])
    assert np.isnan(kernels.flush_tiny((np.nan,) * 6)[0])


def test_long_decaying_run_never_reaches_subnormal_numbers():
    """DB-SMC from phi1 = 0.1 decays for 3000 s: without the flush the state reaches ~1e-270 and
    then subnormal numbers (the issue's 30x slow-down, shown by `dipc bench`); with it every state
    component is either zero or near TINY_STATE, far from subnormal, and the lanes and the single-run loop still agree
    bit for bit."""
    x0 = np.array([0.0, 0.0, 0.1, 0.0, 0.0, 0.0])
    a = simulate_batch(dipc.DBSMC(), x0, t_final=3000.0, lanes=1)
    b = simulate_batch(dipc.DBSMC(), np.tile(x0, (3, 1)), t_final=3000.0)
    xf = a.x_final[0]
    assert a.code[0] == 0 and np.all(np.abs(xf) < 1e-60)
    # flushed every FLUSH_EVERY periods: between two flushes a component falls a little below TINY_STATE
    assert np.all((xf == 0.0) | (np.abs(xf) >= 1e-6 * kernels.TINY_STATE))
    np.testing.assert_array_equal(b.x_final[0], xf)
    for k in a.metrics:
        np.testing.assert_array_equal(b.metrics[k][:1], a.metrics[k], err_msg=k)
    r = dipc.simulate(dipc.DBSMC(), x0, t_final=3000.0, record_every=100_000)
    np.testing.assert_array_equal(r.x[-1], xf)


# ---------------------------------------------------------------- batch inputs


def test_packed_controllers_of_wrong_length_are_an_error():
    laws, cps, kinds = stack_controllers([dipc.DBSMC()])
    assert laws == (dipc.DBSMC.law,) and kinds.tolist() == [0]
    with pytest.raises(ValueError, match="shorter than law 'dbsmc' needs"):
        simulate_batch(PackedControllers(dipc.DBSMC.law, cps[:, :10]), X0, t_final=0.1)
    with pytest.raises(ValueError, match="shorter than law 'dbsmc' needs"):
        simulate_batch((dipc.DBSMC.law, cps[:, :-1]), X0, t_final=0.1)
    with pytest.raises(ValueError, match="PackedControllers.laws must be a dipc.Law"):
        simulate_batch((np.array([9]), cps), X0, t_final=0.1)
    with pytest.raises(ValueError, match="kinds is required"):
        simulate_batch(PackedControllers((dipc.DBSMC.law, dipc.LQR.law), cps), X0, t_final=0.1)
    ok = simulate_batch(PackedControllers(dipc.DBSMC.law, cps), X0, t_final=0.1)
    assert ok.code[0] == 0
    with pytest.warns(DeprecationWarning, match="integer kinds is deprecated"):
        old = simulate_batch((np.array([2]), cps), X0, t_final=0.1)  # an earlier release's KIND_DBSMC
    np.testing.assert_array_equal(old.x_final, ok.x_final)


@pytest.mark.parametrize(
    ("column", "value", "match"),
    [(9, 0.0, r"params\[1\]\.g must be positive"), (5, 0.5, r"params\[1\]\.r1 must not exceed L1"),
     (0, np.inf, r"params\[1\]\.m_c must be finite"), (6, 0.3, r"params\[1\]\.r2 must not exceed L2")],
)  # fmt: skip
def test_raw_parameter_arrays_get_the_checks_of_dipcparams(column, value, match):
    P = np.tile(dipc.DIPCParams().as_array(), (2, 1))
    P[1, column] = value
    with pytest.raises(ValueError, match=match):
        simulate_batch(dipc.DBSMC(), X0, params=P, t_final=0.1)
    with pytest.raises(ValueError, match=match.replace(r"params\[1\]", "DIPCParams")):
        dipc.DIPCParams(**dict(zip(dipc.DIPCParams.field_names(), P[1].tolist())))


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"controllers": "dbsmc"}, "controllers"),
        ({"controllers": [dipc.DBSMC(), 3]}, "controllers"),
        ({"x0s": [[0, 0, 0]]}, "x0s"),
        ({"x0s": [0, 0, [1, 2], 0, 0, 0]}, "x0s"),
        ({"params": [dipc.DIPCParams(), 3]}, "params"),
        ({"disturbance": "sinusoid"}, "disturbance"),
        ({"disturbance": [KernelDisturbance(), 1.0]}, "disturbance"),
        ({"u_max": "5"}, "u_max"),
        ({"track_limit": True}, "track_limit"),
        ({"substeps": True}, "substeps"),
        ({"record_every": 1.0}, "record_every"),
        ({"n_runs": True}, "n_runs"),
        ({"seed": -3}, "seed"),
        ({"t_final": 1e308}, "t_final"),
        ({"bands": [0.1, 0.1]}, "bands"),
    ],
)
def test_batch_bad_arguments_name_the_argument(kwargs, name):
    args = {"controllers": dipc.DBSMC(), "x0s": X0, "t_final": 0.1}
    args.update(kwargs)
    with pytest.raises(ValueError, match=name):
        simulate_batch(args.pop("controllers"), args.pop("x0s"), **args)


# ---------------------------------------------------------------- one meaning for each name


def test_seed_means_the_same_in_simulate_and_simulate_batch():
    """A run's seed: simulate(seed=seeds[i]) is run i of simulate_batch, whose seed=S derives the
    seeds (derive_seeds); the in-kernel noise of a KernelDisturbance follows it in simulate too."""
    from dipc.sim.batch import derive_seeds

    kd = KernelDisturbance(noise_std=2.0, sin_amp=1.0, sin_freq=3.0)
    batch = simulate_batch(
        dipc.DBSMC(), np.tile(X0, (3, 1)), t_final=0.5, disturbance=kd, seed=11, summaries_only=False
    )
    seeds = derive_seeds(11, 3)
    np.testing.assert_array_equal(batch.seeds, seeds)
    for i in range(3):
        one = dipc.simulate(dipc.DBSMC(), X0, t_final=0.5, disturbance=kd, seed=int(seeds[i]))
        np.testing.assert_array_equal(one.x, batch.x[i])
    assert not np.array_equal(batch.x[0], batch.x[1])
    with pytest.raises(ValueError, match="seed"):
        dipc.simulate(dipc.DBSMC(), X0, t_final=0.5, disturbance=kd)


def test_status_code_reason_and_t_fail_agree_between_results():
    kw = {"t_final": 3.0, "track_limit": 0.05}
    one = dipc.simulate(dipc.DBSMC(), X0, **kw)
    batch = simulate_batch(dipc.DBSMC(), X0, **kw)
    assert one.code == Status.LEFT_TRACK and one.reason == "left_track" and one.status == "fell"
    assert batch.code[0] == one.code and batch.reason[0] == one.reason and batch.status[0] == one.status
    s = batch.summary(0)
    assert s["t_fail"] == one.t_fail and s["reason"] == one.reason
    fall = dipc.simulate(None, [0, 0, 0.3, 0, 0, 0], t_final=3.0)
    assert fall.reason == "pendulum_fell" and fall.metadata()["reason"] == "pendulum_fell"
    ok = dipc.simulate(dipc.DBSMC(), X0, t_final=0.1)
    assert ok.t_fail is None and ok.code == Status.OK and ok.completed


def test_simulate_reference_has_simulate_defaults_and_the_fall_check():
    r = dipc.simulate_reference(None, [0, 0, 0.3, 0, 0, 0], t_final=3.0, dt=0.01)
    s = dipc.simulate(None, [0, 0, 0.3, 0, 0, 0], t_final=3.0, dt=0.01)
    assert isinstance(r, dipc.SimResult) and r.status == "fell" and r.reason == "pendulum_fell"
    assert r.t_fail == s.t_fail and r.t.shape == s.t.shape
    import inspect

    ref_defaults = inspect.signature(dipc.simulate_reference).parameters
    sim_defaults = inspect.signature(dipc.simulate).parameters
    for name in ("t_final", "dt", "u_max", "track_limit", "seed"):
        assert ref_defaults[name].default == sim_defaults[name].default, name


def test_method_keyword_still_works_with_a_deprecation_warning():
    with pytest.warns(DeprecationWarning, match="backend"):
        r = dipc.simulate(dipc.DBSMC(), X0, t_final=0.05, method="numpy")
    assert r.settings["backend"] == "numpy"
    with pytest.raises(ValueError, match="disagree"):
        dipc.simulate(dipc.DBSMC(), X0, t_final=0.05, method="numpy", backend="compiled")


def test_auto_falls_back_to_numpy_without_the_engine(monkeypatch):
    monkeypatch.setattr(sys.modules["dipc.sim.single"], "_engine", lambda: None)
    r = dipc.simulate(dipc.DBSMC(), X0, t_final=0.05)
    assert r.settings["backend"] == "numpy"
    with pytest.raises(ValueError, match="cannot be imported"):
        dipc.simulate(dipc.DBSMC(), X0, t_final=0.05, backend="compiled")


def test_auto_uses_numpy_for_a_plain_callable():
    r = dipc.simulate(lambda t, x: 0.0, X0, t_final=0.05)
    assert r.settings["backend"] == "numpy"


def test_numpy_backend_and_import_dipc_do_not_load_the_engine():
    code = (
        "import sys, dipc\n"
        "assert 'dipc.engine' not in sys.modules\n"
        "dipc.simulate(dipc.DBSMC(), dipc.paper_x0(), t_final=0.05, backend='numpy')\n"
        "assert 'dipc.engine' not in sys.modules and 'dipc.sim.batch' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=300)
