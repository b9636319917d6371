"""``dipc reproduce --quick`` end to end: files, table shapes, failed runs as data, determinism, CLI errors."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

from dipc import NoControl, simulate
from dipc.cli import main
from dipc.reproduce import run_reproduction
from dipc.reproduce.claims import VERDICTS, about, approx, around, within
from dipc.reproduce.figures import FIGURES
from dipc.reproduce.formatting import csv_text, fmt
from dipc.reproduce.studies import Config, Run, metrics_columns, metrics_row, plan
from dipc.reproduce.table2 import PAPER_TABLE2, TABLE2_COLUMNS

TABLES = ("metrics.csv", "table2.csv", "table2.md", "table2_sensitivity.csv", "claims.md", "claims.csv")
PAPER_FIGS = (
    "fig03_cart.png",
    "fig04_pendulum1.png",
    "fig05_pendulum2.png",
    "fig06_control.png",
    "fig07_mass_cart.png",
    "fig08_mass_phi1.png",
    "fig09_mass_phi2.png",
    "fig10_ic_cart.png",
    "fig11_ic_phi1.png",
    "fig12_ic_phi2.png",
    "fig13_dist_cart.png",
    "fig14_dist_phi1.png",
    "fig15_dist_phi2.png",
)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro") / "results"
    rc = main(["reproduce", "--quick", "--out", str(out), "--no-progress"])
    assert rc == 0
    return out


def _csv(path):
    return list(csv.DictReader(io.StringIO(path.read_text())))


def test_all_outputs_written(quick):
    for name in TABLES + PAPER_FIGS + ("report.md", "report.html"):
        p = quick / name
        assert p.is_file() and p.stat().st_size > 0, name
    for name in PAPER_FIGS:
        assert (quick / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (quick / "nominal.gif").read_bytes()[:6] == b"GIF89a"
    assert set(PAPER_FIGS) <= set(FIGURES)


def test_metrics_csv_one_row_per_run(quick):
    rows = _csv(quick / "metrics.csv")
    assert list(rows[0]) == metrics_columns()
    runs = plan(Config.make(quick=True))
    assert len(rows) == len(runs)
    assert {(r["study"], r["controller"], r["case"]) for r in rows} == {r.key for r in runs}
    assert {r["study"] for r in rows} == {"nominal", "mass", "ic", "disturbance", "lqr-weights"}
    assert {"dbsmc", "dbsmc-sign", "lqr", "smc"} <= {r["controller"] for r in rows}
    cells = {v.lower() for r in rows for k, v in r.items() if k not in ("study", "controller", "case")}
    assert not cells & {"nan", "inf", "-inf", "none"}
    for r in rows:
        assert r["status"] in ("ok", "fell", "diverged")
        for c in ("peak_u", "effort", "chattering", "nmae_x0", "iae_phi1", "peak_phi2"):
            assert math.isfinite(float(r[c])), (r["case"], c)


def test_failed_run_reported_as_such(quick):
    # DB-SMC from phi1 = pi/8, phi2 = 0.1: g2 < 0 at the start, the pendulum falls
    rows = {(r["study"], r["controller"], r["case"]): r for r in _csv(quick / "metrics.csv")}
    fell = rows[("ic", "dbsmc", "phi1=pi/8 phi2=0.1")]
    assert fell["status"] == "fell"
    assert 0 < float(fell["t_fail"]) < 1.0
    assert float(fell["t_end"]) == pytest.approx(float(fell["t_fail"]))
    assert fell["settling_phi1"] == ""  # not settled: an empty cell, not NaN
    ok = rows[("nominal", "dbsmc", "nominal")]
    assert ok["status"] == "ok" and ok["t_fail"] == ""
    claims = {r["id"]: r for r in _csv(quick / "claims.csv")}
    assert claims["I5"]["verdict"] == "does not hold"
    assert "fell" in claims["I5"]["measured"]


def test_failed_run_row_without_nan():
    r = simulate(NoControl(), [0, 0, 0.3, 0, 0.1, 0], t_final=3.0)
    run = Run("test", "none", "open-loop", (0, 0, 0.3, 0, 0.1, 0), r.params)
    run.result = r
    from dipc.analysis.metrics import run_metrics
    from dipc.reproduce.studies import SETTLING_BANDS, VELOCITY_BANDS

    run.metrics = run_metrics(r, SETTLING_BANDS, VELOCITY_BANDS)
    row = metrics_row(run)
    assert row["status"] == "fell" and row["t_fail"] is not None
    text = csv_text(metrics_columns(), [row])
    assert "nan" not in text.lower()
    parsed = next(csv.DictReader(io.StringIO(text)))
    assert parsed["settling_phi1"] == "" and parsed["status"] == "fell"


def test_table2_rows_and_columns(quick):
    rows = _csv(quick / "table2.csv")
    assert list(rows[0]) == TABLE2_COLUMNS
    assert [(r["signal"], r["method"]) for r in rows] == list(PAPER_TABLE2)
    for r in rows:
        assert float(r["paper_nmae"]) == pytest.approx(PAPER_TABLE2[(r["signal"], r["method"])][0])
        assert 0 < float(r["nmae"]) < float(r["nrmse"]) <= 1.0  # mean|y| <= rms <= range
    sens = _csv(quick / "table2_sensitivity.csv")
    cfg = Config.make(quick=True)
    assert len(sens) == len(cfg.horizons) * len(cfg.weightings) * 3 * 2
    md = (quick / "table2.md").read_text()
    assert "0.12606" in md and "Sensitivity" in md and "normalisation" in md


def test_claims_table(quick):
    rows = _csv(quick / "claims.csv")
    assert list(rows[0]) == ["id", "section", "claim", "measured", "verdict", "reason"]
    ids = [r["id"] for r in rows]
    assert len(ids) == len(set(ids)) >= 25
    for must in ("N1", "N3", "N9", "N10", "M1", "M2", "I1", "I5", "D1", "T1", "T7", "A1", "A2", "A3"):
        assert must in ids
    assert {r["verdict"] for r in rows} <= set(VERDICTS)
    for r in rows:
        assert r["measured"] and r["reason"], r["id"]
    md = (quick / "claims.md").read_text()
    assert all(f"| {i} |" in md for i in ids)


def test_claims_generated_from_runs(quick):
    rows = {r["id"]: r for r in _csv(quick / "claims.csv")}
    m = {(r["study"], r["controller"], r["case"]): r for r in _csv(quick / "metrics.csv")}
    peak = float(m[("nominal", "dbsmc", "nominal")]["peak_u"])
    assert f"{peak:.2f} N" in rows["N1"]["measured"]
    # the paper's own Table 2 gives 16.6 %, not the quoted 24.5 %, for phi1's NMAE
    assert rows["T7"]["verdict"] == "does not hold" and "phi1 NMAE" in rows["T7"]["reason"]


def test_report_html_self_contained(quick):
    html = (quick / "report.html").read_text()
    assert html.count("data:image/png;base64,") == len(FIGURES)
    assert html.count("data:image/gif;base64,") == 1  # the nominal animation
    assert 'src="fig' not in html and 'src="nominal' not in html
    md = (quick / "report.md").read_text()
    for name in PAPER_FIGS:
        assert f"({name})" in md
    assert "Claims check" in md and "Table 2" in md
    assert "202" not in md.split("\n", 3)[2]  # no date on the provenance line


def test_tables_deterministic(quick, tmp_path):
    run_reproduction(tmp_path, quick=True, seed=0, progress=False, figures=False)
    for name in TABLES:
        assert (tmp_path / name).read_bytes() == (quick / name).read_bytes(), name


def test_seed_changes_only_the_noise_runs(quick, tmp_path):
    run_reproduction(tmp_path, quick=True, seed=1, progress=False, figures=False)
    a = {(r["study"], r["controller"], r["case"]): r for r in _csv(quick / "metrics.csv")}
    b = {(r["study"], r["controller"], r["case"]): r for r in _csv(tmp_path / "metrics.csv")}
    changed = {k for k in a if a[k] != b[k]}
    assert changed and all(k[0] == "disturbance" and k[2] == "noise" for k in changed)


def test_tolerance_rules():
    assert about(3.0, 3.0) and about(1.5, 3.0) and about(4.5, 3.0)
    assert not about(1.49, 3.0) and not about(4.51, 3.0) and not about(None, 3.0)
    assert within(0.1, 3.0) and within(4.5, 3.0) and not within(4.6, 3.0) and not within(None, 3.0)
    assert around(4.5, 9.0, 10.0) and around(15.0, 9.0, 10.0) and not around(4.4, 9.0, 10.0)
    assert approx(24.8, 25.0) and not approx(31.0, 25.0) and not approx(None, 25.0)


def test_fmt_rules():
    assert fmt(None) == "" and fmt(float("nan")) == "" and fmt(-0.0) == "0"
    assert fmt(0.1234567891) == "0.123457" and fmt(np.float64(2.5)) == "2.5" and fmt(True) == "yes"


def test_cli_bad_out(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    assert main(["reproduce", "--quick", "--out", str(f), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "not a directory" in err
    assert main(["reproduce", "--quick", "--out", str(f / "sub"), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--out" in err


def test_cli_bad_seed(capsys):
    try:
        rc = main(["reproduce", "--seed", "-3"])
    except SystemExit as exc:
        rc = exc.code
    assert rc == 2
    assert capsys.readouterr().err.strip().count("\n") == 0
