"""Deprecated: the result of one run moved to :mod:`dipc.sim.result` (issue 26); this path works for one release."""

from .deprecation import warn_moved_module
from .sim.result import SimResult, controller_info

__all__ = ["SimResult", "controller_info"]

warn_moved_module(__name__)
