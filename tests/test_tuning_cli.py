"""``dipc tune``: the files it writes, best.toml loading back with --config, resume, bad input."""

from __future__ import annotations

import csv
import tomllib

import pytest

from dipc.cli import main

FAST = ["--scenarios", "3", "--t-final", "1.5", "--no-progress", "--quiet"]


def test_tune_writes_best_history_report_and_resumes(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["tune", "--controller", "lqr", "--budget", "12", "--out", str(out), "--seed", "1", *FAST]
    assert main(args) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "best.toml",
        "cost_curve.png",
        "history.csv",
        "report.md",
        "tune.json",
    ]
    with (out / "history.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 12
    assert list(rows[0])[:4] == ["evaluation", "generation", "cost", "best_cost"]
    assert {"Q_x0", "Q_phi2_dot", "R"} <= set(rows[0])
    best = min(rows, key=lambda r: float(r["cost"]))
    cfg = tomllib.loads((out / "best.toml").read_text())["controller"]
    assert cfg["name"] == "lqr" and cfg["R"] == float(best["R"]) and cfg["Q"][0] == float(best["Q_x0"])
    report = (out / "report.md").read_text()
    assert "![cost curve](cost_curve.png)" in report and "dipc tune --controller lqr" in report
    history = (out / "history.csv").read_text()
    assert main(args) == 0  # the same command again: replays, writes the same history
    assert (out / "history.csv").read_text() == history


@pytest.mark.parametrize("name", ["dbsmc", "smc"])
def test_best_toml_loads_back_with_config(tmp_path, capsys, name):
    out = tmp_path / name
    assert main(["tune", "--controller", name, "--budget", "6", "--out", str(out), *FAST]) == 0
    capsys.readouterr()
    cfg = str(out / "best.toml")
    assert main(["simulate", "--config", cfg, "--phi1", "0.1", "--t-final", "1"]) == 0
    assert f"{name}: status=" in capsys.readouterr().out
    # and as the start of another tuning run
    assert main(["tune", "--config", cfg, "--budget", "2", "--out", str(tmp_path / "again"), *FAST]) == 0


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--controller", "pid", "--budget", "5"], "--controller"),
        (["--controller", "none", "--budget", "5"], "--controller"),
        (["--budget", "5"], "--controller"),
        (["--controller", "dbsmc", "--cost", "mse", "--budget", "5"], "--cost"),
        (["--controller", "dbsmc", "--budget", "0"], "--budget"),
        (["--controller", "dbsmc", "--budget", "5", "--bound", "c0=0.5:1"], "--bound"),
        (["--controller", "dbsmc", "--budget", "5", "--bound", "zu1=0.5:1.5"], "--bound"),
        (["--controller", "dbsmc", "--budget", "5", "--bound", "c0"], "--bound"),
        (["--controller", "lqr", "--budget", "5", "--bound", "c0=1:2"], "--bound"),
        (["--controller", "dbsmc", "--budget", "5", "--weight", "speed=1"], "--weight"),
        (["--controller", "dbsmc", "--budget", "5", "--weight", "penalty=0"], "--weight"),
        (["--controller", "dbsmc", "--budget", "5", "--phi1", "0.2"], "--phi1"),
        (["--controller", "dbsmc", "--budget", "5", "--scheduler", "dask"], "--scheduler"),
        (["--controller", "dbsmc", "--budget", "5", "--set", "zu1=1.5"], "zu1"),
        (["--controller", "dbsmc", "--budget", "5", "--record-every", "2"], "--record-every"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, extra, needle):
    out = tmp_path / "out"
    assert main(["tune", *extra, "--out", str(out), *FAST]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err
    assert not out.exists()


def test_resume_with_other_settings_exits_2(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["tune", "--controller", "smc", "--budget", "3", "--out", str(out), *FAST]) == 0
    before = (out / "history.csv").read_text()
    assert main(["tune", "--controller", "smc", "--budget", "3", "--out", str(out), "--seed", "2", *FAST]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and "other settings" in err
    assert err == f"dipc tune: error: --out: {out} holds a tuning run with other settings (seed); use another --out\n"
    assert (out / "history.csv").read_text() == before
    # the library names its arguments (budget, out_dir); the command line its flags, in the same words as ever
    assert main(["tune", "--controller", "smc", "--budget", "2", "--out", str(out), *FAST]) == 2
    err = capsys.readouterr().err
    assert err == f"dipc tune: error: --budget: {out} already holds 3 evaluations, more than --budget 2\n"
    (out / "history.csv").write_text(before.replace("evaluation", "evals", 1))
    assert main(["tune", "--controller", "smc", "--budget", "3", "--out", str(out), *FAST]) == 2
    err = capsys.readouterr().err
    hist = out / "history.csv"
    assert err == f"dipc tune: error: --out: {hist} has other columns than this tuning run; use another --out\n"
    assert main(["tune", "--controller", "dbsmc", "--budget", "3", "--popsize", "1", "--out", str(out), *FAST]) == 2
    assert capsys.readouterr().err == "dipc tune: error: --popsize must be an integer >= 2, got 1\n"
    assert main(["tune", "--controller", "dbsmc", "--budget", "3", "--weight", "x0=-1", "--out", str(out), *FAST]) == 2
    err = capsys.readouterr().err
    assert err == "dipc tune: error: --weight: x0 must be a finite number >= 0 (penalty > 0), got -1.0\n"
