"""The benchmark behind ``dipc bench``: the same closed loop timed five ways, each controller's cost
per evaluation, and the study rows (a region-of-attraction grid, a few generations of a tuning run).
The command parses its options, calls :func:`run_bench` and prints the
:class:`BenchReport`; every loop and every timing lives in this package:

* :mod:`.model`: the settings, the rows and the report (data only);
* :mod:`.loops`: the closed loop timed by python-control, solve_ivp, numpy, compiled (ideal and
  realistic) and the batch, the long run, the controllers' costs (what each method is: there);
* :mod:`.studies`: the ``roa`` and ``tune`` rows;
* :mod:`.vector_env`: the ``vector-env`` row (the Gymnasium vector env against ``SyncVectorEnv``).
"""

from __future__ import annotations

from .loops import TIMERS, Loop, law_costs, realistic, time_long_run
from .model import (
    DT,
    LANES_ONE,
    LONG_RUN_PIECES,
    LONG_RUN_T,
    METHODS,
    REALISTIC_FRICTION,
    REALISTIC_ROW,
    REALISTIC_TARGET,
    SKIP_NAMES,
    STUDIES,
    VECTOR_ENV_ROW,
    BenchReport,
    BenchSettings,
    LawCost,
    Log,
    LongRun,
    Paired,
    Timing,
    TuneTiming,
    median_time,
    paired_times,
    steps_of,
)
from .studies import TUNE_BUDGET, TUNE_TARGET_S, time_roa, time_tune
from .vector_env import VectorEnvTiming, time_vector_env

__all__ = [
    "METHODS",
    "STUDIES",
    "SKIP_NAMES",
    "DT",
    "LANES_ONE",
    "BenchSettings",
    "Timing",
    "LawCost",
    "BenchReport",
    "TuneTiming",
    "run_bench",
    "median_time",
    "steps_of",
    "realistic",
    "law_costs",
    "REALISTIC_FRICTION",
    "REALISTIC_ROW",
    "REALISTIC_TARGET",
    "Paired",
    "paired_times",
    "LONG_RUN_T",
    "LONG_RUN_PIECES",
    "LongRun",
    "time_long_run",
    "TUNE_BUDGET",
    "TUNE_TARGET_S",
    "VECTOR_ENV_ROW",
    "VectorEnvTiming",
    "time_vector_env",
]

_STUDY_TIMERS = {"roa": time_roa, "tune": time_tune}


def run_bench(settings: BenchSettings, log: Log | None = None) -> BenchReport:
    """Time every method of :data:`METHODS` not in ``settings.skip``, the controllers' costs, then
    the study rows (:data:`STUDIES`) and the vector-env row not skipped.

    ``log(message)`` receives progress messages.  Raises ValueError (naming the setting) on bad
    settings, before any work.
    """
    log = log or (lambda _msg: None)
    settings.check()
    n = settings.n_steps
    log("importing and compiling (from the cache when it exists)")
    import numba

    from .. import engine
    from ..sim.batch import simulate_batch

    loop = Loop(n)
    simulate_batch(loop.ctrl, loop.x0, t_final=n * DT, dt=DT, n_runs=2)  # warm-up of the batch path
    rep = BenchReport(settings, n, lanes=engine.LANES, numba_version=numba.__version__, threads=numba.get_num_threads())
    for method in METHODS:
        if method not in settings.skip:
            TIMERS[method](loop, settings, rep, log)
    if "compiled" not in settings.skip:
        rep.long_run = time_long_run(200.0 if settings.quick else LONG_RUN_T, LONG_RUN_PIECES, log)
    log("controller cost per evaluation")
    rep.laws = law_costs(loop, settings.law_calls)
    for study in STUDIES:
        if study not in settings.skip:
            _STUDY_TIMERS[study](settings, rep, log)
    if VECTOR_ENV_ROW not in settings.skip:
        time_vector_env(settings, rep, log)
    return rep
