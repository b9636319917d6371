"""Compiled simulation engine (numba): the same kernels as the numpy path, without Python overhead.

All physics and dipc's control laws come from :mod:`dipc.kernels` (``register_jitable``); a user's
law comes from the user (:class:`dipc.Law`).  This package holds only compiled *drivers*, one job
per module:

* :mod:`~dipc.engine.cache` -- the compile cache, keyed by every source file the compiled code is
  built from, and the inlining option of the entry points;
* :mod:`~dipc.engine.law` and :mod:`~dipc.engine.specialise` -- the law the compiled modules call,
  and :func:`for_law`, which loads them once more for each law (its own compiled, cached instance);
* :mod:`~dipc.engine.noise` -- the in-kernel disturbance and its counter-based noise;
* :mod:`~dipc.engine.summaries` -- the on-the-fly metrics of ``docs/metrics.md``;
* :mod:`~dipc.engine.single` -- the zero-order-hold loop of one run (mirroring the numpy path of
  :func:`dipc.simulate` line for line);
* :mod:`~dipc.engine.lanes` -- the lock-step lanes of a summaries-only batch (SIMD across runs);
* :mod:`~dipc.engine.driver` -- the parallel batch of runs one by one;
* :mod:`~dipc.engine.cost` -- the loop behind the cost of one law evaluation (for ``dipc bench``);
* :mod:`~dipc.engine.calls` -- the Python entry points: :func:`simulate_one`, :func:`run_batch`
  (used by :mod:`dipc.sim.batch`), :func:`law_cost`.

The names of :mod:`.single`, :mod:`.lanes`, :mod:`.driver` and :mod:`.cost` re-exported here are
the canonical instance, compiled with no control; ``for_law(law, n).single.run_one`` is a law's.

Nothing here re-states an equation of the model or of a control law.  Every public name of the
modules is re-exported here (``from dipc import engine; engine.simulate_one(...)``).

Numerics
--------
No ``fastmath`` (results equal the numpy path to rounding: tested <= 1e-12, in practice bitwise).
``error_model="numpy"``: a division by zero gives inf/nan (the run then ends as ``diverged``)
where the Python path would raise; dipc's controllers validate their divisors, so this only
matters for hand-made packed vectors.
"""

from __future__ import annotations

from .cache import (
    CACHE_DIR,
    CACHED_SOURCES,
    INLINE_THRESHOLD,
    SOURCE_KEY,
    cache_info,
    cached_sources,
    check_cache_locations,
    compile_inlined,
    jit,
    source_key,
)
from .calls import controller_spec, engine_of, law_cost, realistic_runs, run_batch, simulate_one, supports
from .driver import batch_runs
from .lanes import LANES, batch_lanes, lanes_queue
from .noise import DIST_FIELDS, DIST_LEN, disturbance, disturbance_series, normal, splitmix64
from .single import failure_code, rk4, rk4_step, run_one
from .specialise import LANE_PARAMS_MAX, LawCompileError, LawEngine, for_law, for_law_failure
from .summaries import (
    FORCE_METRICS,
    METRIC0,
    NSUMMARY,
    SIGNAL_METRICS,
    SUMMARY_FIELDS,
    X_FINAL0,
    acc_init,
    acc_update,
    acc_write,
    metric_names,
    summary_of_run,
    u_update,
    write_summary,
)

__all__ = [
    "CACHE_DIR",
    "CACHED_SOURCES",
    "INLINE_THRESHOLD",
    "SOURCE_KEY",
    "cache_info",
    "cached_sources",
    "check_cache_locations",
    "compile_inlined",
    "jit",
    "source_key",
    "law_cost",
    "engine_of",
    "realistic_runs",
    "LANE_PARAMS_MAX",
    "LawCompileError",
    "LawEngine",
    "for_law",
    "for_law_failure",
    "batch_runs",
    "run_batch",
    "LANES",
    "batch_lanes",
    "lanes_queue",
    "DIST_FIELDS",
    "DIST_LEN",
    "disturbance",
    "disturbance_series",
    "normal",
    "splitmix64",
    "controller_spec",
    "failure_code",
    "rk4",
    "rk4_step",
    "run_one",
    "simulate_one",
    "supports",
    "FORCE_METRICS",
    "METRIC0",
    "NSUMMARY",
    "SIGNAL_METRICS",
    "SUMMARY_FIELDS",
    "X_FINAL0",
    "acc_init",
    "acc_update",
    "acc_write",
    "metric_names",
    "u_update",
    "write_summary",
    "summary_of_run",
]

check_cache_locations()
