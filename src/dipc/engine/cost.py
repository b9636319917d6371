"""The cost of one compiled evaluation of a control law (for ``dipc bench``)."""

from __future__ import annotations

import time

import numpy as np

from .. import kernels
from .cache import compile_inlined, jit
from .single import controller_spec

__all__ = ["law_cost"]


@jit()
def _law_loop(kind, cp, states, reps):
    acc = 0.0
    m = states.shape[0]
    j = 0
    for _ in range(reps):
        acc += kernels.control_law(
            kind, cp, (states[j, 0], states[j, 1], states[j, 2], states[j, 3], states[j, 4], states[j, 5])
        )
        j += 1
        if j == m:
            j = 0
    return acc


def law_cost(controller, states, reps: int = 1_000_000) -> float:
    """Seconds per compiled evaluation of ``controller``'s law (one timed loop of ``reps`` calls
    cycling through ``states``, shape (m, 6); includes ~1 ns of loop overhead)."""
    kind, cp = controller_spec(controller)
    states = np.ascontiguousarray(states, dtype=np.float64)
    compile_inlined(_law_loop, (kind, cp, states, 10))
    _law_loop(kind, cp, states, 10)
    t0 = time.perf_counter()
    _law_loop(kind, cp, states, int(reps))
    return (time.perf_counter() - t0) / int(reps)
