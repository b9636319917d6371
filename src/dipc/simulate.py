"""Deprecated: the module ``dipc.simulate`` moved into :mod:`dipc.sim` (issue 26); this path works
for one release.  ``dipc.simulate``, the function, stays where it is."""

from .deprecation import warn_moved_module
from .sim.arguments import sample_disturbance
from .sim.loop import RealismLoop, rk4_step, simulate_numpy
from .sim.reference import simulate_reference
from .sim.result import SimResult, controller_info
from .sim.single import simulate
from .tables import FALL_ANGLE, Status

__all__ = [
    "SimResult",
    "simulate",
    "simulate_numpy",
    "simulate_reference",
    "STATUS_OK",
    "STATUS_FELL",
    "STATUS_DIVERGED",
    "FALL_ANGLE",
    "controller_info",
    "sample_disturbance",
    "rk4_step",
    "RealismLoop",
]

STATUS_OK = Status.OK.label
STATUS_FELL = Status.FELL.label
STATUS_DIVERGED = Status.DIVERGED.label

warn_moved_module(__name__)
