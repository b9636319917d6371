"""`dipc controllers` and `dipc analyze`."""

from __future__ import annotations

import json

import pytest

from dipc.cli import main


def test_controllers_lists_every_parameter(capsys):
    assert main(["controllers"]) == 0
    out = capsys.readouterr().out
    for name in ("dbsmc", "lqr", "smc", "none", "c0", "Delta", "zu1", "g2_min", "Q", "R", "poles", "closed-loop poles"):
        assert name in out


def test_controllers_unknown_name(capsys):
    assert main(["controllers", "pid"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unknown controller" in err


def test_analyze_dbsmc_json(tmp_path, capsys):
    out = tmp_path / "a.json"
    assert main(["analyze", "--controller", "dbsmc", "--t-final", "5", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "closed-loop eigenvalues" in text and "sliding surface s_d2 = 0" in text
    a = json.loads(out.read_text())
    assert a["stable"] is True and a["sliding_stable"] is False
    assert a["nominal_run"]["status"] == "ok"
    assert len(a["eigenvalues"]) == 6 and len(a["sliding_eigenvalues"]) == 5


def test_analyze_plant_mismatch_changes_eigenvalues(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["analyze", "--controller", "lqr", "--no-run", "--json", str(a)]) == 0
    assert main(["analyze", "--controller", "lqr", "--no-run", "--param", "m_c=1.6", "--json", str(b)]) == 0
    ea, eb = json.loads(a.read_text())["eigenvalues"], json.loads(b.read_text())["eigenvalues"]
    assert ea != eb


@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", "--controller", "dbsmc", "--set", "zu1=2"],
        ["analyze", "--controller", "dbsmc", "--param", "J1=0"],
        ["analyze", "--controller", "pid"],
        ["analyze", "--controller", "lqr", "--json", "/nonexistent/a.json"],
    ],
)
def test_analyze_bad_input(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_analyze_json_of_an_unstable_loop(tmp_path):
    """Delta = 1 makes the linearized DB-SMC loop unstable: the infinite settling estimate and the
    missing margins are written as JSON null, not refused as non-JSON floats."""
    out = tmp_path / "a.json"
    assert main(["analyze", "--controller", "dbsmc", "--set", "Delta=1", "--no-run", "--json", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["settling_estimate_s"] is None
    assert doc["stable"] is False
