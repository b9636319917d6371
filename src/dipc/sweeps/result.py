"""What every sweep's result shares (:class:`SweepResult`): typed columns, each controller's runs,
the success criterion under one name (``docs/run-results.md``).

A sweep's ``results`` is one float64 array ``(N, len(RESULT_COLUMNS))`` in the run set's order
(the rows a chunk returns, what the sweeps' files are written from, so those stay the same bytes);
:meth:`SweepResult.column` reads one column with its type (``code`` as ``int8``
:class:`dipc.tables.Status` codes, as in :class:`dipc.BatchResult`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..deprecation import renamed_attribute
from .runset import RESULT_COLUMNS

__all__ = ["SweepResult", "INT_COLUMNS"]

#: The integer columns of a result array and their dtypes (the others are float64).
INT_COLUMNS: dict[str, type] = {"code": np.int8}


class SweepResult:
    """Mixin of :class:`~dipc.sweeps.roa.RoaResult`, :class:`~dipc.sweeps.montecarlo.MonteCarloResult`
    and :class:`~dipc.sweeps.benchmark.BenchmarkResult` (each has ``runset``, ``results`` and
    ``success_criterion``)."""

    criterion = renamed_attribute("criterion", "success_criterion")

    def column(self, name: str) -> NDArray:
        """Column ``name`` of :data:`~dipc.sweeps.runset.RESULT_COLUMNS`, flat ``(N,)`` in the run
        set's order: ``code`` as ``int8``, the others float64 (NaN where a run has no value)."""
        if name not in RESULT_COLUMNS:
            raise ValueError(f"name: unknown column {name!r}; choose from {', '.join(RESULT_COLUMNS)}")
        a = self.results[:, RESULT_COLUMNS.index(name)]
        return a.astype(INT_COLUMNS[name]) if name in INT_COLUMNS else a.copy()

    def per_controller(self, i: int) -> slice:
        """The rows of controller ``i`` (the runs are controller by controller, the same count each)."""
        k = len(self.runset.names)
        if not 0 <= i < k:
            raise ValueError(f"i must be in [0, {k}), got {i!r}")
        m = len(self.runset) // k
        return slice(i * m, (i + 1) * m)
