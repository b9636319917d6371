"""Deprecated: the per-run inputs of a batch moved to :mod:`dipc.sim.batch_inputs` (issue 26); this path works for one release."""

from .deprecation import warn_moved_module
from .sim.batch_inputs import (
    KernelDisturbance,
    PackedControllers,
    controllers_arrays,
    derive_seeds,
    disturbance_arrays,
    limits_array,
    per_run,
    plants_array,
    realisms_array,
    seeds_array,
    stack_controllers,
)

__all__ = [
    "KernelDisturbance",
    "PackedControllers",
    "derive_seeds",
    "stack_controllers",
    "per_run",
    "controllers_arrays",
    "plants_array",
    "realisms_array",
    "limits_array",
    "disturbance_arrays",
    "seeds_array",
]

warn_moved_module(__name__)
