"""Deprecated: a batch's numpy runs moved to :mod:`dipc.sim.batch_numpy` (issue 26); this path works for one release."""

from .deprecation import warn_moved_module
from .sim.batch_numpy import MIN_RUNS_PER_PROCESS, numpy_runs

__all__ = ["numpy_runs", "MIN_RUNS_PER_PROCESS"]

warn_moved_module(__name__)
