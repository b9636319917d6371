"""A multilayer perceptron policy as a law: weights trained anywhere, run at compiled speed.

``u = u_scale clip(a_L, -1, 1)`` [N] with ``a_0 = y`` (what the controller sees, the Gym env's
observation), ``a_l = act(W_l a_{l-1} + b_l)`` on the hidden layers (``tanh`` or ``relu``) and a
linear output layer of width 1 (:func:`dipc.kernels.mlp_law`).  ``u_scale`` defaults to the Gym
env's ``max_force`` (32 N), so a policy's action in ``[-1, 1]`` is the env's force.

Weights come as arrays or from a ``.npz`` file with ``W0, b0, W1, b1, ...`` (``W_i`` of shape
``(n_out, n_in)``, the first ``n_in`` 6, the last ``n_out`` 1)::

    dipc simulate --controller mlp --set weights=policy.npz --phi1 0.1
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from .. import kernels
from .base import ControllerBase, ParamSpec, check_positive
from .law import Law
from .law_controller import central_gain

__all__ = ["MLP", "ACTIVATIONS", "DEFAULT_U_SCALE"]

#: The hidden layers' activations, by their code in the parameter vector.
ACTIVATIONS = ("tanh", "relu")
#: The force at output 1 [N]: the Gym env's default ``max_force``.
DEFAULT_U_SCALE = 32.0


@dataclass(frozen=True)
class MLP(ControllerBase):
    """A multilayer perceptron policy (see the module docstring)."""

    name: ClassVar[str] = "mlp"
    description: ClassVar[str] = "multilayer perceptron policy (weights from a .npz or arrays)"
    law: ClassVar[Law] = Law(kernels.mlp_law, name="mlp", description="multilayer perceptron policy")
    specs: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("weights", "", ".npz file of W0, b0, W1, b1, ... (W_i: n_out x n_in)", kind="text"),
        ParamSpec("activation", "", "hidden layers' activation: tanh or relu", kind="text"),
        ParamSpec("u_scale", "N", "force at output 1 (the Gym env's max_force)"),
    )

    layers: tuple = field(default=(), compare=False)
    activation: str = "tanh"
    u_scale: float = DEFAULT_U_SCALE
    weights: str | None = None

    def _validate(self) -> None:
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {', '.join(ACTIVATIONS)}, got {self.activation!r}")
        object.__setattr__(self, "u_scale", check_positive("u_scale", self.u_scale))
        layers = self.layers
        if not layers:
            if self.weights is None:
                raise ValueError("weights: the MLP needs its weights (weights=FILE.npz, or layers=)")
            layers = load_npz(self.weights)
        object.__setattr__(self, "layers", check_layers(layers))

    def _pack(self) -> np.ndarray:
        sizes = [6] + [W.shape[0] for W, _ in self.layers]
        head = [len(self.layers), float(ACTIVATIONS.index(self.activation)), self.u_scale, *sizes]
        body = [np.concatenate([W.reshape(-1), b]) for W, b in self.layers]
        return np.concatenate([np.array(head, dtype=np.float64), *body])

    @property
    def sizes(self) -> list[int]:
        """The widths of the layers, input (6) to output (1)."""
        return [6] + [W.shape[0] for W, _ in self.layers]

    def params_dict(self) -> dict[str, Any]:
        return {
            "weights": self.weights,
            "activation": self.activation,
            "u_scale": self.u_scale,
            "sizes": self.sizes,
            "model": self.model.to_dict(),
        }

    def gain_at_upright(self, h: float = 1e-6) -> np.ndarray:
        """``du/dx`` at the upright by central differences (where the output is not clipped)."""
        return central_gain(self, h)

    @classmethod
    def from_settings(cls, settings: dict[str, str], model=None) -> MLP:
        valid = {s.name for s in cls.specs}
        for key in settings:
            if key not in valid:
                raise ValueError(f"unknown parameter {key!r} for controller 'mlp'; valid: {', '.join(sorted(valid))}")
        kw: dict[str, Any] = {}
        if "weights" in settings:
            kw["weights"] = str(settings["weights"])
        if "activation" in settings:
            kw["activation"] = str(settings["activation"])
        if "u_scale" in settings:
            try:
                kw["u_scale"] = float(settings["u_scale"])
            except ValueError:
                raise ValueError(f"u_scale must be a number, got {settings['u_scale']!r}") from None
        if model is not None:
            kw["model"] = model
        return cls(**kw)


def load_npz(path: str | Path) -> tuple:
    """The layers ``((W0, b0), (W1, b1), ...)`` of a ``.npz`` file; ``ValueError`` naming ``weights``."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"weights: no file {path}")
    try:
        with np.load(p, allow_pickle=False) as data:
            arrays = {k: np.array(data[k], dtype=np.float64) for k in data.files}
    except Exception as exc:
        raise ValueError(f"weights: {path} is not a .npz of arrays: {exc}") from None
    layers = []
    i = 0
    while f"W{i}" in arrays:
        if f"b{i}" not in arrays:
            raise ValueError(f"weights: {path} has W{i} but no b{i}")
        layers.append((arrays[f"W{i}"], arrays[f"b{i}"]))
        i += 1
    if not layers:
        raise ValueError(f"weights: {path} holds no W0, b0 (found {', '.join(sorted(arrays)) or 'nothing'})")
    return tuple(layers)


def check_layers(layers) -> tuple:
    """The layers as read-only float64 arrays, checked: shapes chain from 6 inputs to 1 output, finite."""
    out = []
    n_in = 6
    for i, layer in enumerate(layers):
        try:
            W, b = (np.array(a, dtype=np.float64) for a in layer)
        except (TypeError, ValueError):
            raise ValueError(f"weights: layer {i} must be a pair (W, b) of arrays") from None
        if W.ndim != 2 or W.shape[1] != n_in or b.shape != (W.shape[0],):
            raise ValueError(f"weights: layer {i} has W {W.shape} and b {b.shape}; expected W ({'n'}, {n_in}), b (n,)")
        if not (np.all(np.isfinite(W)) and np.all(np.isfinite(b))):
            raise ValueError(f"weights: layer {i} is not finite")
        W.setflags(write=False)
        b.setflags(write=False)
        out.append((W, b))
        n_in = W.shape[0]
    if n_in != 1:
        raise ValueError(f"weights: the last layer has {n_in} outputs; the force needs 1")
    return tuple(out)
