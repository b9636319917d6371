"""examples/train_ppo.py's export: the observation normalisation folded into the MLP law's first layer."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from dipc.controllers import MLP

pytest.importorskip("gymnasium")

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "train_ppo.py"


def _example():
    spec = importlib.util.spec_from_file_location("train_ppo_example", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_folded_law_on_raw_observations_is_the_network_on_normalised_ones(tmp_path):
    """An independent forward pass (numpy, on the normalised observation) against dipc's compiled MLP
    law with the normalisation folded in, on the raw observation."""
    rng = np.random.default_rng(5)
    sizes = [6, 16, 16, 1]
    arrays = {}
    for i in range(3):
        arrays[f"W{i}"] = rng.normal(size=(sizes[i + 1], sizes[i])) * 0.5
        arrays[f"b{i}"] = rng.normal(size=sizes[i + 1]) * 0.1
    mean, std = rng.normal(size=6) * 0.1, rng.uniform(0.05, 3.0, size=6)
    folded = _example().fold_normalization(arrays, mean, std)
    assert folded["W1"] is arrays["W1"]  # only the first layer changes
    path = tmp_path / "policy.npz"
    np.savez(path, **folded)
    law = MLP(weights=str(path), activation="tanh", u_scale=32.0)
    for obs in rng.uniform(-0.5, 0.5, size=(50, 6)):
        a = (obs - mean) / std
        for i in range(2):
            a = np.tanh(arrays[f"W{i}"] @ a + arrays[f"b{i}"])
        ref = 32.0 * np.clip((arrays["W2"] @ a + arrays["b2"])[0], -1.0, 1.0)
        assert law(0.0, obs) == pytest.approx(ref, rel=1e-12, abs=1e-12)
