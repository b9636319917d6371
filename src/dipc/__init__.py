"""dipc: the double inverted pendulum on a cart.

A verified model (paper eq. 7-9), the DB-SMC of the paper with LQR and classical-SMC baselines,
one closed-loop simulator (numpy reference path and a numba-compiled engine) and the paper's
reproduction.  State order everywhere: ``(x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)`` in
``(m, m/s, rad, rad/s, rad, rad/s)``.

``import dipc`` imports numpy and numba (the kernels are numba ``register_jitable`` functions that
run as plain Python here) but compiles nothing; the compiled engine (:mod:`dipc.engine`) is
loaded at the first compiled run, and :mod:`dipc.sim.batch` (``simulate_batch``, ``BatchResult``) at
its first use; dipc's own modules import scipy only where they need it (numba itself may import
parts of it).

The top level holds what a user reaches for first: the plant's parameters and its equations of
motion (``dipc.dynamics``, ``x_dot = F(x, u)``), the controllers, the runs and their results.  The rest lives in its module: the model's matrices and linearization in
:mod:`dipc.model` (``dipc.model.mass_matrix``, ``dipc.model.linearize``, ...), the controller
registry and ``lqr_design`` in :mod:`dipc.controllers`, ``KernelDisturbance`` and
``PackedControllers`` in :mod:`dipc.sim`.  Their old top-level names work for one release with
a :class:`DeprecationWarning`.
"""

from __future__ import annotations

__version__ = "0.1.0"

from .controllers import (
    DBSMC,
    LQR,
    SMC,
    Law,
    LawController,
    NoControl,
    Param,
    law,
    make_controller,
)
from .deprecation import keep_over_module, moved_attribute
from .model import dynamics
from .params import DIPCParams
from .realism import Realism
from .sim import SimResult, simulate, simulate_reference
from .tables import PAPER_X0, STATE_NAMES, Status, paper_x0

__all__ = [
    "__version__",
    "DIPCParams",
    "dynamics",
    "Realism",
    "simulate",
    "simulate_reference",
    "SimResult",
    "simulate_batch",
    "BatchResult",
    "DBSMC",
    "LQR",
    "SMC",
    "NoControl",
    "Law",
    "LawController",
    "Param",
    "law",
    "make_controller",
    "Status",
    "STATE_NAMES",
    "PAPER_X0",
    "paper_x0",
]

_LAZY = {"simulate_batch", "BatchResult"}  # dipc.sim.batch loads the compiled engine

# Names that left the top level (issue 26); they work for one release with a DeprecationWarning.
_MOVED = {
    **dict.fromkeys(
        (
            "STATE_UNITS",
            "UPRIGHT",
            "accelerations",
            "affine_terms",
            "coriolis_matrix",
            "energy",
            "gravity_vector",
            "input_matrix",
            "linearize",
            "mass_matrix",
        ),
        "dipc.model",
    ),
    "CONTROLLERS": "dipc.controllers",
    "lqr_design": "dipc.controllers",
    "KernelDisturbance": "dipc.sim",
    "PackedControllers": "dipc.sim",
}

# dipc.simulate is the function; the deprecated module of the same name (now dipc.sim) stays
# importable (``from dipc.simulate import SimResult``) without replacing it
keep_over_module(__name__, "simulate")


def __getattr__(name: str):
    if name in _LAZY:
        from .sim import batch

        return getattr(batch, name)
    return moved_attribute("dipc", _MOVED, name)
