"""The tuned-vs-tuned comparison and the committed tuned parameters (docs/tuned/*.toml)."""

from __future__ import annotations

from pathlib import Path

import pytest

import dipc
from dipc.analysis.linear import closed_loop
from dipc.cli import main
from dipc.reproduce.studies import Config
from dipc.tuning import make_space
from dipc.tuning.compare import load_controller, table2_measures, write_comparison
from dipc.tuning.files import best_toml

TUNED = Path(__file__).resolve().parents[1] / "docs" / "tuned"


def _write_tuned(d: Path) -> None:
    d.mkdir()
    for c in (dipc.DBSMC(c0=0.5), dipc.LQR(R=0.01), dipc.SMC(lam=3.0)):
        (d / f"{c.name}.toml").write_text(best_toml(c, dipc.DIPCParams(), ["test record"]))


def test_comparison_report_has_every_controller_twice(tmp_path):
    _write_tuned(tmp_path / "tuned")
    path = write_comparison(
        tmp_path / "tuned", tmp_path / "out", command="cmd", scenarios=3, t_final=1.0, quick=True, roa_grid_n=3
    )
    text = path.read_text()
    for name in ("dbsmc", "lqr", "smc"):
        for which in ("default", "tuned"):
            assert text.count(f"| {name}/{which} |") == 4  # Table 2, cost, ROA and benchmark tables
    assert "paper, dbsmc" in text and "test record" in text and "`cmd`" in text
    assert "## Benchmark score" in text and "## Region of attraction" in text


def test_load_controller_round_trips_best_toml(tmp_path):
    c = dipc.SMC(poles=(-1.0, -2.0, -3.0, -4.0, -5.0), eta=2.0)
    p = tmp_path / "smc.toml"
    p.write_text(best_toml(c, dipc.DIPCParams(), ["x"]))
    back, info = load_controller(p)
    assert back == c and info["header"] == ["x"]


def test_table2_measures_match_the_reproduction_protocol():
    cfg = Config.make(quick=True)
    m = table2_measures(dipc.LQR(), cfg)
    res = dipc.simulate(dipc.LQR(), dipc.tables.paper_x0(), t_final=cfg.t_sim, dt=cfg.dt)
    y = res.x[:, 0]
    assert m["status"] == "ok"
    assert m["x0"]["nmae"] == pytest.approx(dipc.analysis.metrics.nmae(y), rel=1e-12)


def test_compare_bad_input_exits_2(tmp_path, capsys):
    assert main(["tune", "--compare", str(tmp_path / "nope"), "--out", str(tmp_path / "o")]) == 2
    assert "--compare" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["tune", "--compare", str(tmp_path / "empty"), "--out", str(tmp_path / "o")]) == 2
    assert "missing" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("name", ["dbsmc", "lqr", "smc"])
def test_committed_tuned_parameters_load_and_satisfy_their_bounds(name, capsys):
    path = TUNED / f"{name}.toml"
    ctrl, _ = load_controller(path)
    space = make_space(make_controller_default(name))
    values = make_space(ctrl).start()
    assert space.in_bounds(values) and closed_loop(ctrl).stable
    assert main(["simulate", "--config", str(path), "--phi1", "0.2618", "--phi2", "0.1", "--quiet"]) == 0


def make_controller_default(name):
    return dipc.controllers.make_controller(name)


@pytest.mark.parametrize("name", ["dbsmc", "lqr", "smc"])
def test_committed_tuned_parameters_reproduce_their_recorded_cost(name):
    import re

    from dipc.tuning import Cost, Problem, evaluate, make_scenarios

    ctrl, info = load_controller(TUNED / f"{name}.toml")
    recorded = float(re.search(r"cost itae = ([0-9.eE+-]+) over 50 scenarios", " ".join(info["header"])).group(1))
    space = make_space(ctrl)
    ev = evaluate(Problem(space, Cost(), make_scenarios(50, 0)), [space.start()])
    assert ev.cost[0] == pytest.approx(recorded, rel=1e-5)
