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
    a, b, c = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "c.json"
    assert main(["analyze", "--controller", "lqr", "--no-run", "--json", str(a)]) == 0
    # as in dipc simulate: --param changes the plant and the design model, --model-param only the model
    assert main(["analyze", "--controller", "lqr", "--no-run", "--param", "m_c=1.6", "--json", str(b)]) == 0
    assert main(["analyze", "--controller", "lqr", "--no-run", "--model-param", "m_c=1.6", "--json", str(c)]) == 0
    da, db, dc = (json.loads(p.read_text()) for p in (a, b, c))
    assert da["eigenvalues"] != db["eigenvalues"] and da["eigenvalues"] != dc["eigenvalues"]
    assert db["plant"]["m_c"] == 1.6 and dc["plant"]["m_c"] == da["plant"]["m_c"] != 1.6
    assert db["gain_du_dx"] == dc["gain_du_dx"] != da["gain_du_dx"]  # both designed on m_c = 1.6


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


def test_analyze_config_as_simulate(tmp_path):
    """--config gives the controller, its gains, the plant (and the design model) and the nominal
    horizon, as in dipc simulate; a flag overrides the file."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(
        '[controller]\nname = "dbsmc"\nc2 = 7.5\nDelta = 3.0\n\n[plant]\nm_c = 0.8\n\n[simulation]\nt_final = 2.0\n'
    )
    out = tmp_path / "a.json"
    assert main(["analyze", "--config", str(cfg), "--json", str(out)]) == 0
    a = json.loads(out.read_text())
    assert a["controller"] == "dbsmc" and a["params"]["c2"] == 7.5 and a["params"]["Delta"] == 3.0
    assert a["plant"]["m_c"] == 0.8 and a["nominal_run"]["t_final"] == 2.0
    assert main(["analyze", "--config", str(cfg), "--set", "c2=6", "--t-final", "1", "--json", str(out)]) == 0
    b = json.loads(out.read_text())
    assert b["params"]["c2"] == 6.0 and b["params"]["Delta"] == 3.0 and b["nominal_run"]["t_final"] == 1.0
    assert b["eigenvalues"] != a["eigenvalues"]


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ('[controller]\nname = "dbsmc"\nzu1 = 2.0\n', "[controller] zu1"),
        ("[plant]\nm_c = 1.0\n", "--controller is required"),
        ('[controller]\nname = "lqr"\n\n[simulation]\nt_final = -1.0\n', "[simulation] t_final"),
        ("[nonsense]\n", "unknown table"),
    ],
)
def test_analyze_bad_config(tmp_path, capsys, text, needle):
    cfg = tmp_path / "c.toml"
    cfg.write_text(text)
    out = tmp_path / "a.json"
    assert main(["analyze", "--config", str(cfg), "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err and not out.exists()


def test_analyze_missing_config(tmp_path, capsys):
    assert main(["analyze", "--config", str(tmp_path / "none.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--config" in err
