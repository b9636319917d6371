"""Controllers: the paper's DB-SMC, the LQR baseline, a classical SMC, and no control.

``CONTROLLERS`` maps the CLI names to the classes; :func:`make_controller` builds one from a name
(dipc's own, an entry point, ``module:attr`` or ``file.py:attr``: :mod:`.registry`) and
``--set NAME=VALUE`` strings.  :class:`Law` is the one law interface (:mod:`.law`).
"""

from __future__ import annotations

from .base import Controller, ControllerBase, NoControl, ParamSpec
from .dbsmc import DBSMC
from .energy import EnergySwingUp
from .law import Law, Param, law
from .law_controller import LawController
from .lqr import LQR, LQRDesign, lqr_design
from .mlp import MLP
from .registry import CONTROLLERS, PythonController, describe_controller, entry_point_names, make_controller, resolve
from .smc import SMC, ackermann_surface
from .swingup import SwingUp

__all__ = [
    "CONTROLLERS",
    "Controller",
    "ControllerBase",
    "NoControl",
    "ParamSpec",
    "Law",
    "LawController",
    "Param",
    "law",
    "DBSMC",
    "LQR",
    "MLP",
    "SwingUp",
    "EnergySwingUp",
    "LQRDesign",
    "lqr_design",
    "SMC",
    "ackermann_surface",
    "make_controller",
    "resolve",
    "describe_controller",
    "entry_point_names",
    "PythonController",
]
