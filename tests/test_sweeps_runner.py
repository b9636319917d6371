"""The sweep runner: chunks, resume after an interruption, Dask equality, the output directory."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dipc
from dipc.sweeps import RESULT_COLUMNS, SweepDir, execute, roa_grid_runset, run_chunk, wilson_interval
from dipc.sweeps import runner as runner_mod


def small_runset(**kw):
    rs, _ = roa_grid_runset(
        {"dbsmc": dipc.DBSMC(), "lqr": dipc.LQR()}, shape=(5, 4), t_final=kw.pop("t_final", 1.0), **kw
    )
    return rs


def test_chunks_equal_one_batch_bit_for_bit():
    rs = small_runset()
    whole = run_chunk(rs, 0, len(rs))
    parts = execute(rs, chunk_size=7, progress=False)
    assert parts.shape == (40, len(RESULT_COLUMNS))
    np.testing.assert_array_equal(np.isnan(whole), np.isnan(parts))
    assert np.array_equal(np.nan_to_num(whole, nan=-7.0), np.nan_to_num(parts, nan=-7.0))
    # run 0 is the dbsmc run from (phi1, phi2) = (-0.5, -0.5): as one batch call
    one = dipc.simulate_batch(dipc.DBSMC(), rs.x0[:1], t_final=1.0)
    assert one.x_final[0].tolist() == parts[0, 2:8].tolist()


def test_resume_reads_chunks_and_runs_only_the_missing(tmp_path, monkeypatch):
    rs = small_runset()
    d = SweepDir(tmp_path / "out", {"a": 1})
    d.open()
    calls = []
    real = runner_mod.run_chunk

    def flaky(rs_, lo, hi):
        calls.append(lo)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(rs_, lo, hi)

    monkeypatch.setattr(runner_mod, "run_chunk", flaky)
    with pytest.raises(KeyboardInterrupt):
        execute(rs, out_dir=d, chunk_size=8, progress=False)
    assert sorted(p.name for p in d.chunk_dir.iterdir()) == ["chunk-00000.npy", "chunk-00001.npy"]
    (d.chunk_dir / ".chunk-00002.npy.abc.tmp").write_bytes(b"partial")  # as a kill mid-write leaves
    monkeypatch.setattr(runner_mod, "run_chunk", real)
    calls.clear()
    d2 = SweepDir(tmp_path / "out", {"a": 1})
    d2.open()
    assert d2.resuming
    assert not list(d2.chunk_dir.glob(".*.tmp"))
    resumed = execute(rs, out_dir=d2, chunk_size=8, progress=False)
    fresh = execute(rs, chunk_size=8, progress=False)
    assert np.array_equal(np.nan_to_num(resumed, nan=-7.0), np.nan_to_num(fresh, nan=-7.0))


def test_other_options_refused_unless_force(tmp_path):
    d = SweepDir(tmp_path / "out", {"command": "roa", "options": {"grid": "5x5", "t_final": 1.0}})
    d.open()
    (tmp_path / "out" / "roa.csv").write_text("x")
    other = SweepDir(tmp_path / "out", {"command": "roa", "options": {"grid": "5x6", "t_final": 1.0}})
    with pytest.raises(ValueError, match=r"^path: .*other options \(grid\); use force=True$"):
        other.check()
    forced = SweepDir(tmp_path / "out", {"command": "roa", "options": {"grid": "5x6", "t_final": 1.0}}, force=True)
    forced.open(["roa.csv"])
    assert not (tmp_path / "out" / "roa.csv").exists()
    assert json.loads((tmp_path / "out" / "sweep.json").read_text())["options"]["grid"] == "5x6"


def test_foreign_directory_and_missing_parent(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(ValueError, match="holds no sweep"):
        SweepDir(tmp_path / "mine", {"a": 1}).check()
    with pytest.raises(ValueError, match="does not exist"):
        SweepDir(tmp_path / "no" / "such", {"a": 1}).check()


def test_dask_local_cluster_gives_the_same_numbers():
    distributed = pytest.importorskip("distributed")
    rs = small_runset()
    local = execute(rs, chunk_size=9, progress=False)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as c:
        with distributed.Client(c) as client:
            on_dask = execute(rs, chunk_size=9, scheduler=client, progress=False)
    assert np.array_equal(np.nan_to_num(local, nan=-7.0), np.nan_to_num(on_dask, nan=-7.0))


def test_scheduler_names_and_missing_dask(monkeypatch):
    with pytest.raises(ValueError, match="^scheduler must be"):
        runner_mod.check_scheduler("udp://x")
    import builtins

    real_import = builtins.__import__

    def no_dask(name, *a, **k):
        if name == "distributed" or name.startswith("distributed."):
            raise ImportError("no distributed")
        return real_import(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_dask)
    with pytest.raises(ValueError, match=r"dipc\[dask\]"):
        runner_mod.check_scheduler("local")


@pytest.mark.parametrize(
    ("k", "n", "lo", "hi"),
    [(0, 10, 0.0, 0.27753), (10, 10, 0.72247, 1.0), (5, 10, 0.23659, 0.76341), (50, 100, 0.40383, 0.59617)],
)
def test_wilson_interval_known_values(k, n, lo, hi):
    # the closed form evaluated by hand (z = 1.95996): k = 0 gives z^2 / (n + z^2) as the upper end
    a, b = wilson_interval(k, n)
    assert a == pytest.approx(lo, abs=1e-5) and b == pytest.approx(hi, abs=1e-5)


def test_wilson_interval_rejects_bad_counts():
    with pytest.raises(ValueError):
        wilson_interval(3, 0)
    with pytest.raises(ValueError):
        wilson_interval(4, 3)


@pytest.mark.parametrize(
    "command",
    [
        ["roa", "--grid", "3x3", "--t-final", "0.1"],
        ["montecarlo", "--n", "4", "--t-final", "0.1"],
        ["benchmark", "--quick", "--criteria", "saturation", "--t-final", "0.1"],
    ],
    ids=lambda c: c[0],
)
def test_unreachable_scheduler_is_exit_2_and_writes_nothing(tmp_path, monkeypatch, capsys, command):
    """An address nobody listens on: one line naming --scheduler, exit 2, no --out directory."""
    from dipc.cli import main, sweep_options

    monkeypatch.setattr(sweep_options, "CONNECT_TIMEOUT_S", 1.0)
    out = tmp_path / "sweep"
    assert main([*command, "--controller", "lqr", "--out", str(out), "--scheduler", "tcp://127.0.0.1:1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--scheduler: cannot reach the Dask scheduler" in err and "Traceback" not in err
    assert not out.exists()
