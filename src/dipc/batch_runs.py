"""Deprecated: step 1 of a batch moved to :mod:`dipc.sim.batch_runs` (issue 26); this path works for one release."""

from .deprecation import warn_moved_module
from .sim.batch_runs import BatchRuns, check_bands, common_n, gather_runs

__all__ = ["BatchRuns", "gather_runs", "common_n", "check_bands"]

warn_moved_module(__name__)
