"""dipc.bench (the library behind ``dipc bench``) at tiny sizes: structure and consistency, no timing thresholds."""

from __future__ import annotations

import pytest

from dipc.bench import LANES_ONE, METHODS, TUNE_BUDGET, BenchSettings, run_bench, steps_of


def test_steps_of_needs_whole_milliseconds():
    assert steps_of(0.2) == 200
    for bad in (0.0015, 1e-4, 0.0):
        with pytest.raises(ValueError, match="t_final"):
            steps_of(bad)


def test_unknown_skip_is_refused_before_any_work():
    with pytest.raises(ValueError, match="skip"):
        run_bench(BenchSettings(skip=frozenset({"nope"})))


def test_run_bench_rows_agree_with_the_reference():
    s = BenchSettings(
        t_final=0.02, n_batch=4, repeats=1, slow_repeats=1, law_calls=100, skip=frozenset({"python-control"})
    )
    log = []
    rep = run_bench(s, log.append)
    assert [r.method for r in rep.rows] == [m for m in METHODS if m != "python-control"]
    assert rep.n_steps == 20 and log
    rows = rep.json_rows()
    for r, j in zip(rep.rows, rows):
        assert j["method"] == r.method and j["median_s_per_trajectory"] == r.seconds > 0
        assert j["ns_per_step"] == pytest.approx(r.seconds / 20 * 1e9)
    # every ZOH path integrates the same loop: the numpy path to round-off, solve_ivp to its tolerance
    dev = {r.method: r.deviation for r in rep.rows}
    assert dev["numpy"] < 1e-12 and dev["compiled"] == 0.0 and dev["compiled-batch"] < 1e-12
    assert dev["solve_ivp"] < 1e-6
    roa = {f"roa 101x101 ({c})" for c in ("dbsmc", "lqr", "smc")}  # the study rows (STUDIES)
    tune = "tune lqr itae (50 scenarios)"
    assert {r.method for r in rep.extra} == {"solve_ivp, continuous u", LANES_ONE, tune} | roa
    # the tune row: the start and 4 generations of cma's default population (9 for LQR's 7 parameters)
    tt = rep.tune
    assert (tt.controller, tt.cost, tt.scenarios, tt.t_final) == ("lqr", "itae", 50, 0.02)
    assert (tt.evaluations, tt.generations) == (1 + 4 * 9, 4) and tt.wall > 0
    assert tt.projected(TUNE_BUDGET) == pytest.approx(TUNE_BUDGET * tt.wall / tt.evaluations)
    note = rep.row(tune).note
    assert f"{TUNE_BUDGET} evaluations in {tt.projected(TUNE_BUDGET):.1f} s; target <= 120 s" in note
    assert rep.lanes_speedup() == pytest.approx(rep.row(LANES_ONE).seconds / rep.row("compiled-batch").seconds)
    assert [m for m, _ in rep.speedups("compiled")] == ["solve_ivp", "numpy", "compiled-batch"]
    assert rep.realistic_ratio > 0 and rep.row("compiled-realistic").deviation > 0  # the realism changes the run
    assert len(rep.realistic_pairs) == 10 and min(rep.realistic_pairs) <= rep.realistic_ratio <= max(
        rep.realistic_pairs
    )
    assert [c.controller for c in rep.laws] == ["dbsmc", "lqr", "smc", "none"]
    assert all(c.compiled_s > 0 and c.python_s > 0 for c in rep.laws)


def test_skip_names_the_study_rows():
    s = BenchSettings(
        t_final=0.02, n_batch=4, repeats=1, slow_repeats=1, law_calls=100, skip=frozenset(METHODS) | {"roa"}
    )
    rep = run_bench(s)
    assert rep.rows == [] and [r.method for r in rep.extra] == ["tune lqr itae (50 scenarios)"]
    rep = run_bench(BenchSettings(**{**s.__dict__, "skip": frozenset(METHODS) | {"roa", "tune"}}))
    assert rep.extra == [] and rep.tune is None


def test_realistic_pair_spread_flags_a_busy_machine():
    from dipc.cli.bench import _pair_spread

    assert _pair_spread([]) == ""
    assert _pair_spread([1.60, 1.62, 1.65]) == "; pairs 1.60-1.65x"
    assert "busy machine, rerun" in _pair_spread([1.55, 1.62, 1.90])
