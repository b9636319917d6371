"""dipc: the double inverted pendulum on a cart.

A verified model (paper eq. 7-9), the DB-SMC of the paper with LQR and classical-SMC baselines,
one closed-loop simulator (numpy reference path and a numba-compiled engine) and the paper's
reproduction.  State order everywhere: ``(x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)`` in
``(m, m/s, rad, rad/s, rad, rad/s)``.

``import dipc`` imports numpy and numba (the kernels are numba ``register_jitable`` functions that
run as plain Python here) but compiles nothing; the compiled engine (:mod:`dipc.engine`) is
loaded at the first compiled run, and :mod:`dipc.batch` (``simulate_batch``, ``BatchResult``,
``KernelDisturbance``, ``PackedControllers``) at its first use; dipc's own modules import scipy
only where they need it (numba itself may import parts of it).
"""

from __future__ import annotations

__version__ = "0.1.0"

from .controllers import (
    CONTROLLERS,
    DBSMC,
    LQR,
    SMC,
    Law,
    LawController,
    NoControl,
    Param,
    law,
    lqr_design,
    make_controller,
)
from .model import (
    STATE_NAMES,
    STATE_UNITS,
    UPRIGHT,
    accelerations,
    affine_terms,
    coriolis_matrix,
    dynamics,
    energy,
    gravity_vector,
    input_matrix,
    linearize,
    mass_matrix,
)
from .params import DIPCParams
from .realism import Realism
from .simulate import SimResult, simulate, simulate_reference
from .tables import PAPER_X0, Status, paper_x0

__all__ = [
    "__version__",
    "DIPCParams",
    "Realism",
    "dynamics",
    "simulate",
    "simulate_reference",
    "SimResult",
    "mass_matrix",
    "coriolis_matrix",
    "gravity_vector",
    "input_matrix",
    "accelerations",
    "affine_terms",
    "energy",
    "linearize",
    "STATE_NAMES",
    "STATE_UNITS",
    "UPRIGHT",
    "CONTROLLERS",
    "DBSMC",
    "LQR",
    "SMC",
    "NoControl",
    "Law",
    "LawController",
    "Param",
    "law",
    "lqr_design",
    "make_controller",
    "simulate_batch",
    "BatchResult",
    "KernelDisturbance",
    "PackedControllers",
    "Status",
    "PAPER_X0",
    "paper_x0",
]

_LAZY = {
    "simulate_batch",
    "BatchResult",
    "KernelDisturbance",
    "PackedControllers",
}  # dipc.batch loads the compiled engine


def __getattr__(name: str):
    if name in _LAZY:
        from . import batch

        return getattr(batch, name)
    raise AttributeError(f"module 'dipc' has no attribute {name!r}")
