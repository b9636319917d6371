"""Controllers: the paper's DB-SMC, the LQR baseline, a classical SMC, and no control.

``CONTROLLERS`` maps the CLI names to the classes; :func:`make_controller` builds one from
``--set NAME=VALUE`` strings.
"""

from __future__ import annotations

from ..params import DIPCParams
from .base import Controller, ControllerBase, NoControl, ParamSpec
from .dbsmc import DBSMC
from .lqr import LQR, LQRDesign, lqr_design
from .smc import SMC, ackermann_surface

__all__ = [
    "CONTROLLERS",
    "Controller",
    "ControllerBase",
    "NoControl",
    "ParamSpec",
    "DBSMC",
    "LQR",
    "LQRDesign",
    "lqr_design",
    "SMC",
    "ackermann_surface",
    "make_controller",
]

CONTROLLERS: dict[str, type[ControllerBase]] = {
    "dbsmc": DBSMC,
    "lqr": LQR,
    "smc": SMC,
    "none": NoControl,
}


def make_controller(
    name: str, settings: dict[str, str] | None = None, model: DIPCParams | None = None
) -> ControllerBase:
    """Controller ``name`` (one of ``CONTROLLERS``) with ``settings`` as ``--set`` strings."""
    if name not in CONTROLLERS:
        raise ValueError(f"unknown controller {name!r}; choose from {', '.join(CONTROLLERS)}")
    return CONTROLLERS[name].from_settings(settings or {}, model)
