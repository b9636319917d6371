"""Batch engine: equal to the single path, summaries equal to dipc.analysis.metrics, seeds, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dipc
from dipc import engine
from dipc.analysis.metrics import run_metrics
from dipc.sim.batch import KernelDisturbance, derive_seeds, simulate_batch, stack_controllers
from dipc.tables import paper_x0

PAPER_X0 = paper_x0()


def _x0s(n=5):
    x0s = np.zeros((n, 6))
    x0s[:, 2] = np.linspace(0.05, 0.7, n)  # the last ones fall
    x0s[:, 4] = 0.1
    return x0s


def _close(a, b, tol=1e-9):
    if a is None or b is None:
        return a is None and b is None
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= tol * max(1.0, abs(a))


CONTROLLERS = {
    "none": None,
    "lqr": dipc.LQR(),
    "dbsmc": dipc.DBSMC(),
    "dbsmc-Delta0": dipc.DBSMC(Delta=0.0),
    "smc": dipc.SMC(),
}


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_batch_equals_single_path_and_numpy_metrics(name):
    c = CONTROLLERS[name]
    x0s = _x0s()
    rng = np.random.default_rng(11)
    d = rng.normal(0.0, 2.0, (len(x0s), 1500))
    kw = dict(t_final=1.5, dt=1e-3, u_max=20.0, track_limit=2.0)
    res = simulate_batch(c, x0s, disturbance=d, summaries_only=False, **kw)
    assert len(res) == len(x0s)
    for i in range(len(x0s)):
        single = dipc.simulate(c, x0s[i], disturbance=d[i], backend="numpy", **kw)
        k = int(res.k_last[i])
        assert res.status_names[i] == single.status
        assert (single.t_fail is None and np.isnan(res.t_fail[i])) or single.t_fail == res.t_fail[i]
        assert len(single.t) == k + 1
        assert np.max(np.abs(res.x[i, : k + 1] - single.x)) <= 1e-12
        assert np.max(np.abs(res.u[i, : k + 1] - single.u)) <= 1e-12
        assert np.all(np.isnan(res.x[i, k + 1 :]))
        np.testing.assert_allclose(res.x_final[i], single.x[-1], rtol=0, atol=1e-12)
        ref = run_metrics(single)
        got = res.summary(i)
        for key, v in ref.items():
            assert _close(v, got[key]), (key, v, got[key])
    assert set(res.status_names) <= {"ok", "fell"}


def test_summaries_match_direct_numpy_computation():
    """Independent of dipc.analysis: the docs/metrics.md formulas on the full arrays."""
    r = dipc.simulate(dipc.DBSMC(), PAPER_X0, t_final=3.0, backend="compiled")
    b = simulate_batch(dipc.DBSMC(), PAPER_X0, t_final=3.0)
    dt, t, u = 1e-3, r.t, r.u[:-1]
    N = len(t) - 1
    for j, s in enumerate(("x0", "phi1", "phi2")):
        y = r.x[:, 2 * j]
        span = y.max() - y.min()
        assert _close(np.mean(np.abs(y)) / span, b.metrics[f"nmae_{s}"][0])
        assert _close(np.sqrt(np.mean(y * y)) / span, b.metrics[f"nrmse_{s}"][0])
        assert _close(np.sum(np.abs(y[:-1])) * dt, b.metrics[f"iae_{s}"][0])
        assert _close(np.sum(y[:-1] ** 2) * dt, b.metrics[f"ise_{s}"][0])
        assert _close(np.sum(t[:-1] * np.abs(y[:-1])) * dt, b.metrics[f"itae_{s}"][0])
        assert _close(np.max(np.abs(y)), b.metrics[f"peak_{s}"][0])
        nz = y[np.flatnonzero(y)[0]]
        sigma = np.sign(nz)
        assert _close(max(0.0, np.max(-sigma * y)), b.metrics[f"overshoot_{s}"][0])
        out = np.flatnonzero(np.abs(y) > 0.01)
        settle = 0.0 if out.size == 0 else (math.nan if out[-1] == N else t[out[-1] + 1])
        assert _close(settle, b.metrics[f"settling_{s}"][0])
    assert _close(np.max(np.abs(u)), b.metrics["peak_u"][0])
    assert _close(np.sum(u * u) * dt, b.metrics["effort"][0])
    assert _close(np.sum(np.abs(np.diff(u))) / (N * dt), b.metrics["chattering"][0])


def test_per_run_params_gains_and_mixed_kinds():
    plants = [dipc.DIPCParams(), dipc.DIPCParams().replace(m_c=1.3)]
    ctrls = [dipc.DBSMC(c2=6.0), dipc.LQR()]
    res = simulate_batch(ctrls, PAPER_X0, params=plants, t_final=0.5, summaries_only=False)
    for i in range(2):
        single = dipc.simulate(ctrls[i], PAPER_X0, params=plants[i], t_final=0.5, backend="numpy")
        assert np.max(np.abs(res.x[i] - single.x)) <= 1e-12
    laws, cps, kinds = stack_controllers(ctrls)
    res2 = simulate_batch(
        (laws, cps, kinds), PAPER_X0, params=np.stack([p.as_array() for p in plants]), t_final=0.5, summaries_only=False
    )
    np.testing.assert_array_equal(res.x, res2.x)


def test_gain_sweep_with_packed_rows():
    base = dipc.DBSMC()
    cps = np.stack([base.replace(C=c).packed() for c in (2.0, 6.0, 10.0)])
    res = simulate_batch((base.law, cps), PAPER_X0, t_final=0.5)
    for i, c in enumerate((2.0, 6.0, 10.0)):
        single = dipc.simulate(base.replace(C=c), PAPER_X0, t_final=0.5, backend="numpy")
        np.testing.assert_allclose(res.x_final[i], single.x[-1], rtol=0, atol=1e-12)


def test_kernel_noise_seeded_and_equal_to_single_path():
    dist = KernelDisturbance(noise_std=1.5, sin_amp=0.5, sin_freq=2.0)
    res = simulate_batch(dipc.DBSMC(), PAPER_X0, disturbance=dist, seed=7, n_runs=4, t_final=0.5, summaries_only=False)
    seeds = derive_seeds(7, 4)
    np.testing.assert_array_equal(res.seeds, seeds)
    for i in range(4):
        d = dist.series(0.5, 1e-3, int(seeds[i]))
        single = dipc.simulate(dipc.DBSMC(), PAPER_X0, t_final=0.5, disturbance=d, backend="numpy")
        assert np.max(np.abs(res.x[i] - single.x)) <= 1e-12
    assert not np.array_equal(res.x[0], res.x[1])
    again = simulate_batch(dipc.DBSMC(), PAPER_X0, disturbance=dist, seed=7, n_runs=4, t_final=0.5, chunk_size=1)
    np.testing.assert_array_equal(again.x_final, res.x_final)  # independent of chunking / threads


def test_noise_requires_seed():
    with pytest.raises(ValueError, match="seed"):
        simulate_batch(None, PAPER_X0, disturbance=KernelDisturbance(noise_std=1.0), t_final=0.1)


def test_decimation_and_shared_inputs():
    res = simulate_batch(dipc.DBSMC(), PAPER_X0, n_runs=3, t_final=1.0, summaries_only=False, record_every=10)
    single = dipc.simulate(dipc.DBSMC(), PAPER_X0, t_final=1.0, backend="compiled")
    assert res.x.shape == (3, 101, 6) and res.t.shape == (101,)
    np.testing.assert_array_equal(res.t, single.t[::10])
    np.testing.assert_array_equal(res.x[2], single.x[::10])
    assert res.x is not None and simulate_batch(dipc.DBSMC(), PAPER_X0, t_final=0.1).x is None


def test_progress_callback():
    calls = []
    simulate_batch(dipc.LQR(), _x0s(10), t_final=0.05, chunk_size=3, progress=lambda d, t: calls.append((d, t)))
    assert calls == [(3, 10), (6, 10), (9, 10), (10, 10)]


def test_initial_failure_and_divergence_codes():
    x0s = np.array([[0, 0, 2.0, 0, 0, 0.0], PAPER_X0])
    res = simulate_batch(None, x0s, t_final=0.1)
    assert res.code[0] == 1 and res.k_last[0] == 0 and res.t_fail[0] == 0.0
    assert res.metrics["peak_u"][0] == 0.0


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"x0s": np.zeros(5)}, "x0s"),
        ({"x0s": np.zeros((2, 6)), "params": np.ones((3, 10))}, "disagree"),
        ({"record_every": 7}, "record_every"),
        ({"u_max": -1.0}, "u_max"),
        ({"disturbance": np.zeros(3)}, "disturbance"),
        ({"t_final": -1.0}, "t_final"),
        ({"bands": [1.0]}, "bands"),
        ({"n_runs": 0}, "n_runs"),
    ],
)
def test_bad_arguments(kwargs, match):
    args = {"x0s": PAPER_X0, "t_final": 0.1, **kwargs}
    x0s = args.pop("x0s")
    with pytest.raises(ValueError, match=match):
        simulate_batch(dipc.DBSMC(), x0s, **args)


def test_a_python_callable_runs_and_a_non_callable_is_rejected():
    res = simulate_batch([lambda t, x: 0.0], PAPER_X0, t_final=0.1)  # the numpy loop (docs/custom-controllers.md)
    ref = dipc.simulate(None, PAPER_X0, t_final=0.1)
    assert res.x_final[0].tobytes() == ref.x[-1].tobytes()
    with pytest.raises(ValueError, match="controllers"):
        simulate_batch([3.0], PAPER_X0, t_final=0.1)


def test_kernel_disturbance_validation():
    with pytest.raises(ValueError, match="noise_std"):
        KernelDisturbance(noise_std=-1.0)
    with pytest.raises(ValueError, match="noise"):
        KernelDisturbance.from_profile("noise")


# ------------------------------------------------------------------------------------------
# lock-step lanes (summaries only) against one run at a time
# ------------------------------------------------------------------------------------------


def _summary_matrix(res):
    return np.column_stack([res.code, res.k_last, res.x_final] + [res.metrics[k] for k in engine.metric_names()])


def _mixed_batch(n=53, seed=5):
    """A batch that exercises every branch of the lanes driver (n is not a multiple of LANES)."""
    rng = np.random.default_rng(seed)
    ctrls = [None, dipc.LQR(), dipc.DBSMC(), dipc.DBSMC(Delta=0.0), dipc.SMC()]
    laws, cps, kinds = stack_controllers([ctrls[i % len(ctrls)] for i in range(n)])
    cps[7, :6] = np.nan  # an LQR with NaN gains: a NaN command, the run diverges
    x0s = np.zeros((n, 6))
    x0s[:, 2] = rng.uniform(-0.5, 0.5, n)
    x0s[:, 4] = rng.uniform(-0.2, 0.2, n)
    x0s[3, 2] = 2.0  # falls at sample 0
    x0s[11, 3] = 120.0  # stage offsets beyond SHIFT_POLY_MAX: the step is redone exactly
    x0s[12, 5] = -90.0
    P = np.tile(dipc.DIPCParams().as_array(), (n, 1))
    P[:, 1] *= rng.uniform(0.8, 1.2, n)
    dist = [KernelDisturbance(noise_std=float(rng.uniform(0.0, 3.0)), sin_amp=1.0, sin_freq=0.5) for _ in range(n)]
    return dict(
        controllers=(laws, cps, kinds),
        x0s=x0s,
        params=P,
        disturbance=dist,
        seed=9,
        u_max=rng.uniform(10.0, 40.0, n),
        track_limit=2.5,
    )


@pytest.mark.parametrize("substeps", [1, 2])
def test_lanes_equal_one_run_at_a_time_bit_for_bit(substeps):
    kw = _mixed_batch()
    a = simulate_batch(t_final=1.2, dt=2e-3, substeps=substeps, **kw)
    b = simulate_batch(t_final=1.2, dt=2e-3, substeps=substeps, lanes=1, **kw)
    assert set(a.code.tolist()) == {0, 1, 3}  # ok, fell, diverged
    np.testing.assert_array_equal(_summary_matrix(a), _summary_matrix(b))


@pytest.mark.parametrize("lanes", [2, 5, 16, 64])
def test_lanes_block_size_does_not_change_results(lanes):
    kw = _mixed_batch(n=40, seed=2)
    a = simulate_batch(t_final=0.5, lanes=lanes, **kw)
    b = simulate_batch(t_final=0.5, lanes=1, **kw)
    np.testing.assert_array_equal(_summary_matrix(a), _summary_matrix(b))


@pytest.mark.parametrize("lanes", [3, 16])
def test_lanes_refilled_from_one_queue_equal_one_run_at_a_time(lanes, monkeypatch):
    """All runs in one queue: each lane takes the next run when its run ends (runs fall at
    different times, one at sample 0), and the summaries are still those of one run at a time."""
    kw = _mixed_batch(n=53, seed=8)
    b = simulate_batch(t_final=1.0, lanes=1, **kw)
    run_batch = engine.run_batch
    queues = []

    def one_queue(*args, **kwargs):
        kwargs["queue"] = args[0]
        queues.append(args[0])
        return run_batch(*args, **kwargs)

    monkeypatch.setattr(engine, "run_batch", one_queue)
    a = simulate_batch(t_final=1.0, lanes=lanes, **kw)
    assert queues == [53]
    assert len(set(a.k_last.tolist())) > 5  # the runs end at many different samples
    np.testing.assert_array_equal(_summary_matrix(a), _summary_matrix(b))


def test_lanes_with_explicit_disturbance_rows_and_shared_inputs():
    rng = np.random.default_rng(3)
    d = rng.normal(0.0, 2.0, (20, 800))
    x0s = _x0s(20)
    a = simulate_batch(dipc.DBSMC(), x0s, t_final=0.8, disturbance=d, u_max=25.0)
    b = simulate_batch(dipc.DBSMC(), x0s, t_final=0.8, disturbance=d, u_max=25.0, lanes=1)
    np.testing.assert_array_equal(_summary_matrix(a), _summary_matrix(b))


_ASM_PROBE = """
import re, sys
import numpy as np
import dipc
from dipc import engine
law, cps = engine.controller_spec(dipc.DBSMC())
x0 = np.array([0.0, 0.0, 0.26, 0.0, 0.1, 0.0])
args = (0, 16, 16, cps[None, :], x0[None, :], dipc.DIPCParams().as_array()[None, :], 100, 1e-3, 1,
        np.empty((1, 0)), np.empty((1, 0)), np.zeros(1, np.uint64), np.full(1, -1.0), np.full(1, -1.0), 1.5707963267948966,
        np.full(3, 0.01), np.empty((16, engine.NSUMMARY)))
if len(sys.argv) > 1:
    engine.cache.INLINE_THRESHOLD = int(sys.argv[1])
lanes_queue = engine.for_law(law, cps.size).lanes.lanes_queue
sig = engine.compile_inlined(lanes_queue, args)
asm = lanes_queue.inspect_asm(sig)
print(len(re.findall(r"\\bv?mulpd\\b", asm)), len(re.findall(r"\\bv?mulsd\\b", asm)))
"""


def _packed_multiplies(tmp_path, *argv):
    """(packed, scalar) multiplications in the lanes kernel's assembly, compiled afresh (a cached
    kernel has no assembly to show) in a subprocess with its own cache directory."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "DIPC_CACHE_DIR": str(tmp_path)}
    out = subprocess.run(
        [sys.executable, "-c", _ASM_PROBE, *argv], env=env, capture_output=True, text=True, check=True, timeout=600
    )
    packed, scalar = map(int, out.stdout.split())
    return packed, scalar


@pytest.mark.impl
def test_lanes_kernel_is_vectorised(tmp_path):
    """The point of the lanes driver: LLVM turns the RK4 and law loops into packed (SIMD) code,
    which needs the raised inlining threshold (with LLVM's default the loops stay scalar)."""
    import platform

    if platform.machine().lower() not in ("x86_64", "amd64"):
        pytest.skip("the packed-instruction check reads x86 assembly")
    packed, scalar = _packed_multiplies(tmp_path / "raised")
    # the four RK4 stages and the law hold hundreds of multiplications; most must be packed
    assert packed > 300, (packed, scalar)
    packed_default, _ = _packed_multiplies(tmp_path / "default", "250")
    assert packed_default < packed / 10, (packed_default, packed)


def test_lanes_argument_checked():
    assert simulate_batch(dipc.DBSMC(), PAPER_X0, t_final=0.01).settings["lanes"] == engine.LANES
    assert simulate_batch(dipc.DBSMC(), PAPER_X0, t_final=0.01, lanes=3).settings["lanes"] == 3
    assert simulate_batch(dipc.DBSMC(), PAPER_X0, t_final=0.01, summaries_only=False).settings["lanes"] == 1
    with pytest.raises(ValueError, match="lanes"):
        simulate_batch(dipc.DBSMC(), PAPER_X0, t_final=0.1, lanes=0)
    with pytest.raises(ValueError, match="chunk"):
        simulate_batch(dipc.DBSMC(), PAPER_X0, t_final=0.1, chunk_size=0)


def test_a_batch_records_its_controllers_plants_and_the_runs_settings_keys():
    plants = [dipc.DIPCParams(), dipc.DIPCParams(m_c=2.0, b0=0.3)]
    res = simulate_batch([dipc.LQR(), dipc.DBSMC()], PAPER_X0, params=plants, t_final=0.05)
    one = dipc.simulate(dipc.DBSMC(), PAPER_X0, params=plants[1], t_final=0.05)
    assert res.controller.tolist() == ["lqr", one.controller]
    assert res.controller_params.shape[0] == 2 and res.controller_params[1, : dipc.DBSMC().packed().size].tolist() == (
        dipc.DBSMC().packed().tolist()
    )
    rebuilt = [dipc.DIPCParams(**dict(zip(dipc.DIPCParams.field_names(), row))) for row in res.params]
    assert rebuilt == plants
    # the settings of a run under the same names (the batch adds its own)
    assert set(one.settings) <= set(res.settings)
    for key in ("integrator", "dt", "substeps", "t_final", "u_max", "track_limit", "task", "record_every", "backend"):
        assert res.settings[key] == one.settings[key] or key == "backend", key
    shared = simulate_batch(dipc.LQR(), PAPER_X0, n_runs=3, t_final=0.05)
    assert shared.controller.tolist() == ["lqr"] and shared.params.shape == (1, 16)
