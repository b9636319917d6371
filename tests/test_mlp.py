"""The MLP policy law (dipc.controllers.MLP): the forward pass, compiled = numpy, the .npz, the CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import dipc
from dipc.controllers import MLP, make_controller
from dipc.sim.batch import simulate_batch

X0 = np.array(dipc.PAPER_X0, dtype=float)


def _layers(sizes=(6, 16, 16, 1), seed=0, scale=0.3):
    rng = np.random.default_rng(seed)
    return tuple(
        (rng.normal(0, scale, (n_out, n_in)), rng.normal(0, 0.1, n_out)) for n_in, n_out in zip(sizes[:-1], sizes[1:])
    )


def _numpy_forward(layers, y, activation, u_scale):
    a = np.asarray(y, dtype=float)
    for i, (W, b) in enumerate(layers):
        a = W @ a + b
        if i < len(layers) - 1:
            a = np.tanh(a) if activation == "tanh" else np.maximum(a, 0.0)
    return u_scale * float(np.clip(a[0], -1.0, 1.0))


@pytest.mark.parametrize("activation", ["tanh", "relu"])
def test_the_law_is_the_forward_pass(activation):
    layers = _layers(seed=1)
    ctrl = MLP(layers=layers, activation=activation)
    rng = np.random.default_rng(2)
    for y in rng.normal(0, 0.5, (200, 6)):
        ref = _numpy_forward(layers, y, activation, 32.0)
        assert ctrl(0.0, y) == pytest.approx(ref, rel=1e-12, abs=1e-12)
    assert ctrl.packed().size > dipc.engine.LANE_PARAMS_MAX  # runs one by one in a batch


def test_compiled_equals_numpy_and_the_batch_equals_single_runs():
    ctrl = MLP(layers=_layers(seed=3, scale=0.05))
    a = dipc.simulate(ctrl, X0, t_final=0.5, backend="compiled")
    b = dipc.simulate(ctrl, X0, t_final=0.5, backend="numpy")
    assert a.x.tobytes() == b.x.tobytes()
    x0s = np.tile(X0, (3, 1))
    x0s[:, 2] = (0.0, 0.1, 0.2)
    res = simulate_batch([ctrl, dipc.LQR(), ctrl], x0s, t_final=0.5)
    for i, c in enumerate([ctrl, dipc.LQR(), ctrl]):
        one = dipc.simulate(c, x0s[i], t_final=0.5, backend="compiled")
        assert res.x_final[i].tobytes() == one.x[-1].tobytes()


def test_weights_from_a_npz_and_the_command_line(tmp_path):
    layers = _layers(seed=4, scale=0.05)
    path = tmp_path / "policy.npz"
    np.savez(path, **{f"{k}{i}": a for i, (W, b) in enumerate(layers) for k, a in (("W", W), ("b", b))})
    ctrl = make_controller("mlp", {"weights": str(path), "activation": "relu", "u_scale": "20"})
    ref = MLP(layers=layers, activation="relu", u_scale=20.0)
    np.testing.assert_array_equal(ctrl.packed(), ref.packed())
    out = tmp_path / "run.json"
    argv = ["simulate", "--controller", "mlp", "--set", f"weights={path}", "--t-final", "0.2", "--output", str(out)]
    r = subprocess.run([sys.executable, "-m", "dipc", *argv], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    run = json.loads(out.read_text())
    assert run["status"] in ("ok", "fell")
    toml = tmp_path / "c.toml"
    toml.write_text(f'[controller]\nname = "mlp"\nweights = "{path}"\n[simulation]\nt_final = 0.2\n')
    r = subprocess.run(
        [sys.executable, "-m", "dipc", "simulate", "--config", str(toml)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize(
    "settings, message",
    [
        ({}, "weights: the MLP needs its weights"),
        ({"weights": "nope.npz"}, "weights: no file nope.npz"),
        ({"activation": "sigmoid", "weights": "x"}, "activation must be one of tanh, relu"),
        ({"gain": "1"}, "unknown parameter 'gain'"),
    ],
)
def test_bad_settings(settings, message):
    with pytest.raises(ValueError, match=message):
        make_controller("mlp", settings)


def test_bad_layer_shapes(tmp_path):
    with pytest.raises(ValueError, match="layer 0 has W"):
        MLP(layers=((np.zeros((4, 5)), np.zeros(4)), (np.zeros((1, 4)), np.zeros(1))))
    with pytest.raises(ValueError, match="the last layer has 4 outputs"):
        MLP(layers=((np.zeros((4, 6)), np.zeros(4)),))
    path = tmp_path / "w.npz"
    np.savez(path, A=np.zeros(3))
    r = subprocess.run(
        [sys.executable, "-m", "dipc", "simulate", "--controller", "mlp", "--set", f"weights={path}"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "holds no W0, b0" in r.stderr and len(r.stderr.strip().splitlines()) == 1
