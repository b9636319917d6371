"""Deprecated: the run arguments' checks moved to :mod:`dipc.sim.arguments` (issue 26); this path works for one release."""

from .deprecation import warn_moved_module
from .sim.arguments import (
    BACKENDS,
    MAX_STEPS,
    MAX_STORED_FLOATS,
    Note,
    check_backend,
    check_count,
    check_horizon,
    check_limit,
    check_number,
    check_seed,
    check_storage,
    recorded_samples,
)

__all__ = [
    "Note",
    "MAX_STORED_FLOATS",
    "MAX_STEPS",
    "check_number",
    "check_horizon",
    "check_count",
    "check_limit",
    "check_seed",
    "check_storage",
    "recorded_samples",
    "BACKENDS",
    "check_backend",
]

warn_moved_module(__name__)
