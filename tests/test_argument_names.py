"""Issue 26: the library's errors name its own arguments (``criteria``, ``scheduler``, ``x0_spread``,
``ranges['phi1']``, ...), and the command line maps them to its flags (each command's table, through
:func:`dipc.cli.common.flag_error`), so that its messages stay word for word what they were."""

from __future__ import annotations

import builtins
import json

import pytest

import dipc
from dipc import config
from dipc.cli import main
from dipc.cli.common import FLAGS_OF_ARGUMENTS, flag_error
from dipc.controllers import MLP, make_controller
from dipc.sweeps import roa_grid_runset, roa_sample_runset
from dipc.sweeps.benchmark import benchmark
from dipc.sweeps.montecarlo import Uncertainty, montecarlo_runset
from dipc.sweeps.runner import SweepDir, check_scheduler

ROA = ["roa", "--grid", "3x3", "--t-final", "1", "--no-progress", "--quiet"]
MC = ["montecarlo", "--n", "4", "--t-final", "1", "--no-progress", "--quiet"]
BENCH = ["benchmark", "--quick", "--t-final", "3", "--no-progress", "--quiet", "--controller", "lqr"]


@pytest.fixture
def no_dask(monkeypatch):
    real = builtins.__import__

    def imp(name, *a, **k):
        if name.split(".")[0] == "distributed":
            raise ImportError(name)
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", imp)


@pytest.fixture
def law_without_default(tmp_path):
    path = tmp_path / "law.py"
    path.write_text(
        "import dipc\n\n\n@dipc.law(params=[dipc.Param('k', 'N', 'gain')])\ndef nod(t, y, p):\n    return p[0] * y[2]\n"
    )
    return f"{path}:nod"


def cli_error(argv, capsys) -> str:
    """The one line of a bad input (exit 2), without the ``dipc CMD: error: `` prefix."""
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in lines[0], lines
    return lines[0].split(": error: ", 1)[1]


# ---- the library names its arguments


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Uncertainty(mass=1.5), r"^mass must be in \[0, 1\), got 1.5$"),
        (lambda: Uncertainty(length=1.0), r"^length must be in \[0, 1\), got 1.0$"),
        (lambda: Uncertainty(inertia=-0.1), r"^inertia must be in \[0, 1\), got -0.1$"),
        (lambda: Uncertainty(x0_spread=-1.0), r"^x0_spread must be a non-negative number, got -1.0$"),
        (lambda: Uncertainty(friction=(-1.0, 2.0)), r"^friction must be 0 <= A <= B, got -1.0,2.0$"),
        (lambda: Uncertainty(lag=(0.1, 0.0)), r"^lag must be 0 <= A <= B, got 0.1,0.0$"),
        (lambda: Uncertainty(delay=(-1.0, 0.0)), r"^delay must be 0 <= A <= B, got -1.0,0.0$"),
        (lambda: Uncertainty(sensor_noise=(-1.0, 0.0)), r"^sensor_noise must be 0 <= A <= B, got -1.0,0.0$"),
        (
            lambda: montecarlo_runset([dipc.LQR()], n=0, uncertainty=Uncertainty()),
            r"^n must be a positive integer, got 0$",
        ),
        (
            lambda: roa_grid_runset([dipc.LQR()], ranges={"phi1": (0.1, 0.1)}, shape=(3, 3)),
            r"^ranges\['phi1'\] must be increasing \(A < B\), got 0.1,0.1$",
        ),
        (
            lambda: roa_grid_runset([dipc.LQR()], ranges={"phi2": (float("nan"), 0.5)}, shape=(3, 3)),
            r"^ranges\['phi2'\] must be finite, got nan,0.5$",
        ),
        (lambda: roa_sample_runset([dipc.LQR()], n=0), r"^n must be a positive integer, got 0$"),
        (
            lambda: benchmark([dipc.LQR()], quick=True, criteria=["nosuch"]),
            r"^criteria: unknown criterion 'nosuch'; choose from m_c, ",
        ),
        (lambda: check_scheduler("udp://x"), r"^scheduler must be 'local' or tcp://HOST:PORT, got 'udp://x'$"),
        (lambda: config.load_config("/no/such.toml"), r"^path: no such file '/no/such.toml'$"),
        (lambda: MLP(), r"^weights: the MLP needs its weights \(weights=FILE\.npz, or layers=\)$"),
    ],
)
def test_the_library_names_its_own_arguments(make, message):
    with pytest.raises(ValueError, match=message) as info:
        make()
    assert "--" not in str(info.value)


def test_missing_dask_names_the_scheduler_argument(no_dask):
    with pytest.raises(ValueError, match=r"^scheduler needs Dask: pip install 'dipc\[dask\]'$"):
        check_scheduler("local")


def test_a_sweep_directory_names_its_path_and_force(tmp_path):
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "notes.txt").write_text("x")
    with pytest.raises(
        ValueError, match=r"^path: '.*foreign' is not empty and holds no sweep; choose another or use force=True$"
    ):
        SweepDir(tmp_path / "foreign", {"a": 1}).check()
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "sweep.json").write_text(json.dumps({"a": 1}))
    with pytest.raises(ValueError, match=r"^path: '.*old' holds a sweep with other options \(a\); use force=True$"):
        SweepDir(tmp_path / "old", {"a": 2}).check()


def test_a_law_parameter_without_default_asks_for_a_value(law_without_default):
    with pytest.raises(ValueError, match=r"^controller 'nod': parameter k has no default; give it a value$"):
        make_controller(law_without_default)


# ---- the command line names its flags, word for word as before


@pytest.mark.parametrize(
    ("argv", "line"),
    [
        ([*MC, "--mass-uncertainty", "1.5"], "--mass-uncertainty must be in [0, 1), got 1.5"),
        ([*MC, "--length-uncertainty", "1"], "--length-uncertainty must be in [0, 1), got 1.0"),
        ([*MC, "--inertia-uncertainty", "-0.1"], "--inertia-uncertainty must be in [0, 1), got -0.1"),
        ([*MC, "--x0-spread", "-1"], "--x0-spread must be a non-negative number, got -1.0"),
        ([*MC, "--friction-range=-1,2"], "--friction-range must be 0 <= A <= B, got -1.0,2.0"),
        ([*MC, "--lag-range=-0.1,0"], "--lag-range must be 0 <= A <= B, got -0.1,0.0"),
        ([*MC, "--delay-range=-1,0"], "--delay-range must be 0 <= A <= B, got -1.0,0.0"),
        ([*MC, "--sensor-noise-range=-1,0"], "--sensor-noise-range must be 0 <= A <= B, got -1.0,0.0"),
        ([*ROA, "--phi1-range", "0.1,0.1"], "--phi1-range must be increasing (A < B), got 0.1,0.1"),
        (
            [*ROA, "--axes", "x0_dot,phi2_dot", "--phi2-dot-range", "1,1"],
            "--phi2-dot-range must be increasing (A < B), got 1.0,1.0",
        ),
        ([*ROA, "--scheduler", "udp://x"], "--scheduler must be 'local' or tcp://HOST:PORT, got 'udp://x'"),
        ([*MC, "--scheduler", "dask"], "--scheduler must be 'local' or tcp://HOST:PORT, got 'dask'"),
        ([*BENCH, "--scheduler", "tcp://"], "--scheduler must be 'local' or tcp://HOST:PORT, got 'tcp://'"),
        (["simulate", "--config", "/no/such.toml"], "--config: no such file '/no/such.toml'"),
        (
            ["simulate", "--controller", "mlp"],
            "--set weights: the MLP needs its weights (--set weights=FILE.npz, or layers=)",
        ),
        (
            [*ROA, "--controller", "mlp"],
            "--set: weights: the MLP needs its weights (--set weights=FILE.npz, or layers=)",
        ),
    ],
)
def test_the_command_line_names_the_flags(capsys, argv, line):
    assert cli_error(argv, capsys) == line


@pytest.mark.parametrize("argv", [[*ROA, "--scheduler", "local"], [*MC, "--scheduler", "local"]])
def test_missing_dask_names_the_flag(capsys, no_dask, argv):
    assert cli_error(argv, capsys) == "--scheduler needs Dask: pip install 'dipc[dask]'"


@pytest.mark.parametrize("command", [ROA, MC, BENCH])
def test_an_out_directory_names_out_and_force(tmp_path, capsys, command):
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "notes.txt").write_text("x")
    line = cli_error([*command, "--out", str(tmp_path / "foreign")], capsys)
    assert (
        line == f"--out: {str(tmp_path / 'foreign')!r} is not empty and holds no sweep; choose another or use --force"
    )
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "sweep.json").write_text(json.dumps({"command": command[0], "options": {}}))
    line = cli_error([*command, "--out", str(tmp_path / "old")], capsys)
    assert line.startswith(f"--out: {str(tmp_path / 'old')!r} holds a sweep with other options (") and line.endswith(
        "); use --force"
    )


def test_a_law_parameter_without_default_names_set(capsys, law_without_default):
    assert cli_error(["simulate", "--controller", law_without_default], capsys) == (
        f"--controller: {law_without_default} cannot be designed on this model: controller 'nod': parameter k "
        "has no default; give it with --set"
    )
    assert cli_error([*ROA, "--controller", law_without_default], capsys) == (
        "--set: controller 'nod': parameter k has no default; give it with --set"
    )


def test_flag_error_maps_a_leading_name_and_the_library_words():
    assert str(flag_error(ValueError("scheduler must be 'local'"))) == "--scheduler must be 'local'"
    assert str(flag_error(ValueError("n must be positive"), {"n": "--sample"})) == "--sample must be positive"
    assert str(flag_error(ValueError("name: x"), {"n": "--sample"})) == "name: x"  # a whole name only
    assert str(flag_error(ValueError("--out: 'd' ... (a); use force=True"))) == "--out: 'd' ... (a); use --force"
    assert str(flag_error(ValueError("first line\nsecond"))) == "first line"
    assert "scheduler" in FLAGS_OF_ARGUMENTS
