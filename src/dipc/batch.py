"""Deprecated: simulate_batch moved to :mod:`dipc.sim.batch` (issue 26); this path works for one release."""

from .deprecation import warn_moved_module
from .sim.batch import (
    STATUS_NAMES,
    BatchResult,
    KernelDisturbance,
    PackedControllers,
    derive_seeds,
    simulate_batch,
    stack_controllers,
)

__all__ = [
    "simulate_batch",
    "BatchResult",
    "KernelDisturbance",
    "PackedControllers",
    "derive_seeds",
    "stack_controllers",
    "STATUS_NAMES",
]

warn_moved_module(__name__)
