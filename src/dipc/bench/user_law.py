"""The rows ``compiled-user-law`` and ``compiled-batch-user-law`` of ``dipc bench``: the LQR law as a
user would write it (``examples/user_lqr.py``) against the built-in LQR in the same run
(``docs/performance.md``, "A user's law")."""

from __future__ import annotations

import statistics
import time

import numpy as np

from .model import DT, USER_LAW_BASELINE, BenchReport, BenchSettings, Log, Timing, median_time

__all__ = ["user_lqr", "time_user_law", "time_user_law_batch"]


def user_lqr():
    """The LQR law written as a user would write it: ``examples/user_lqr.py``'s ``lqr`` (its file in a
    source checkout), with its defaults (dipc's default LQR gains)."""
    from pathlib import Path

    from ..controllers import make_controller

    path = Path(__file__).resolve().parents[3] / "examples" / "user_lqr.py"
    if not path.is_file():
        raise FileNotFoundError(f"{path} (the user-law rows need the examples/ of a source checkout)")
    return make_controller(f"{path}:lqr")


def _user_law_pair(row: str, rep: BenchReport, log: Log):
    """``(the user's LQR, the built-in LQR)``, or ``None`` (the row skipped) outside a source checkout."""
    import dipc

    try:
        return user_lqr(), dipc.LQR()
    except FileNotFoundError as exc:
        log(f"{row} skipped: {exc}")
        rep.skipped[row] = "examples/user_lqr.py not found"
        return None


def time_user_law(loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """``examples/user_lqr.py``'s law against the built-in LQR in single compiled runs: the median of
    ``compiled_repeats`` runs of each, the user's first."""
    from .. import engine

    pair = _user_law_pair("compiled-user-law", rep, log)
    if pair is None:
        return
    user, builtin = pair

    def run(c):
        return engine.simulate_one(c, loop.x0, loop.plant, loop.n, DT, 1, loop.zeros, None, None)[0]

    t0 = time.perf_counter()
    ref = run(user)  # compile (or load from the cache) the user's law
    log(f"compiled-user-law: first call (compile or cache load) {time.perf_counter() - t0:.2f} s")
    run(builtin)
    t_user = median_time(lambda: run(user), s.compiled_repeats)
    t_builtin = median_time(lambda: run(builtin), s.compiled_repeats)
    dev = float(np.max(np.abs(ref - run(builtin))))
    rep.rows.append(Timing("compiled-user-law", t_user, s.compiled_repeats, dev))
    rep.extra.append(Timing(f"compiled ({USER_LAW_BASELINE})", t_builtin, s.compiled_repeats, 0.0, "not in --json"))


def time_user_law_batch(loop, s: BenchSettings, rep: BenchReport, log: Log) -> None:
    """The user's LQR law against the built-in LQR in the batch (lanes): ``repeats`` calls of each,
    alternating."""
    from ..sim.batch import simulate_batch

    pair = _user_law_pair("compiled-batch-user-law", rep, log)
    if pair is None:
        return
    user, builtin = pair
    args = {"t_final": loop.n * DT, "dt": DT, "n_runs": s.n_batch}
    out = {}
    for c in (user, builtin):
        simulate_batch(c, loop.x0, t_final=loop.n * DT, dt=DT, n_runs=2)  # compile / load
    t_user, t_builtin = [], []
    for i in range(s.repeats):
        tag = f"(N={s.n_batch}) {i + 1}/{s.repeats}"
        t_user.append(
            median_time(lambda: out.update(u=simulate_batch(user, loop.x0, **args)), 1, f"user law {tag}", log)
        )
        t_builtin.append(
            median_time(lambda: out.update(b=simulate_batch(builtin, loop.x0, **args)), 1, f"lqr {tag}", log)
        )
    dev = float(np.max(np.abs(out["u"].x_final - out["b"].x_final)))
    rep.rows.append(Timing("compiled-batch-user-law", statistics.median(t_user) / s.n_batch, s.repeats, dev))
    rep.extra.append(
        Timing(
            f"compiled-batch ({USER_LAW_BASELINE})",
            statistics.median(t_builtin) / s.n_batch,
            s.repeats,
            0.0,
            "not in --json",
        )
    )
