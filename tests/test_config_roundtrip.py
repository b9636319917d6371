"""A ``best.toml`` written by ``dipc tune`` loads back with ``--config`` into every command that takes
it (simulate, animate, analyze, roa, montecarlo, benchmark, tune), and the tuned gains are the ones
each command uses: its output equals the output of the same command given the gains with ``--set``
and differs from the output with the default gains.  (``dipc reproduce`` takes no ``--config``.)"""

from __future__ import annotations

import csv
import json
import tomllib

import pytest

from dipc.cli import main
from dipc.controllers import LQR

TUNE = ["--scenarios", "3", "--t-final", "1.5", "--no-progress", "--quiet"]
#: (command, its fast options, the per-run file it writes in --out)
SWEEPS = [
    ("roa", ["--grid", "3x3", "--t-final", "1"], "roa.csv"),
    ("montecarlo", ["--n", "4", "--t-final", "1"], "montecarlo.csv"),
    ("benchmark", ["--quick", "--criteria", "saturation", "--t-final", "1"], "benchmark.csv"),
]


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    """best.toml of a small LQR tuning whose best is not its start, and the same gains as --set."""
    out = tmp_path_factory.mktemp("tuned") / "run"
    assert main(["tune", "--controller", "lqr", "--budget", "8", "--seed", "2", "--out", str(out), *TUNE]) == 0
    cfg = tomllib.loads((out / "best.toml").read_text())["controller"]
    default = LQR()
    assert (tuple(cfg["Q"]), cfg["R"]) != (tuple(default.Q), default.R)  # else the checks below prove nothing
    sets = ["--set", "Q=" + ",".join(repr(q) for q in cfg["Q"]), "--set", f"R={cfg['R']!r}"]
    return {"path": str(out / "best.toml"), "cfg": cfg, "set": sets}


def _gains(params: dict) -> tuple:
    return tuple(params["Q"]), params["R"]


def test_simulate_and_analyze_use_the_tuned_gains(tuned, tmp_path):
    want = _gains(tuned["cfg"])
    run = tmp_path / "run.json"
    assert main(["simulate", "--config", tuned["path"], "--t-final", "0.5", "--output", str(run), "--quiet"]) == 0
    meta = json.loads(run.read_text())["metadata"]["controller"]
    assert meta["name"] == "lqr" and _gains(meta["params"]) == want
    a = tmp_path / "a.json"
    assert main(["analyze", "--config", tuned["path"], "--no-run", "--json", str(a)]) == 0
    doc = json.loads(a.read_text())
    assert doc["controller"] == "lqr" and _gains(doc["params"]) == want
    d = tmp_path / "d.json"
    assert main(["analyze", "--controller", "lqr", "--no-run", "--json", str(d)]) == 0
    assert json.loads(d.read_text())["gain_du_dx"] != doc["gain_du_dx"]


def test_animate_uses_the_tuned_gains(tuned, tmp_path):
    common = ["--phi1", "0.3", "--t-final", "0.6", "--fps", "5", "--panel-width", "120", "--quiet"]
    a, b, c = (tmp_path / f"{n}.gif" for n in "abc")
    assert main(["animate", "--config", tuned["path"], *common, "--output", str(a)]) == 0
    assert main(["animate", "--controller", "lqr", *tuned["set"], *common, "--output", str(b)]) == 0
    assert main(["animate", "--controller", "lqr", *common, "--output", str(c)]) == 0
    assert a.read_bytes() == b.read_bytes() != c.read_bytes()


@pytest.mark.parametrize(("command", "fast", "table"), SWEEPS, ids=[s[0] for s in SWEEPS])
def test_sweeps_use_the_tuned_gains(tuned, tmp_path, command, fast, table):
    argv = [command, "--controller", "lqr", *fast, "--no-progress", "--quiet"]
    a, b, c = tmp_path / "config", tmp_path / "set", tmp_path / "default"
    assert main([*argv, "--config", tuned["path"], "--out", str(a)]) == 0
    assert main([*argv, *tuned["set"], "--out", str(b)]) == 0
    assert main([*argv, "--out", str(c)]) == 0
    rows = (a / table).read_text()
    assert rows == (b / table).read_text() != (c / table).read_text()


def test_tune_starts_from_the_tuned_gains(tuned, tmp_path):
    out = tmp_path / "again"
    assert main(["tune", "--config", tuned["path"], "--budget", "2", "--out", str(out), *TUNE]) == 0
    with (out / "history.csv").open() as fh:
        start = next(csv.DictReader(fh))
    q = tuple(float(start[f"Q_{s}"]) for s in ("x0", "x0_dot", "phi1", "phi1_dot", "phi2", "phi2_dot"))
    assert (q, float(start["R"])) == _gains(tuned["cfg"])
