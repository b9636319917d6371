"""``dipc roa`` and the ROA library: maps, fractions, resume byte for byte, Dask, bad input."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import dipc
from dipc.analysis.linear import g2_zero_phi1
from dipc.cli import main
from dipc.sweeps import Success, roa_grid, roa_sample
from dipc.sweeps import runner as runner_mod

FAST = ["--grid", "6x5", "--t-final", "1.5", "--no-progress", "--quiet", "--chunk-size", "16"]
FILES = ("roa.csv", "roa_success.png", "roa_settling.png", "summary.json", "report.md", "sweep.json")


def files(d):
    return {name: (d / name).read_bytes() for name in FILES}


def test_roa_cli_writes_every_file(tmp_path):
    out = tmp_path / "r"
    assert main(["roa", *FAST, "--controller", "dbsmc,lqr", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "roa.csv").open()))
    assert len(rows) == 2 * 30
    assert {r["controller"] for r in rows} == {"dbsmc", "lqr"}
    assert set(rows[0]) >= {"phi1", "phi2", "status", "success", "settling_phi1", "settling_x0"}
    assert {r["status"] for r in rows} <= {"ok", "fell", "diverged"}
    summary = json.loads((out / "summary.json").read_text())
    for name in ("dbsmc", "lqr"):
        c = summary["controllers"][name]
        mine = [r for r in rows if r["controller"] == name]
        assert c["successes"] == sum(int(r["success"]) for r in mine)
        assert c["fraction"] == pytest.approx(c["successes"] / 30)
    assert "g2_edges" in summary
    for f in ("roa_success.png", "roa_settling.png"):
        assert (out / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_interrupted_roa_resumes_to_the_same_bytes(tmp_path, monkeypatch):
    ref = tmp_path / "ref"
    assert main(["roa", *FAST, "--out", str(ref)]) == 0
    cut = tmp_path / "cut"
    real = runner_mod.run_chunk
    n = {"calls": 0}

    def stop_after_two(rs, lo, hi):
        n["calls"] += 1
        if n["calls"] > 2:
            raise KeyboardInterrupt
        return real(rs, lo, hi)

    monkeypatch.setattr(runner_mod, "run_chunk", stop_after_two)
    assert main(["roa", *FAST, "--out", str(cut)]) == 130  # Ctrl-C
    assert not (cut / "roa.csv").exists()
    monkeypatch.setattr(runner_mod, "run_chunk", real)
    assert main(["roa", *FAST, "--out", str(cut)]) == 0
    assert files(cut) == files(ref)
    # different options on the same directory: refused, then --force
    assert main(["roa", *FAST, "--t-final", "1.0", "--out", str(cut)]) == 2
    assert files(cut) == files(ref)
    assert main(["roa", *FAST, "--t-final", "1.0", "--out", str(cut), "--force"]) == 0
    assert files(cut)["roa.csv"] != files(ref)["roa.csv"]


def test_roa_on_a_local_dask_cluster_writes_the_same_files(tmp_path):
    pytest.importorskip("distributed")
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["roa", *FAST, "--controller", "lqr", "--out", str(a)]) == 0
    assert main(["roa", *FAST, "--controller", "lqr", "--out", str(b), "--scheduler", "local"]) == 0
    assert files(a) == files(b)


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--grid", "0x5"], "--grid"),
        (["--grid", "5.5x5"], "--grid"),
        (["--grid", "5"], "--grid"),
        (["--phi1-range", "0.5,-0.5"], "--phi1-range"),
        (["--phi2-range", "nan,0.5"], "--phi2-range"),
        (["--axes", "phi1,theta"], "--axes"),
        (["--axes", "phi1,phi1"], "--axes"),
        (["--sample", "0"], "--sample"),
        (["--controller", "pid"], "--controller"),
        (["--success-band", "phi3=1"], "--success-band"),
        (["--set", "nosuch=1"], "--set"),
        (["--scheduler", "udp://host:1"], "--scheduler"),
    ],
)
def test_bad_input_exit_2_one_line_nothing_written(tmp_path, capsys, argv, option):
    out = tmp_path / "o"
    assert main(["roa", *FAST, *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and option in err
    assert not out.exists()


def test_unwritable_out(tmp_path, capsys):
    assert main(["roa", *FAST, "--out", str(tmp_path / "no" / "dir")]) == 2
    assert "--out" in capsys.readouterr().err
    (tmp_path / "file").write_text("x")
    assert main(["roa", *FAST, "--out", str(tmp_path / "file")]) == 2


def test_missing_dask_is_one_line_naming_the_extra(tmp_path, capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_dask(name, *a, **k):
        if name.split(".")[0] == "distributed":
            raise ImportError(name)
        return real_import(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_dask)
    assert main(["roa", *FAST, "--scheduler", "local", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "dipc[dask]" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_dbsmc_roa_ends_near_the_g2_sign_change():
    """Along phi1 >= 0 at phi2 = 0 the DB-SMC recovers up to just below where g2 changes sign
    (0.3317 rad) and not beyond it: the ROA edge sits within two grid steps of the zero."""
    res = roa_grid({"dbsmc": dipc.DBSMC()}, shape=(41, 1), ranges={"phi1": (0.0, 0.4), "phi2": (0.0, 0.0)})
    phi1 = res.values[0]
    ok = res.success[0, :, 0]
    zero = g2_zero_phi1(0.0, dipc.DIPCParams())
    edge = phi1[np.argmin(ok) - 1]
    assert not ok.all() and ok[: np.argmin(ok)].all()
    assert zero - 0.02 <= edge <= zero + 0.02


def test_sample_fraction_and_interval_and_kept_up():
    box = {"phi1": (-0.1, 0.1), "phi2": (-0.1, 0.1), "x0": (0, 0), "x0_dot": (0, 0)}
    box |= {"phi1_dot": (0, 0), "phi2_dot": (0, 0)}
    res = roa_sample([dipc.LQR()], n=40, ranges=box, seed=3, t_final=8.0)
    assert res.fraction[0] == 1.0
    lo, hi = res.interval(0)
    assert lo < 1.0 == hi
    # the same initial states, a horizon too short to settle: the band fails, kept-up does not
    short = roa_sample([dipc.LQR()], n=40, ranges=box, seed=3, t_final=0.3)
    assert short.fraction[0] < 0.5
    kept = roa_sample([dipc.LQR()], n=40, ranges=box, seed=3, t_final=0.3, success=Success("kept-up"))
    assert kept.fraction[0] == 1.0
    other_seed = roa_sample([dipc.LQR()], n=40, ranges=box, seed=4, t_final=0.3)
    assert not np.array_equal(other_seed.runset.x0, short.runset.x0)


def test_killed_roa_resumes_to_the_same_bytes(tmp_path):
    """A real SIGKILL in the middle of a sweep, then the same command: the files of an uninterrupted run."""
    import os
    import signal
    import subprocess
    import sys
    import time

    argv = ["roa", "--grid", "8x8", "--t-final", "4", "--no-progress", "--quiet", "--chunk-size", "4"]
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    assert main([*argv, "--out", str(ref)]) == 0
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    proc = subprocess.Popen([sys.executable, "-m", "dipc", *argv, "--out", str(cut)], env=env)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if len(list(cut.glob("chunks/chunk-*.npy"))) >= 3:
            break
        time.sleep(0.02)
    if proc.poll() is not None:
        pytest.skip("the sweep finished before it could be killed")
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = len(list(cut.glob("chunks/chunk-*.npy")))
    assert 3 <= done < 48 and not (cut / "roa.csv").exists()
    assert main([*argv, "--out", str(cut)]) == 0
    assert files(cut) == files(ref)


def test_set_goes_to_the_controllers_that_have_the_parameter():
    from dipc.cli import build_parser
    from dipc.cli.sweep_options import resolve_sweep

    args = build_parser().parse_args(["roa", "--controller", "all", "--set", "dbsmc:c2=7", "--set", "den_min=0.07"])
    spec = resolve_sweep(args)
    c = spec["controllers"]
    assert list(c) == ["dbsmc", "lqr", "smc"]
    assert c["dbsmc"].c2 == 7.0 and c["smc"].den_min == 0.07
    assert c["dbsmc"].model == c["lqr"].model == dipc.DIPCParams()
    assert spec["t_final"] == 20.0  # the sweeps' default horizon
    bad = build_parser().parse_args(["roa", "--controller", "lqr", "--set", "dbsmc:c2=7"])
    with pytest.raises(Exception, match="not selected"):
        resolve_sweep(bad)


def test_realism_flags_reach_every_run(tmp_path):
    out = tmp_path / "r"
    argv = ["roa", "--grid", "3x2", "--t-final", "1", "--controller", "lqr", "--no-progress", "--quiet"]
    assert main([*argv, "--tau-u", "0.02", "--noise-std", "0.001", "--seed", "3", "--out", str(out)]) == 0
    rows = list(csv.DictReader((out / "roa.csv").open()))
    from dipc.sim.batch import derive_seeds

    r = rows[4]
    x0 = np.zeros(6)
    x0[2], x0[4] = float(r["phi1"]), float(r["phi2"])
    one = dipc.simulate_batch(
        dipc.LQR(), x0, realism=dipc.Realism(tau_u=0.02, noise_std=0.001), seeds=[derive_seeds(3, 6)[4]], t_final=1.0
    )
    assert float(r["phi1_final"]) == pytest.approx(float(f"{one.x_final[0, 2]:.6g}"), rel=1e-6, abs=1e-12)
    assert float(r["x0_final"]) == pytest.approx(float(f"{one.x_final[0, 0]:.6g}"), rel=1e-6, abs=1e-12)
    ideal = tmp_path / "i"
    assert main([*argv, "--out", str(ideal)]) == 0
    assert (ideal / "roa.csv").read_text() != (out / "roa.csv").read_text()
