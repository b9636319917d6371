"""``dipc simulate`` with the realism flags, the [realism] TOML table and friction parameters."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dipc
from dipc.cli import main
from dipc.tables import PAPER_X0

BASE = ["simulate", "--controller", "lqr", "--phi1", str(PAPER_X0[2]), "--phi2", "0.1", "--t-final", "0.5"]


def run_cli(argv):
    try:
        return int(main(argv) or 0)
    except SystemExit as exc:
        return int(exc.code if exc.code is not None else 0)


@pytest.mark.parametrize(
    "extra,option",
    [
        (["--tau-u", "-0.01"], "--tau-u"),
        (["--tau-u", "nan"], "--tau-u"),
        (["--du-max", "0"], "--du-max"),
        (["--delay", "0.0015"], "--delay"),
        (["--delay", "1.0"], "--delay"),  # longer than the run
        (["--noise-std", "1e-3,2e-3"], "--noise-std"),
        (["--noise-std", "-1"], "--noise-std"),
        (["--quant-x0", "0"], "--quant-x0"),
        (["--quant-phi", "-1e-3"], "--quant-phi"),
        (["--velocity", "estimated"], "--velocity"),
        (["--velocity-cutoff", "30"], "--velocity-cutoff"),
        (["--velocity", "diff", "--velocity-cutoff", "0"], "--velocity-cutoff"),
        (["--seed", "-1"], "--seed"),
        (["--param", "b0=-1"], "--param"),
        (["--param", "cf2=nan"], "--param"),
    ],
)
def test_bad_realism_input_exit_2_one_line_nothing_written(tmp_path, capsys, extra, option):
    out = tmp_path / "run.json"
    assert run_cli([*BASE, *extra, "--output", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and option in err[0] and "Traceback" not in err[0], err
    assert not out.exists()


def test_realism_flags_run_and_record(tmp_path):
    out = tmp_path / "run.json"
    argv = [*BASE, "--tau-u", "0.005", "--delay", "0.002", "--noise-std", "1e-4", "--velocity", "diff"]
    assert run_cli([*argv, "--velocity-cutoff", "100", "--seed", "3", "--param", "b0=0.5", "--output", str(out)]) == 0
    doc = json.loads(out.read_text())
    meta = doc["metadata"]
    want = dipc.Realism(tau_u=0.005, delay=0.002, noise_std=1e-4, velocity="diff", velocity_cutoff=100.0)
    assert meta["integration"]["realism"] == want.to_dict() and meta["seed"] == 3
    assert meta["plant"]["b0"] == 0.5 and meta["controller"]["params"]["model"]["b0"] == 0.0  # friction-free design
    ref = dipc.simulate(
        dipc.LQR(), np.array(PAPER_X0), params=dipc.DIPCParams(b0=0.5), t_final=0.5, realism=want, seed=3
    )
    assert doc["phi1"] == ref.x[:, 2].tolist() and doc["measured_phi1"] == ref.y[:, 2].tolist()


def test_realism_toml_table(tmp_path, capsys):
    cfg = tmp_path / "run.toml"
    cfg.write_text("[realism]\ntau_u = 0.01\nnoise_std = [0, 0, 1e-4, 0, 1e-4, 0]\nquant_phi = 0.0015\n")
    out = tmp_path / "run.json"
    assert run_cli([*BASE, "--config", str(cfg), "--output", str(out)]) == 0
    r = json.loads(out.read_text())["metadata"]["integration"]["realism"]
    assert r["tau_u"] == 0.01 and r["noise_std"] == [0, 0, 1e-4, 0, 1e-4, 0] and r["quant_phi"] == 0.0015
    cfg.write_text("[realism]\ndelay = 0.0005\n")
    out2 = tmp_path / "bad.json"
    assert run_cli([*BASE, "--config", str(cfg), "--output", str(out2)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "delay" in err[0] and "run.toml" in err[0] and not out2.exists()
    cfg.write_text("[realism]\nlag = 0.1\n")
    assert run_cli([*BASE, "--config", str(cfg), "--output", str(out2)]) == 2
    assert "lag" in capsys.readouterr().err


def test_noise_without_seed_is_seed_0_as_documented(tmp_path):
    out, out0 = tmp_path / "run.json", tmp_path / "run0.json"
    argv = [*BASE, "--noise-std", "1e-4"]
    assert run_cli([*argv, "--output", str(out)]) == 0
    assert run_cli([*argv, "--seed", "0", "--output", str(out0)]) == 0
    doc, doc0 = json.loads(out.read_text()), json.loads(out0.read_text())
    assert doc["metadata"]["seed"] == 0 and doc["measured_phi1"] == doc0["measured_phi1"]
    assert doc["measured_phi1"] != doc["phi1"]  # the noise is there
