"""The energy-based swing-up (issue 24): its law on both paths, the power balance of the pumping,
the catch, the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dipc
from dipc import kernels
from dipc.cli import main
from dipc.controllers import EnergySwingUp
from dipc.tasks import HANGING_X0


def test_compiled_equals_numpy():
    c = EnergySwingUp()
    kw = {"t_final": 3.0, "u_max": 30.0, "task": "swingup"}
    a = dipc.simulate(c, HANGING_X0, backend="compiled", **kw)
    b = dipc.simulate(c, HANGING_X0, backend="numpy", **kw)
    assert a.settings["backend"] == "compiled"
    assert a.x.tobytes() == b.x.tobytes() and a.u.tobytes() == b.u.tobytes()


def test_pumping_raises_the_energy_towards_the_upright():
    """Without centring, ``dE/dt = u x0_dot >= 0`` while pumping (a force with the sign of the cart's
    velocity): the total energy of the plant never falls by more than the zero-order hold's slip."""
    c = EnergySwingUp(k_x=0.0, k_v=0.0, k_e=0.2, u_pump=5.0)
    r = dipc.simulate(c, HANGING_X0, t_final=2.0, task="swingup", backend="numpy")
    P = c.model.as_array()
    E = np.array([kernels.energy(tuple(x), P) for x in r.x])
    assert E[-1] > E[0] + 1.0  # it pumps
    below = E[:-1] < c.upright_energy
    assert np.min(np.diff(E)[below]) > -1e-4


def test_inside_the_level_set_it_is_the_lqr():
    c = EnergySwingUp()
    x = np.array([0.01, 0.0, 0.01, 0.0, -0.01, 0.0])
    assert c(0.0, x) == pytest.approx(dipc.LQR()(0.0, x), rel=1e-12)
    with pytest.raises(ValueError, match="u_pump"):
        EnergySwingUp(u_pump=-1.0)


def test_cli_runs_it(tmp_path):
    out = tmp_path / "e.json"
    args = ["simulate", "--controller", "energy", "--set", "u_pump=12", "--task", "swingup", "--phi1", "3.14159",
            "--phi2", "3.14159", "--u-max", "30", "--t-final", "1", "--output", str(out), "--quiet"]  # fmt: skip
    assert main(args) == 0
    meta = json.loads(out.read_text())["metadata"]
    assert meta["controller"]["name"] == "energy" and meta["controller"]["params"]["u_pump"] == 12.0
