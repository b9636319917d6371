"""``dipc tune --scheduler tcp://HOST:PORT``: each population's runs in chunks on a Dask cluster (an
in-process ``LocalCluster`` on TCP here), the same history.csv and best.toml bytes as the local run,
resume across schedulers, and a bad or unreachable address is exit 2 with one line."""

from __future__ import annotations

import csv
import io
import math
from collections import Counter

import pytest

from dipc.cli import main, sweep_options

distributed = pytest.importorskip("distributed")

# 10 scenarios: every group, the `combined` one with hardware effects (Realism, friction)
FAST = ["--controller", "dbsmc", "--seed", "3", "--scenarios", "10", "--t-final", "1.5", "--no-progress", "--quiet"]
FILES = ("history.csv", "best.toml")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, protocol="tcp", dashboard_address=None
    ) as c:
        yield c


def _chunks_done(cluster) -> int:
    """How many ``run_chunk`` tasks the cluster's scheduler has finished."""
    prefix = cluster.scheduler.task_prefixes.get("run_chunk")
    return 0 if prefix is None else prefix.state_counts["memory"]


def _expected_chunks(history: bytes, scenarios: int, chunk: int) -> int:
    """One task per ``chunk`` runs of each generation's admitted candidates."""
    rows = list(csv.DictReader(io.StringIO(history.decode())))
    admitted = Counter(r["generation"] for r in rows if r["rejected"] == "0")
    return sum(math.ceil(n * scenarios / chunk) for n in admitted.values())


def _tune(where, monkeypatch, *extra):
    """Run dipc tune with --out run inside ``where`` (so best.toml's recorded command is the same)."""
    where.mkdir(exist_ok=True)
    monkeypatch.chdir(where)
    assert main(["tune", *FAST, "--out", "run", *extra]) == 0
    return {f: (where / "run" / f).read_bytes() for f in FILES}


def test_dask_gives_the_local_bytes_and_resumes(tmp_path, monkeypatch, cluster):
    scheduler = cluster.scheduler_address
    before = _chunks_done(cluster)
    local = _tune(tmp_path / "local", monkeypatch, "--budget", "25")
    assert _chunks_done(cluster) == before  # 'local' does not use the cluster
    # chunks of 7 runs: a candidate's 10 scenarios split over tasks and workers
    dask = _tune(tmp_path / "dask", monkeypatch, "--budget", "25", "--scheduler", scheduler, "--chunk-size", "7")
    assert _chunks_done(cluster) - before == _expected_chunks(dask["history.csv"], 10, 7)
    assert dask == local
    rows = local["history.csv"].decode().splitlines()
    assert len(rows) == 26 and len({r.split(",")[2] for r in rows[1:]}) > 5  # 25 evaluations, distinct costs
    # resume: a shorter run on Dask, continued locally, then on Dask with one chunk per candidate
    _tune(tmp_path / "resume", monkeypatch, "--budget", "9", "--scheduler", scheduler)
    _tune(tmp_path / "resume", monkeypatch, "--budget", "17")
    assert _tune(tmp_path / "resume", monkeypatch, "--budget", "25", "--scheduler", scheduler) == local


@pytest.mark.parametrize(
    ("address", "needle"),
    [
        ("tcp://127.0.0.1:1", "--scheduler: cannot reach the Dask scheduler tcp://127.0.0.1:1"),
        ("tcp://", "--scheduler must be"),
        ("udp://127.0.0.1:8786", "--scheduler must be"),
        ("dask", "--scheduler must be"),
    ],
)
def test_bad_scheduler_address(tmp_path, monkeypatch, capsys, address, needle):
    monkeypatch.setattr(sweep_options, "CONNECT_TIMEOUT_S", 1.0)
    out = tmp_path / "run"
    assert main(["tune", *FAST, "--budget", "5", "--out", str(out), "--scheduler", address]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err
    assert not out.exists()


def test_chunk_size_needs_a_dask_scheduler(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["tune", *FAST, "--budget", "5", "--out", str(out), "--chunk-size", "7"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--chunk-size" in err and not out.exists()
