"""dipc.bench (the library behind ``dipc bench``) at tiny sizes: structure and consistency, no timing thresholds."""

from __future__ import annotations

import re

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
    assert dev["compiled-user-law"] == 0.0 and dev["compiled-batch-user-law"] == 0.0  # the built-in LQR's numbers
    user = {"compiled (lqr)", "compiled-batch (lqr)"}
    assert {r.method for r in rep.extra} == {"solve_ivp, continuous u", LANES_ONE, tune} | roa | user
    assert [m for m, _ in rep.user_law_ratios()] == ["compiled-user-law", "compiled-batch-user-law"]
    # the tune row: the start and 4 generations of cma's default population (9 for LQR's 7 parameters)
    tt = rep.tune
    assert (tt.controller, tt.cost, tt.scenarios, tt.t_final) == ("lqr", "itae", 50, 0.02)
    assert (tt.evaluations, tt.generations) == (1 + 4 * 9, 4) and tt.wall > 0
    assert tt.projected(TUNE_BUDGET) == pytest.approx(TUNE_BUDGET * tt.wall / tt.evaluations)
    note = rep.row(tune).note
    assert f"{TUNE_BUDGET} evaluations in {tt.projected(TUNE_BUDGET):.1f} s; not in --json" in note
    assert all("target" not in r.note for r in rep.extra)  # measurements, no verdicts
    assert rep.lanes_speedup() == pytest.approx(rep.row(LANES_ONE).seconds / rep.row("compiled-batch").seconds)
    assert [m for m, _ in rep.speedups("compiled")] == ["solve_ivp", "numpy", "compiled-batch"]
    assert rep.row("compiled-realistic").deviation > 0  # the realism changes the run
    pairs, per = rep.realistic, rep.settings.compiled_repeats // 5  # 10 groups of `per` pairs
    assert len(pairs.a) == len(pairs.b) == 10 and all(len(g) == per for g in pairs.a + pairs.b + pairs.a_cpu)
    assert (
        rep.row("compiled-realistic").seconds == pairs.median("a") and rep.row("compiled-realistic").repeats == 10 * per
    )
    groups = pairs.group_ratios()
    assert len(groups) == 10 and min(groups) <= pairs.median_ratio() <= max(groups) and pairs.fastest_ratio() > 0
    both = rep.realistic_measured  # the same pairs with the realistic run's measured states recorded too
    assert len(both.a) == 10 and all(len(g) == per for g in both.a + both.b) and both.fastest_ratio() > 0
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


def _pairs(a, b):
    from dipc.bench import Paired

    return Paired(a=a, b=b, a_cpu=a, b_cpu=b)


def test_paired_statistics_of_known_times():
    p = _pairs([[3.0, 6.0], [2.8, 3.2]], [[2.0, 2.0], [1.6, 2.0]])
    assert p.fastest_ratio() == pytest.approx(2.8 / 1.6)
    assert p.pair_ratios() == pytest.approx([1.5, 3.0, 1.75, 1.6])
    assert p.median_ratio() == pytest.approx((1.6 + 1.75) / 2)
    assert p.group_ratios() == pytest.approx([2.25, 1.675])
    assert p.median("a") == pytest.approx(3.1) and p.median("b") == pytest.approx(2.0)


def test_paired_times_alternate_the_order_and_time_each_run():
    from dipc.bench import paired_times

    calls = []
    p = paired_times(lambda: calls.append("a"), lambda: calls.append("b"), 2, 3)
    assert "".join(calls) == "abbaab" + "baabba"  # the order flips from pair to pair, across groups too
    assert [len(g) for g in p.a + p.b + p.a_cpu + p.b_cpu] == [3] * 8
    assert all(t >= 0 for g in p.a + p.b for t in g)


def test_realistic_ratios_and_busy_machine(capsys):
    from dipc.cli.bench import print_realistic

    print_realistic(_pairs([[1.49, 1.60]] * 3, [[1.0, 1.05]] * 3))
    out = capsys.readouterr().out
    assert "1.490x the ideal compiled step by the fastest runs, the same records; median" in out
    assert "target" not in out and not re.search(r"\bmet\b", out)
    assert "median of the 6 alternating pairs" in out and "; groups 1.51-1.51x" in out and "rerun" not in out
    assert "measured states" not in out
    print_realistic(_pairs([[1.52, 1.60], [1.60, 2.40]], [[1.0, 1.0], [1.0, 1.0]]), _pairs([[1.55, 1.7]], [[1.0, 1.1]]))
    out = capsys.readouterr().out
    assert "1.520x the ideal compiled step by the fastest runs, the same records; median" in out
    assert "target" not in out and not re.search(r"\bmet\b", out)
    assert "with its measured states recorded too (dipc.simulate's default): 1.550x by the fastest runs" in out
    assert "; groups 1.56-2.00x (they differ by more than 20 %: a busy machine, rerun)" in out
