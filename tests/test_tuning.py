"""dipc.tuning: search spaces and bounds, costs, the scenario set, the CMA-ES loop, history and resume."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dipc
from dipc.sweeps import runset as runset_module
from dipc.tuning import Cost, Problem, evaluate, make_scenarios, make_space, tune
from dipc.tuning.files import read_history


def small_problem(controller=None, n=4, t_final=2.0, **cost):
    controller = dipc.DBSMC() if controller is None else controller
    return Problem(make_space(controller), Cost(**cost), make_scenarios(n, 0, t_final=t_final))


def test_optimiser_lowers_the_cost_on_a_small_budget(tmp_path):
    pr = small_problem()
    res = tune(pr, 40, tmp_path / "a", progress=False)
    start = res.rows[0]
    assert start["evaluation"] == 1 and start["params"] == pr.space.start()
    assert len(res.rows) == 40 and res.new == 40
    assert res.best["cost"] < 0.8 * start["cost"]
    best_costs = [r["best_cost"] for r in res.rows]
    assert best_costs == list(np.minimum.accumulate([r["cost"] for r in res.rows]))


@pytest.mark.parametrize("ctrl", [dipc.DBSMC(), dipc.LQR(), dipc.SMC()], ids=lambda c: c.name)
def test_tuned_parameters_satisfy_their_bounds(tmp_path, ctrl):
    pr = small_problem(ctrl, n=2, t_final=1.0)
    res = tune(pr, 25, tmp_path / ctrl.name, progress=False, sigma0=0.5)
    for r in res.rows:
        assert pr.space.in_bounds(r["params"])
    best = pr.space.build(res.best["params"])
    assert pr.space.violation(res.best["params"])[0] == 0.0
    assert dipc.analysis.linear.closed_loop(best).stable


def test_bound_override_and_bounds_that_exclude_the_start():
    space = make_space(dipc.DBSMC(), {"c0": (0.1, 0.3)})
    p = {q.name: q for q in space.params}["c0"]
    assert (p.low, p.high) == (0.1, 0.3)
    assert all(0.1 <= space.from_unit([z] * space.dim)["c0"] <= 0.3 for z in (0.0, 0.3, 1.0))
    with pytest.raises(ValueError, match="start c0 = 0.2 lies outside"):
        make_space(dipc.DBSMC(), {"c0": (0.5, 1.0)})
    with pytest.raises(ValueError, match="zu1 needs 0 < LOW < HIGH < 1"):
        make_space(dipc.DBSMC(), {"zu1": (0.5, 1.0)})
    with pytest.raises(ValueError, match="unknown parameter"):
        make_space(dipc.LQR(), {"c0": (0.1, 1.0)})
    with pytest.raises(ValueError, match="cannot tune"):
        make_space(dipc.NoControl())


def test_space_round_trips_and_builds_each_law():
    for ctrl in (dipc.DBSMC(), dipc.LQR(), dipc.SMC()):
        space = make_space(ctrl)
        start = space.start()
        back = space.from_unit(space.to_unit(start))
        assert all(math.isclose(back[k], start[k], rel_tol=1e-12) for k in start)
        np.testing.assert_allclose(space.build(start).packed(), ctrl.packed(), rtol=1e-9, atol=1e-12)


def test_unstable_candidate_is_rejected_without_simulation(monkeypatch):
    pr = small_problem()
    bad = {**pr.space.start(), "Delta": 0.2}  # boundary layer too thin: linearized loop unstable
    v, ctrl = pr.space.violation(bad)
    assert ctrl is None and v > 1.0
    assert not dipc.analysis.linear.closed_loop(dipc.DBSMC(Delta=0.2)).stable
    calls = []
    real = runset_module.simulate_batch  # evaluate runs a population through dipc.sweeps.runset.run_chunk
    monkeypatch.setattr(runset_module, "simulate_batch", lambda *a, **k: calls.append(1) or real(*a, **k))
    ev = evaluate(pr, [bad])
    assert calls == [] and ev.rejected.tolist() == [True] and ev.failed.tolist() == [-1]
    assert ev.cost[0] == pytest.approx(3 * pr.cost.penalty * v)
    ev = evaluate(pr, [bad, pr.space.start(), bad])
    assert len(calls) == 1 and ev.rejected.tolist() == [True, False, True]
    assert ev.cost[1] < ev.cost[0]


def test_cost_is_the_documented_combination_of_batch_metrics():
    pr = small_problem(n=3, t_final=2.0, x0=2.0, phi1=0.5, phi2=3.0, effort=0.1)
    ev = evaluate(pr, [pr.space.start()])
    sc = pr.scenarios
    res = dipc.sim.batch.simulate_batch(
        dipc.DBSMC(),
        sc.x0s,
        params=list(sc.params),
        t_final=2.0,
        disturbance=list(sc.disturbances),
        realism=list(sc.realisms),
        seeds=sc.seeds,
    )
    m = res.metrics
    expected = 2.0 * m["itae_x0"] + 0.5 * m["itae_phi1"] + 3.0 * m["itae_phi2"] + 0.1 * m["effort"]
    assert np.all(res.code == 0)
    np.testing.assert_allclose(ev.per_run[0], expected, rtol=1e-12)
    c = Cost(penalty=10.0)
    j = c.per_run(np.array([1, 0]), np.array([0.5, np.nan]), {k: np.ones(2) for k in m}, 2.0)
    assert j[0] == pytest.approx(10.0 * (2 - 0.25)) and j[1] == pytest.approx(3.01)
    with pytest.raises(ValueError, match="unknown cost"):
        Cost("nope")


def test_library_errors_name_their_own_arguments(tmp_path):
    """dipc.tuning names its arguments, not dipc tune's flags (the command line maps them: test_tuning_cli)."""
    from dipc.tuning.cmaes import optimiser_settings
    from dipc.tuning.compare import load_controller, write_comparison
    from dipc.tuning.space import parse_bound

    def refused(call, pattern):
        with pytest.raises(ValueError, match=pattern) as info:
            call()
        # no flag anywhere (the one command line quoted: where a missing best.toml comes from)
        assert "--" not in str(info.value).replace("'dipc tune --controller", ""), str(info.value)

    refused(lambda: Cost("mse"), r"^name: unknown cost 'mse'; choose from itae, iae, ise$")
    refused(lambda: Cost(effort=-1.0), r"^effort must be a finite number >= 0 \(penalty > 0\), got -1.0$")
    refused(lambda: Cost(penalty=0.0), r"^penalty must be")
    refused(lambda: make_scenarios(0), r"^n must be a positive integer, got 0$")
    refused(lambda: make_scenarios(3, -1), r"^seed must be a non-negative integer, got -1$")
    refused(lambda: optimiser_settings(-1, None, 0.25), r"^seed must be an integer in \[0, 2\^31 - 1\), got -1$")
    refused(lambda: optimiser_settings(0, 1, 0.25), r"^popsize must be an integer >= 2, got 1$")
    refused(lambda: optimiser_settings(0, None, 2.0), r"^sigma0 must be in \(0, 1\], got 2.0$")
    refused(lambda: parse_bound("c0"), r"^bound expects NAME=LOW:HIGH, got 'c0'$")
    refused(lambda: parse_bound("c0=a:b"), r"^bound expects NAME=LOW:HIGH with numbers")
    refused(lambda: make_space(dipc.DBSMC(), {"zu1": (0.5, 1.5)}), r"^bounds: zu1 needs 0 < LOW < HIGH < 1")
    refused(lambda: make_space(dipc.LQR(), {"c0": (1.0, 2.0)}), r"^bounds: unknown parameter 'c0' for lqr")
    refused(lambda: make_space(dipc.DBSMC(), {"c0": (0.5, 1.0)}), r"^bounds: the start c0 = 0.2 lies outside")
    pr = small_problem(n=2, t_final=1.0)
    refused(lambda: tune(pr, 0, tmp_path / "t", progress=False), r"^budget must be a positive integer, got 0$")
    (tmp_path / "file").write_text("x")
    refused(lambda: tune(pr, 2, tmp_path / "file", progress=False), r"^out_dir: .*file is not a directory$")
    tune(pr, 2, tmp_path / "r", progress=False)
    history = tmp_path / "r" / "history.csv"
    history.write_text(history.read_text().replace("evaluation", "evals", 1))
    refused(
        lambda: tune(pr, 2, tmp_path / "r", progress=False),
        r"^out_dir: .*history.csv has other columns than this tuning run; use another out_dir$",
    )
    tuned = tmp_path / "tuned"
    tuned.mkdir()
    refused(lambda: write_comparison(tuned, tmp_path / "c", command=""), r"^tuned_dir: .*dbsmc.toml is missing")
    for name in ("dbsmc", "lqr", "smc"):
        (tuned / f"{name}.toml").write_text(f'[controller]\nname = "{"lqr" if name == "smc" else name}"\n')
    refused(
        lambda: write_comparison(tuned, tmp_path / "c", command=""), r"^tuned_dir: .*smc.toml holds a 'lqr' controller"
    )
    (tmp_path / "noname.toml").write_text("[controller]\n")
    refused(lambda: load_controller(tmp_path / "noname.toml"), r"^path: .*noname.toml has no \[controller\] name$")
    assert not (tmp_path / "c").exists()


def test_same_seed_same_history_other_seed_other_history(tmp_path):
    pr = small_problem(n=2, t_final=1.0)
    for d, seed in (("a", 3), ("b", 3), ("c", 4)):
        tune(pr, 21, tmp_path / d, seed=seed, progress=False)
    text = {d: (tmp_path / d / "history.csv").read_text() for d in "abc"}
    assert text["a"] == text["b"]
    assert text["a"] != text["c"]


def test_interrupted_run_resumes_to_the_same_history(tmp_path):
    pr = small_problem(n=2, t_final=1.0)
    tune(pr, 30, tmp_path / "fresh", progress=False)

    def stop_after_two(rows):
        if rows[-1]["generation"] >= 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        tune(pr, 30, tmp_path / "cut", progress=False, on_generation=stop_after_two)
    names = pr.space.names
    assert 1 < len(read_history(tmp_path / "cut" / "history.csv", names)) < 30
    res = tune(pr, 30, tmp_path / "cut", progress=False)
    assert 0 < res.new < 30
    assert (tmp_path / "cut" / "history.csv").read_text() == (tmp_path / "fresh" / "history.csv").read_text()
    # a larger budget continues a finished run, as if run in one go
    tune(pr, 45, tmp_path / "cut", progress=False)
    tune(pr, 45, tmp_path / "one", progress=False)
    assert (tmp_path / "cut" / "history.csv").read_text() == (tmp_path / "one" / "history.csv").read_text()


def test_resume_with_other_settings_is_refused(tmp_path):
    tune(small_problem(n=2, t_final=1.0), 5, tmp_path / "r", progress=False)
    with pytest.raises(ValueError, match="other settings"):
        tune(small_problem(n=2, t_final=1.0, effort=1.0), 5, tmp_path / "r", progress=False)
    with pytest.raises(ValueError, match="other settings"):
        tune(small_problem(n=2, t_final=1.0), 5, tmp_path / "r", seed=1, progress=False)
    with pytest.raises(ValueError, match=r"^budget: .* already holds 5 evaluations, more than budget 3$"):
        tune(small_problem(n=2, t_final=1.0), 3, tmp_path / "r", progress=False)


def test_scenario_set_is_seeded_and_grouped():
    a, b, c = make_scenarios(50, 0), make_scenarios(50, 0), make_scenarios(50, 1)
    np.testing.assert_array_equal(a.x0s, b.x0s)
    assert a.params == b.params and a.realisms == b.realisms
    assert a.disturbances == b.disturbances and a.labels == b.labels
    assert not np.array_equal(a.x0s, c.x0s)
    assert [a.groups.count(g) for g in ("ic", "mass", "disturbance", "combined")] == [10, 10, 15, 15]
    np.testing.assert_array_equal(a.x0s[0], dipc.tables.paper_x0())
    assert np.all(np.abs(a.x0s[:, 2]) <= math.pi / 8) and np.all(np.abs(a.x0s[:, 4]) <= 0.15)
    assert np.all(a.x0s[:, 2] * a.x0s[:, 4] >= 0)
    for g, p, d, r in zip(a.groups, a.params, a.disturbances, a.realisms):
        assert (p == dipc.DIPCParams()) == (g in ("ic", "disturbance"))
        assert (d == dipc.sim.batch.KernelDisturbance()) == (g in ("ic", "mass"))
        assert r.is_ideal == (g != "combined") and p.has_friction == (g == "combined")
    assert len(make_scenarios(1, 0)) == 1
