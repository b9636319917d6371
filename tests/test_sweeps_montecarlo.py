"""``dipc montecarlo``: seeded draws in their documented ranges, nominal design models, files."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import dipc
from dipc.cli import main
from dipc.sweeps.montecarlo import Uncertainty, montecarlo, montecarlo_runset

FAST = ["--n", "12", "--t-final", "2", "--no-progress", "--quiet"]


def test_draws_are_seeded_uniform_and_the_design_model_stays_nominal():
    unc = Uncertainty(mass=0.3, length=0.1, inertia=0.2, x0_spread=0.05)
    rs, drawn = montecarlo_runset({"lqr": dipc.LQR(), "smc": dipc.SMC()}, n=400, uncertainty=unc, seed=5)
    P = dipc.DIPCParams()
    for name, r in (("m_c", 0.3), ("m_p1", 0.3), ("m_p2", 0.3), ("L1", 0.1), ("L2", 0.1), ("J1", 0.2), ("J2", 0.2)):
        f = drawn[name] / getattr(P, name)
        assert f.min() >= 1 - r and f.max() <= 1 + r
        assert f.min() < 1 - 0.8 * r and f.max() > 1 + 0.8 * r  # spread over the whole range
    assert np.all(np.abs(drawn["phi1"] - np.pi / 12) <= 0.05)
    for p in rs.plants[:20]:
        assert p.r1 == pytest.approx(p.L1 / 2) and p.r2 == pytest.approx(p.L2 / 2)
    assert all(c.model == P for c in rs.controllers)
    # both controllers see the same cases
    assert np.array_equal(rs.plant[:400], rs.plant[400:]) and np.array_equal(rs.x0[:400], rs.x0[400:])
    again = montecarlo_runset([dipc.LQR()], n=400, uncertainty=unc, seed=5)[1]
    other = montecarlo_runset([dipc.LQR()], n=400, uncertainty=unc, seed=6)[1]
    assert np.array_equal(again["m_c"], drawn["m_c"]) and not np.array_equal(other["m_c"], drawn["m_c"])


def test_no_uncertainty_is_the_nominal_run_for_every_case():
    res = montecarlo([dipc.LQR()], n=5, uncertainty=Uncertainty(), t_final=3.0)
    one = dipc.simulate(dipc.LQR(), np.array([0, 0, np.pi / 12, 0, 0.1, 0]), t_final=3.0, backend="compiled")
    assert np.all(res.results[:, 2:8] == one.x[-1])


def test_montecarlo_cli_files_and_counts(tmp_path):
    out = tmp_path / "mc"
    assert main(["montecarlo", *FAST, "--controller", "lqr,smc", "--mass-uncertainty", "0.3", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "montecarlo.csv").open()))
    assert len(rows) == 24 and {"m_c", "J2", "phi1", "status", "success"} <= set(rows[0])
    s = json.loads((out / "summary.json").read_text())
    for name in ("lqr", "smc"):
        k = sum(int(r["success"]) for r in rows if r["controller"] == name)
        assert s["controllers"][name]["successes"] == k
        lo, hi = s["controllers"][name]["wilson95"]
        assert lo <= k / 12 <= hi
    for f in ("montecarlo_success.png", "montecarlo_metrics.png", "report.md"):
        assert (out / f).stat().st_size > 0


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--n", "0"], "--n"),
        (["--n", "2.5"], "--n"),
        (["--mass-uncertainty", "1.5"], "--mass-uncertainty"),
        (["--inertia-uncertainty", "-0.1"], "--inertia-uncertainty"),
        (["--x0-spread", "-1"], "--x0-spread"),
        (["--friction-range", "0.2,0.1"], "--friction-range"),
        (["--lag-range", "0.1,0"], "--lag-range"),
        (["--sensor-noise-range", "nan,1"], "--sensor-noise-range"),
    ],
)
def test_bad_input(tmp_path, capsys, argv, option):
    assert main(["montecarlo", *FAST, *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and option in err
    assert not (tmp_path / "o").exists()


def test_friction_range_draws_the_plant_friction_only():
    rs, drawn = montecarlo_runset([dipc.LQR()], n=50, uncertainty=Uncertainty(friction=(0.1, 0.3)), seed=2)
    for name in ("b0", "b1", "b2"):
        assert drawn[name].min() >= 0.1 and drawn[name].max() <= 0.3
        assert [getattr(p, name) for p in rs.plants] == drawn[name].tolist()
    assert not rs.controllers[0].model.has_friction


def test_realism_ranges_are_drawn_per_case_and_keep_the_plant_draws():
    unc = Uncertainty(mass=0.2, lag=(0.0, 0.02), delay=(0.0, 0.01), sensor_noise=(0.0, 0.001))
    rs, drawn = montecarlo_runset([dipc.LQR(), dipc.SMC()], n=30, uncertainty=unc, seed=4)
    plain = montecarlo_runset([dipc.LQR()], n=30, uncertainty=Uncertainty(mass=0.2), seed=4)[1]
    assert np.array_equal(drawn["m_c"], plain["m_c"])  # the realism draws leave the plant draws alone
    assert np.all((drawn["tau_u"] >= 0) & (drawn["tau_u"] <= 0.02))
    assert np.allclose(drawn["delay"] / 1e-3, np.round(drawn["delay"] / 1e-3))
    assert [r.tau_u for r in rs.realisms] == drawn["tau_u"].tolist()
    assert np.array_equal(rs.realism[:30], rs.realism[30:]) and np.array_equal(rs.seeds[:30], rs.seeds[30:])
    res = montecarlo([dipc.LQR()], n=4, uncertainty=unc, seed=4, t_final=2.0)
    i = 2
    one = dipc.simulate_batch(
        dipc.LQR(),
        res.runset.x0[i],
        params=res.runset.plants[i],
        realism=res.runset.realisms[i],
        seeds=[res.runset.seeds[i]],
        t_final=2.0,
    )
    assert one.x_final[0].tolist() == res.results[i, 2:8].tolist()
