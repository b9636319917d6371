"""The names renamed or moved by issue 26 keep working for one release, with a DeprecationWarning."""

from __future__ import annotations

import importlib
import inspect
import re
import sys
import warnings

import numpy as np
import pytest

import dipc
from dipc.deprecation import MOVED_MODULES

MOVED = {
    "mass_matrix": "dipc.model",
    "coriolis_matrix": "dipc.model",
    "gravity_vector": "dipc.model",
    "input_matrix": "dipc.model",
    "accelerations": "dipc.model",
    "affine_terms": "dipc.model",
    "energy": "dipc.model",
    "linearize": "dipc.model",
    "STATE_UNITS": "dipc.model",
    "UPRIGHT": "dipc.model",
    "CONTROLLERS": "dipc.controllers",
    "lqr_design": "dipc.controllers",
    "KernelDisturbance": "dipc.sim",
    "PackedControllers": "dipc.sim",
}


def test_the_top_level_is_what_a_user_reaches_for_first():
    assert len(dipc.__all__) <= 22
    assert not set(MOVED) & set(dipc.__all__)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # none of the kept names warns
        for name in dipc.__all__:
            getattr(dipc, name)


@pytest.mark.parametrize("name", sorted(MOVED))
def test_a_moved_name_warns_and_is_its_modules_object(name):
    with pytest.warns(DeprecationWarning, match=rf"dipc\.{name} is deprecated.*{MOVED[name]}\.{name}"):
        obj = getattr(dipc, name)
    assert obj is getattr(importlib.import_module(MOVED[name]), name)


def test_an_unknown_name_is_still_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        dipc.no_such_name  # noqa: B018


def test_completed_is_did_not_fail_and_success_its_old_name():
    from dipc.sim.batch import simulate_batch

    ok, fell = (dipc.simulate(None, [0.0, 0.0, a, 0.0, 0.0, 0.0], t_final=t) for a, t in ((0.0, 0.1), (0.3, 3.0)))
    assert ok.completed and not fell.completed
    batch = simulate_batch(None, [[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.3, 0.0, 0.0, 0.0]], t_final=3.0)
    assert batch.completed.tolist() == [True, False]
    for res, want in ((fell, False), (batch, [True, False])):
        with pytest.warns(DeprecationWarning, match=r"\.success is deprecated.*\.completed"):
            old = res.success
        assert np.array_equal(old, want)


def test_simulate_batch_old_keywords_warn_and_mean_the_new_ones():
    from dipc.sim.batch import simulate_batch

    x0 = [0.0, 0.0, 0.1, 0.0, 0.0, 0.0]
    new = simulate_batch(dipc.LQR(), x0, t_final=0.1, summaries_only=False, record_every=10, chunk_size=1)
    with pytest.warns(DeprecationWarning, match=r"simulate_batch\(decimate=\.\.\.\) is deprecated.*record_every="):
        old = simulate_batch(dipc.LQR(), x0, t_final=0.1, summaries_only=False, decimate=10, chunk_size=1)
    assert old.x.shape == new.x.shape == (1, 11, 6) and np.array_equal(old.x, new.x)
    with pytest.warns(DeprecationWarning, match=r"simulate_batch\(chunk=\.\.\.\) is deprecated.*chunk_size="):
        calls = []
        simulate_batch(dipc.LQR(), [x0] * 3, t_final=0.1, chunk=1, progress=lambda d, t: calls.append(d))
    assert calls == [1, 2, 3]
    with pytest.raises(TypeError, match="both record_every= and its deprecated name decimate="):
        simulate_batch(dipc.LQR(), x0, t_final=0.1, decimate=10, record_every=10)


def test_the_sweeps_and_tuning_take_one_name_each(tmp_path):
    from dipc.sweeps import roa_grid
    from dipc.sweeps.runner import SweepDir, execute
    from dipc.tuning.cmaes import tune
    from dipc.tuning.problem import evaluate

    ctrl = {"lqr": dipc.LQR()}
    new = roa_grid(ctrl, shape=(2, 2), t_final=0.2, progress=False)
    with pytest.warns(DeprecationWarning, match=r"roa_grid\(show_progress=\.\.\.\).*progress="):
        old = roa_grid(ctrl, shape=(2, 2), t_final=0.2, show_progress=False)
    assert np.array_equal(old.results, new.results, equal_nan=True)
    d = SweepDir(tmp_path / "s", {"what": "test"})
    d.open()
    with pytest.warns(DeprecationWarning, match=r"execute\(out=\.\.\.\).*out_dir="):
        execute(new.runset, out=d, progress=False)
    assert any(d.chunk_dir.iterdir())  # the chunks went where out= said
    for fn in (tune, evaluate):  # client= is scheduler= (the sweeps' name)
        with pytest.raises(TypeError, match="both scheduler= and its deprecated name client="):
            fn(None, 1, tmp_path, client=None, scheduler=None) if fn is tune else fn(
                None, [], client=None, scheduler=None
            )


def test_sweep_results_one_summary_name_typed_columns_and_the_criterion():
    from dipc.sweeps import roa_grid
    from dipc.sweeps.benchmark import benchmark
    from dipc.sweeps.montecarlo import Uncertainty, montecarlo
    from dipc.sweeps.roa import roa_summary
    from dipc.sweeps.success import Success

    ctrls = {"lqr": dipc.LQR(), "none": dipc.NoControl()}
    roa = roa_grid(ctrls, shape=(2, 3), t_final=0.5)
    mc = montecarlo(ctrls, n=3, uncertainty=Uncertainty(mass=0.1), t_final=0.5)
    bench = benchmark(ctrls, quick=True, criteria=["m_p1"], t_final=0.5)
    for res in (roa, mc, bench):
        code = res.column("code")
        assert code.dtype == np.int8 and code.shape == (len(res.runset),)
        assert np.array_equal(code, res.results[:, 0].astype(np.int8))
        assert res.column("t_fail").dtype == np.float64
        sl = res.per_controller(1)
        assert set(res.runset.ctrl[sl]) == {1} and sl.stop - sl.start == len(res.runset) // 2
        assert isinstance(res.success_criterion, Success)
        with pytest.warns(DeprecationWarning, match=r"\.criterion is deprecated.*\.success_criterion"):
            assert res.criterion is res.success_criterion
        assert isinstance(res.summary(), dict)
    with pytest.raises(ValueError, match="^name: unknown column"):
        roa.column("nope")
    with pytest.warns(DeprecationWarning, match=r"roa_summary\(res\) is deprecated"):
        assert roa_summary(roa) == roa.summary()
    with pytest.warns(DeprecationWarning, match=r"BenchmarkResult\.scores\(\) is deprecated"):
        assert bench.scores() == bench.summary()
    assert roa.summary()["controllers"]["none"]["successes"] == 0


def test_dynamics_stays_at_the_top_level():
    """``dipc.dynamics`` is one of the names the issues promise (with DIPCParams and simulate)."""
    import dipc.model

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert dipc.dynamics is dipc.model.dynamics
    assert "dynamics" in dipc.__all__


@pytest.mark.parametrize("old", sorted(MOVED_MODULES))
def test_an_old_module_path_warns_and_holds_the_moved_objects(old, monkeypatch):
    """The modules that moved into dipc.sim: importing the old path warns (naming the new one), and
    its names are the objects of the new modules; the function dipc.simulate stays the function."""
    monkeypatch.delitem(sys.modules, old, raising=False)  # imported already: import it afresh
    new = MOVED_MODULES[old]
    with pytest.warns(DeprecationWarning, match=rf"the module {re.escape(old)} is deprecated.*use {re.escape(new)} "):
        module = importlib.import_module(old)
    assert module.__all__
    for name in module.__all__:
        obj = getattr(module, name)
        if inspect.isclass(obj) or inspect.isfunction(obj):
            assert obj.__module__.startswith("dipc.sim."), (name, obj.__module__)
            assert getattr(importlib.import_module(obj.__module__), name) is obj
    assert inspect.isfunction(dipc.simulate) and dipc.simulate is dipc.sim.simulate
