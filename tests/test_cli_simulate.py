"""``dipc simulate`` end to end, in-process (dipc.cli.main) plus one console-script smoke test."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import dipc
from dipc.cli import main

COLUMNS = ["t", "x0", "x0_dot", "phi1", "phi1_dot", "phi2", "phi2_dot", "u"]
PAPER_ARGS = ["simulate", "--controller", "dbsmc", "--phi1", "0.2618", "--phi2", "0.1", "--t-final", "1"]


def run_cli(argv: list[str]) -> int:
    """Exit code of ``dipc argv`` (argparse errors raise SystemExit, handled errors return 2)."""
    try:
        return int(main(argv) or 0)
    except SystemExit as exc:  # argparse
        return int(exc.code if exc.code is not None else 0)


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "error" in lines[0]
    return lines[0]


def _read_csv(path: Path):
    meta, body = [], []
    for line in path.read_text().splitlines():
        (meta if line.startswith("#") else body).append(line)
    rows = list(csv.reader(body))
    return meta, rows[0], np.array(rows[1:], dtype=float)


# ---------------------------------------------------------------- successful runs


def test_simulate_json(tmp_path, capsys):
    out = tmp_path / "run.json"
    assert run_cli([*PAPER_ARGS, "--output", str(out)]) == 0
    doc = json.loads(out.read_text())
    n = len(doc["t"])
    assert n == 1001
    for c in COLUMNS:
        assert isinstance(doc[c], list) and len(doc[c]) == n, c
    assert doc["status"] == "ok"
    meta = doc["metadata"]
    assert meta["dipc_version"] == dipc.__version__
    assert meta["plant"] == dipc.DIPCParams().to_dict()
    assert meta["controller"]["name"] == "dbsmc"
    assert meta["controller"]["params"]["c2"] == 6.5
    assert meta["integration"]["dt"] == 1e-3 and meta["integration"]["t_final"] == 1.0
    assert "seed" in meta
    assert doc["phi1"][0] == 0.2618 and doc["phi2"][0] == 0.1
    # the file holds what the library computes
    r = dipc.simulate(dipc.DBSMC(), [0, 0, 0.2618, 0, 0.1, 0], t_final=1.0)
    np.testing.assert_array_equal(np.array(doc["phi2"]), r.x[:, 4])
    np.testing.assert_array_equal(np.array(doc["u"]), r.u)
    assert "status=ok" in capsys.readouterr().out


def test_simulate_csv_matches_json(tmp_path):
    j, c = tmp_path / "run.json", tmp_path / "run.csv"
    assert run_cli([*PAPER_ARGS, "--quiet", "--output", str(j)]) == 0
    assert run_cli([*PAPER_ARGS, "--quiet", "--output", str(c)]) == 0
    doc = json.loads(j.read_text())
    meta, header, data = _read_csv(c)
    assert header == COLUMNS
    assert data.shape == (len(doc["t"]), len(COLUMNS))
    for i, name in enumerate(COLUMNS):
        np.testing.assert_array_equal(data[:, i], np.array(doc[name]))
    text = "\n".join(meta)
    assert meta and all(line.startswith("# ") for line in meta)
    assert 'status: "ok"' in text or "status: ok" in text
    for key in ("dipc_version", "plant", "controller", "integration", "seed"):
        assert f"# {key}:" in text, key


def test_param_changes_plant(tmp_path):
    out = tmp_path / "run.json"
    assert run_cli([*PAPER_ARGS, "--quiet", "--param", "m_c=1.2", "--param", "J2=0.004", "--output", str(out)]) == 0
    meta = json.loads(out.read_text())["metadata"]
    assert meta["plant"]["m_c"] == 1.2 and meta["plant"]["J2"] == 0.004
    assert meta["plant"]["m_p1"] == 0.5
    # the controller is designed on the same plant unless --model-param says otherwise
    assert meta["controller"]["params"]["model"]["m_c"] == 1.2


def test_model_param_only_changes_design_model(tmp_path):
    out = tmp_path / "run.json"
    assert run_cli([*PAPER_ARGS, "--quiet", "--model-param", "m_c=1.0", "--output", str(out)]) == 0
    meta = json.loads(out.read_text())["metadata"]
    assert meta["plant"]["m_c"] == 0.8
    assert meta["controller"]["params"]["model"]["m_c"] == 1.0


def test_set_changes_controller(tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert run_cli([*PAPER_ARGS, "--quiet", "--output", str(a)]) == 0
    assert run_cli([*PAPER_ARGS, "--quiet", "--set", "c2=5.0", "--set", "C=4", "--output", str(b)]) == 0
    da, db = json.loads(a.read_text()), json.loads(b.read_text())
    assert db["metadata"]["controller"]["params"]["c2"] == 5.0
    assert db["metadata"]["controller"]["params"]["C"] == 4.0
    assert da["u"] != db["u"]


def test_config_file_and_override(tmp_path):
    cfg = tmp_path / "run.toml"
    cfg.write_text(
        '[plant]\nm_c = 1.0\n\n[controller]\nname = "lqr"\nR = 0.01\n\n[simulation]\nt_final = 0.5\nphi1 = 0.05\n'
    )
    out = tmp_path / "run.json"
    assert run_cli(["simulate", "--quiet", "--config", str(cfg), "--output", str(out)]) == 0
    doc = json.loads(out.read_text())
    meta = doc["metadata"]
    assert meta["plant"]["m_c"] == 1.0
    assert meta["controller"]["name"] == "lqr" and meta["controller"]["params"]["R"] == 0.01
    assert meta["integration"]["t_final"] == 0.5 and len(doc["t"]) == 501
    assert doc["phi1"][0] == 0.05

    assert (
        run_cli(
            [
                "simulate",
                "--quiet",
                "--config",
                str(cfg),
                "--param",
                "m_c=1.3",
                "--t-final",
                "0.2",
                "--phi1",
                "0.02",
                "--set",
                "R=0.02",
                "--output",
                str(out),
            ]
        )
        == 0
    )
    doc = json.loads(out.read_text())
    meta = doc["metadata"]
    assert meta["plant"]["m_c"] == 1.3
    assert meta["controller"]["name"] == "lqr" and meta["controller"]["params"]["R"] == 0.02
    assert meta["integration"]["t_final"] == 0.2 and len(doc["t"]) == 201
    assert doc["phi1"][0] == 0.02

    # --controller overrides the config's controller name
    cfg2 = tmp_path / "name_only.toml"
    cfg2.write_text('[controller]\nname = "lqr"\n\n[simulation]\nt_final = 0.1\n')
    assert (
        run_cli(
            [
                "simulate",
                "--quiet",
                "--config",
                str(cfg2),
                "--controller",
                "dbsmc",
                "--set",
                "c2=6",
                "--output",
                str(out),
            ]
        )
        == 0
    )
    meta = json.loads(out.read_text())["metadata"]
    assert meta["controller"]["name"] == "dbsmc" and meta["controller"]["params"]["c2"] == 6.0


def test_fell_run_is_written_with_status(tmp_path):
    out = tmp_path / "fall.json"
    assert run_cli(["simulate", "--quiet", "--phi1", "0.1", "--t-final", "2", "--output", str(out)]) == 0
    doc = json.loads(out.read_text())
    assert doc["status"] == "fell"
    assert abs(doc["phi1"][-1]) > math.pi / 2 or abs(doc["phi2"][-1]) > math.pi / 2
    assert doc["metadata"]["t_fail"] == doc["t"][-1]


# ---------------------------------------------------------------- bad input


BAD = [
    pytest.param(["--bogus-option"], id="unknown-option"),
    pytest.param(["--param", "mass=1"], id="unknown-param"),
    pytest.param(["--param", "m_c=-1"], id="negative-param"),
    pytest.param(["--param", "m_c=abc"], id="non-numeric-param"),
    pytest.param(["--param", "m_c"], id="param-without-value"),
    pytest.param(["--phi1", "nan"], id="phi1-nan"),
    pytest.param(["--phi1", "inf"], id="phi1-inf"),
    pytest.param(["--phi2", "-inf"], id="phi2-minus-inf"),
    pytest.param(["--set", "unknown=1"], id="unknown-set"),
    pytest.param(["--set", "c2=-1"], id="bad-set-value"),
    pytest.param(["--t-final", "0"], id="zero-t-final"),
    pytest.param(["--t-final", "1.0005"], id="t-final-not-multiple"),
    pytest.param(["--substeps", "0"], id="zero-substeps"),
    pytest.param(["--controller", "pid"], id="unknown-controller"),
    pytest.param(["--config", "missing.toml"], id="missing-config"),
]


@pytest.mark.parametrize("extra", BAD)
def test_bad_input_exit_2_one_line_no_file(tmp_path, capsys, extra, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "run.json"
    argv = ["simulate", "--controller", "dbsmc", "--t-final", "0.1", "--output", str(out), *extra]
    if extra[0] == "--controller":
        argv = ["simulate", "--t-final", "0.1", "--output", str(out), *extra]
    assert run_cli(argv) == 2
    _one_line_error(capsys)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("target", ["nodir/run.json", "run.txt", "run"])
def test_bad_output_path(tmp_path, capsys, target):
    assert run_cli([*PAPER_ARGS, "--output", str(tmp_path / target)]) == 2
    line = _one_line_error(capsys)
    assert "--output" in line
    assert list(tmp_path.iterdir()) == []


def test_bad_config_table(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[plant]\nm_c = 1.0\n[plants]\nx = 1\n")
    assert run_cli(["simulate", "--config", str(cfg), "--output", str(tmp_path / "r.json")]) == 2
    _one_line_error(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_existing_output_survives_failed_run(tmp_path, capsys):
    out = tmp_path / "run.json"
    assert run_cli([*PAPER_ARGS, "--quiet", "--output", str(out)]) == 0
    before = out.read_bytes()
    for bad in (["--param", "m_c=-1"], ["--set", "unknown=1"], ["--phi1", "nan"]):
        assert run_cli([*PAPER_ARGS, "--output", str(out), *bad]) == 2
        _one_line_error(capsys)
        assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.json"]


def test_console_script_help():
    exe = Path(sys.executable).with_name("dipc")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "dipc"]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run([*cmd, "simulate", "--help"], capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    for opt in ("--controller", "--param", "--set", "--output", "--config", "--phi1"):
        assert opt in proc.stdout


def test_python_m_dipc_runs_the_cli_and_importing_it_does_not(capsys):
    import runpy

    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-m", "dipc", "--version"], capture_output=True, text=True, timeout=120, env=env
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["dipc", dipc.__version__]
    bad = subprocess.run(
        [sys.executable, "-m", "dipc", "simulate", "--dt", "0"], capture_output=True, text=True, timeout=120, env=env
    )
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1
    runpy.run_module("dipc.__main__", run_name="dipc.__main__")  # imported, not run: no exit, nothing printed
    assert capsys.readouterr() == ("", "")
