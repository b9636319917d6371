"""dipc bench at tiny sizes: output structure only (no timing assertions)."""

from __future__ import annotations

import json
import re

import pytest

from dipc.cli import main

NAMES = [
    "python-control",
    "solve_ivp",
    "numpy",
    "compiled",
    "compiled-realistic",
    "compiled-batch",
    "compiled-user-law",
    "compiled-batch-user-law",
]
KEYS = {"method", "median_s_per_trajectory", "ns_per_step", "traj_steps_per_s"}


def test_bench_quick_json(tmp_path, capsys):
    pytest.importorskip("control")
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())
    rows, vector = rows[: len(NAMES)], rows[len(NAMES) :]
    assert [r["method"] for r in rows] == NAMES
    assert [(r["method"], r["num_envs"]) for r in vector] == [("vector-env", 64), ("vector-env-sync", 8)]
    assert all(
        set(r) == {"method", "num_envs", "steps", "env_steps_per_s"} and r["env_steps_per_s"] > 0 for r in vector
    )
    for r in rows:
        assert set(r) == KEYS
        assert r["median_s_per_trajectory"] > 0 and r["ns_per_step"] > 0 and r["traj_steps_per_s"] > 0
        assert abs(r["ns_per_step"] * 1e-9 * 200 - r["median_s_per_trajectory"]) <= 1e-12 * 200
    text = capsys.readouterr()
    for name in NAMES + ["dbsmc", "lqr", "smc", "share 1 kHz", "share 10 kHz"]:
        assert name in text.out
    assert "[bench]" in text.err  # progress on stderr
    assert re.search(
        r"\d\.\d{3}x the ideal compiled step by the fastest runs, the same records; "
        r"median of the \d+ alternating pairs \d\.\d{3}x; groups ",
        text.out,
    )
    assert re.search(r"with its measured states recorded too \(dipc\.simulate's default\): \d\.\d{3}x by", text.out)
    assert "tune lqr itae (5 scenarios)" in text.out and "2000 evaluations in " in text.out
    assert "target" not in text.out and not re.search(r"\bmet\b", text.out)  # measurements and ratios, no verdicts


def test_bench_sizes_and_skip(tmp_path):
    out = tmp_path / "b.json"
    assert (
        main(
            [
                "bench",
                "--t-final",
                "0.05",
                "--n-batch",
                "8",
                "--repeats",
                "1",
                "--slow-repeats",
                "1",
                "--law-calls",
                "1000",
                "--skip",
                "python-control",
                "--skip",
                "numpy",
                "--skip",
                "tune",
                "--skip",
                "vector-env",
                "--no-progress",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    assert [r["method"] for r in json.loads(out.read_text())] == [
        "solve_ivp",
        "compiled",
        "compiled-realistic",
        "compiled-batch",
        "compiled-user-law",
        "compiled-batch-user-law",
    ]


@pytest.mark.parametrize(
    "argv",
    [
        ["bench", "--json", "x.txt"],
        ["bench", "--n-batch", "0"],
        ["bench", "--t-final", "0.0015"],
        ["bench", "--skip", "nope"],
    ],
)
def test_bench_bad_input_exit_2(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len([line for line in err if "error" in line]) == 1
    assert not (tmp_path / "x.txt").exists()


def test_bench_prints_no_empty_speed_up_line(capsys):
    """With every slower row skipped, the compiled row has nothing to be compared with: no line."""
    argv = ["bench", "--t-final", "0.05", "--repeats", "1", "--law-calls", "1000", "--no-progress"]
    for m in ("python-control", "solve_ivp", "numpy", "compiled-batch", "roa", "tune", "vector-env"):
        argv += ["--skip", m]
    argv += ["--skip", "compiled-user-law", "--skip", "compiled-batch-user-law"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "compiled speed-up" not in out and "the ideal compiled step" in out
