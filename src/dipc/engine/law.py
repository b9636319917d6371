"""The law an instance of the engine's compiled modules is built with.

:mod:`.single`, :mod:`.lanes`, :mod:`.driver` and :mod:`.cost` call ``LAW`` / ``LAW_T`` (the law's two
forms, :class:`dipc.Law`) and read ``PLEN`` (the entries of its parameter vector) and ``LANE_PARAMS``
(``(WS, o, j) -> `` a tuple of the ``PLEN`` rows ``WS[o:o + PLEN, j]``).  This module, the canonical
one, holds no control; :func:`dipc.engine.for_law` loads the compiled modules once more for every
other law, with a module of these four names made for it (numba resolves globals when it compiles,
so each instance compiles, and caches, the loops with its own law inlined).
"""

from __future__ import annotations

from numba.extending import register_jitable

from .. import kernels

__all__ = ["LAW", "LAW_T", "PLEN", "LANE_PARAMS"]

LAW = kernels.no_control
LAW_T = kernels.no_control_t
PLEN = 0


@register_jitable
def LANE_PARAMS(WS, o, j):
    """No parameters: the empty tuple."""
    return ()
