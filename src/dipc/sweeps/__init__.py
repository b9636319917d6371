"""Robustness studies at scale: regions of attraction, Monte Carlo, the scored benchmark.

Each study builds a :class:`RunSet` (every run's inputs, cheaply, before anything runs), runs it
in chunks (:func:`execute`: this process or Dask, resumable in an output directory) and reads the
results with a documented :class:`Success` criterion.  The CLI commands ``dipc roa``,
``dipc montecarlo`` and ``dipc benchmark`` are thin layers over these functions; see
``docs/robustness.md``.
"""

from __future__ import annotations

from .roa import DEFAULT_RANGES, RoaResult, g2_edges, roa_grid, roa_grid_runset, roa_sample, roa_sample_runset
from .runner import DEFAULT_CHUNK, SweepDir, chunk_bounds, execute
from .runset import RESULT_COLUMNS, RunSet, run_chunk
from .stats import wilson_interval
from .success import DEFAULT_SUCCESS_BAND, DEFAULT_SWEEP_T_FINAL, Success

__all__ = [
    "RunSet",
    "run_chunk",
    "RESULT_COLUMNS",
    "execute",
    "SweepDir",
    "chunk_bounds",
    "DEFAULT_CHUNK",
    "Success",
    "DEFAULT_SUCCESS_BAND",
    "DEFAULT_SWEEP_T_FINAL",
    "wilson_interval",
    "roa_grid",
    "roa_sample",
    "roa_grid_runset",
    "roa_sample_runset",
    "RoaResult",
    "DEFAULT_RANGES",
    "g2_edges",
]
