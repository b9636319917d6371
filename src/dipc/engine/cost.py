"""The compiled loop behind the cost of one evaluation of a control law (``dipc bench``).

Compiled per law, as :mod:`.single` (:func:`dipc.engine.for_law`); :func:`dipc.engine.law_cost`
times it.
"""

from __future__ import annotations

from .cache import jit
from .law import LAW

__all__ = ["law_loop"]


@jit()
def law_loop(cp, states, reps):
    """The sum of ``reps`` evaluations of the law, cycling through the rows of ``states`` (m, 6)."""
    acc = 0.0
    m = states.shape[0]
    j = 0
    for _ in range(reps):
        acc += LAW(0.0, (states[j, 0], states[j, 1], states[j, 2], states[j, 3], states[j, 4], states[j, 5]), cp)
        j += 1
        if j == m:
            j = 0
    return acc
