"""Deprecated: a batch's result moved to :mod:`dipc.sim.batch_result` (issue 26); this path works for one release."""

from .deprecation import warn_moved_module
from .sim.batch_result import BatchResult, collect, threads

__all__ = ["BatchResult", "collect", "threads"]

warn_moved_module(__name__)
