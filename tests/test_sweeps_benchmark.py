"""``dipc benchmark``: dfki scoring rules, critical severity, seeded byte-for-byte files, bad input."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import dipc
from dipc.cli import main
from dipc.sim.batch import KernelDisturbance
from dipc.sweeps.benchmark import CRITERIA, BenchmarkResult, Criterion, benchmark, benchmark_runset, benchmark_scores
from dipc.sweeps.success import Success

QUICK = ["--quick", "--t-final", "4", "--no-progress", "--quiet", "--chunk-size", "40"]


def fake_result(success_by_level: dict[str, list[list[bool]]], stochastic: dict[str, bool]) -> BenchmarkResult:
    crits, table, ok = {}, {"criterion": [], "level": [], "severity": [], "rep": [], "seed": []}, []
    for name, levels in success_by_level.items():
        crits[name] = Criterion(
            name, "", tuple(float(i) for i in range(len(levels))), len(levels[0]), stochastic[name], ""
        )
        for li, reps in enumerate(levels):
            for r, s in enumerate(reps):
                for k, v in (("criterion", name), ("level", li), ("severity", float(li)), ("rep", r), ("seed", None)):
                    table[k].append(v)
                ok.append(s)
    rs, _ = benchmark_runset([dipc.LQR()], criteria={"saturation": CRITERIA["saturation"]}, t_final=1.0)
    rs = type(rs)(
        controllers=rs.controllers,
        names=("c",),
        ctrl=np.zeros(len(ok), np.int64),
        x0=np.zeros((len(ok), 6)),
        plants=rs.plants[:1],
        plant=np.zeros(len(ok), np.int64),
    )
    return BenchmarkResult(rs, table, crits, np.zeros((len(ok), 1)), np.array(ok), Success())


def test_scores_follow_the_dfki_rules():
    T, F = True, False
    res = fake_result(
        {
            "det": [[T], [T], [F], [T]],  # fraction of runs: 3/4; critical: level 2
            "sto": [[T, T, T], [T, T, F], [T, F, F], [T, T, F]],  # >half: T, T, F, T -> 3/4; critical 2
            "all": [[T, T], [T, T]],
        },
        {"det": False, "sto": True, "all": True},
    )
    s = benchmark_scores(res)["c"]
    assert s["criteria"]["det"]["score"] == 0.75 and s["criteria"]["det"]["critical"] == 2.0
    assert s["criteria"]["sto"]["score"] == 0.75 and s["criteria"]["sto"]["critical"] == 2.0
    assert s["criteria"]["sto"]["fraction"] == pytest.approx([1, 2 / 3, 1 / 3, 2 / 3])
    assert s["criteria"]["all"]["critical"] is None
    assert s["overall"] == pytest.approx((0.75 + 0.75 + 1.0) / 3)


def test_levels_cover_nominal_to_severe():
    for c in CRITERIA.values():
        assert len(c.levels) == 21
        assert c.reps == (
            10 if c.stochastic else (2 if c.name in ("m_c", "m_p1", "m_p2", "L1", "L2", "J1", "J2") else 1)
        )
    assert CRITERIA["m_c"].levels[0] == 1.0 and CRITERIA["m_c"].levels[-1] == pytest.approx(10.0)
    assert CRITERIA["saturation"].levels[0] == np.inf and CRITERIA["saturation"].levels[-1] == pytest.approx(2.0)
    assert CRITERIA["force-noise"].levels[0] == 0.0


def test_the_mismatch_is_in_the_plant_only_and_both_directions():
    rs, table = benchmark_runset([dipc.DBSMC()], criteria={"m_p2": CRITERIA["m_p2"]}, t_final=1.0)
    m = np.array([p.m_p2 for p in rs.plants])
    assert m[-2] == pytest.approx(3.0) and m[-1] == pytest.approx(0.03)
    assert rs.controllers[0].model == dipc.DIPCParams()


def test_same_seed_same_bytes_other_seed_other_draws(tmp_path):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    argv = ["benchmark", *QUICK, "--controller", "lqr,smc"]
    assert main([*argv, "--out", str(a)]) == 0
    assert main([*argv, "--out", str(b)]) == 0
    for f in ("benchmark.csv", "scores.csv", "scores.md", "benchmark_severity.png", "summary.json", "report.md"):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
    assert main([*argv, "--seed", "1", "--out", str(c)]) == 0
    rows_a = list(csv.DictReader((a / "benchmark.csv").open()))
    rows_c = list(csv.DictReader((c / "benchmark.csv").open()))
    pert = [i for i, r in enumerate(rows_a) if r["criterion"] == "perturbation" and r["level"] == "1"]
    assert all(rows_a[i]["seed"] and rows_a[i]["seed"] != rows_c[i]["seed"] for i in pert)
    # the score table is the CSV's successes read by the rules
    scores = {r["controller"]: r for r in csv.DictReader((a / "scores.csv").open())}
    for name in ("lqr", "smc"):
        mine = [r for r in rows_a if r["controller"] == name and r["criterion"] == "saturation"]
        assert float(scores[name]["saturation"]) == pytest.approx(np.mean([int(r["success"]) for r in mine]), abs=1e-3)
        sto = [r for r in rows_a if r["controller"] == name and r["criterion"] == "initial-angle"]
        levels = sorted({int(r["level"]) for r in sto})
        passed = [np.mean([int(r["success"]) for r in sto if int(r["level"]) == li]) > 0.5 for li in levels]
        assert float(scores[name]["initial-angle"]) == pytest.approx(np.mean(passed), abs=1e-3)


def test_force_noise_runs_are_the_seeded_kernel_noise():
    res = benchmark([dipc.LQR()], quick=True, criteria=["force-noise"], t_final=3.0)
    i = next(j for j, (lv, r) in enumerate(zip(res.table["level"], res.table["rep"])) if lv == 3 and r == 1)
    sigma = res.table["severity"][i]
    d = KernelDisturbance(noise_std=sigma)
    one = dipc.simulate_batch(dipc.LQR(), res.runset.x0[i], disturbance=d, seeds=[res.table["seed"][i]], t_final=3.0)
    assert one.x_final[0].tolist() == res.results[i, 2:8].tolist()


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--criteria", "m_c,wind"], "--criteria"),
        (["--t-final", "2"], "--t-final"),
        (["--controller", "x"], "--controller"),
    ],
)
def test_bad_input(tmp_path, capsys, argv, option):
    assert main(["benchmark", *QUICK, *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and option in err
    assert not (tmp_path / "o").exists()


def test_hardware_criteria_are_the_realism_and_friction_runs():
    res = benchmark([dipc.LQR()], quick=True, criteria=["actuator-lag", "friction-coulomb"], t_final=3.0)
    lag = res.table["criterion"].index("actuator-lag") + 2
    one = dipc.simulate_batch(
        dipc.LQR(), res.runset.x0[lag], realism=dipc.Realism(tau_u=res.table["severity"][lag]), t_final=3.0
    )
    assert one.x_final[0].tolist() == res.results[lag, 2:8].tolist()
    cou = res.table["criterion"].index("friction-coulomb") + 3
    k = res.table["severity"][cou]
    plant = dipc.DIPCParams(cf0=5 * k, cf1=0.01 * k, cf2=0.01 * k)
    one = dipc.simulate_batch(dipc.LQR(), res.runset.x0[cou], params=plant, t_final=3.0)
    assert one.x_final[0].tolist() == res.results[cou, 2:8].tolist()
    assert not res.runset.controllers[0].model.has_friction
