"""Deprecated: the numpy loop moved to :mod:`dipc.sim.loop` (issue 26); this path works for one release."""

from .deprecation import warn_moved_module
from .sim.loop import RealismLoop, advance, applied_force, rk4_step, simulate_numpy

__all__ = ["rk4_step", "simulate_numpy", "RealismLoop", "applied_force", "advance"]

warn_moved_module(__name__)
