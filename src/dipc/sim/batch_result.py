"""What :func:`dipc.simulate_batch` returns: :class:`BatchResult`, and the summary rows of the
engine collected into one (:func:`collect`, step 4 of a batch)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import engine
from ..deprecation import renamed_attribute
from ..tables import STATE_NAMES, STATUS_NAMES, Status
from .batch_runs import BatchRuns

__all__ = ["BatchResult", "collect", "threads"]


@dataclass(frozen=True)
class BatchResult:
    """Outcome of :func:`dipc.simulate_batch` (``N`` runs).

    Per run, what :class:`dipc.SimResult` holds of one run, as arrays, under the same names; the
    conventions both follow (a failure as data, NaN where a run has no value, the ``settings``
    keys, the record of controller and plant) are in ``docs/run-results.md``.

    Attributes
    ----------
    code : ndarray of int8, (N,)
        The :class:`dipc.tables.Status` of each run: 0 ok, 1 a pendulum fell beyond pi/2, 2 the
        cart left the track, 3 diverged.  ``status`` and ``reason`` give the labels.
    k_last : ndarray of int64, (N,)
        Index of the last sample (``n`` for a completed run, else the failing sample).
    t_fail : ndarray, (N,)
        Time of the failing sample; NaN for completed runs (the array form of
        ``SimResult.t_fail = None``; :meth:`summary` gives ``None``).
    x_final : ndarray, (N, 6)
        State at ``k_last``.
    metrics : dict of name -> ndarray (N,)
        :func:`dipc.tables.metric_names` (``nmae_x0``, ..., ``chattering``); a run that never
        settles has ``settling_* = NaN`` (the array form of ``None`` in ``run_metrics``;
        :meth:`summary` gives ``None``).
    t, x, u : ndarray or None
        With ``summaries_only=False``: sample times ``(m,)``, states ``(N, m, 6)`` and applied
        force ``(N, m)`` at every ``record_every``-th sample; NaN after a run's failure (where
        ``SimResult``'s arrays end).
    seeds : ndarray of uint64 or None
        Per-run noise seeds.
    settings : dict
        The keys of ``SimResult.settings`` (``integrator``, ``backend``, ``dt``, ``substeps``,
        ``t_final``, ``u_max``, ``track_limit``, ``task``, ``record_every``, ``realism``; a per-run
        limit is ``"per-run"``) and the batch's own: ``n``, ``bands``, ``threads``, ``runs``,
        ``lanes``.  ``decimate`` is the deprecated name of ``record_every`` (one release).
    controller : ndarray of str, (N,) or (1,)
        The law's name of each run (``SimResult.controller``); one row when all runs share it.
    controller_params : ndarray, (N, L) or (1, L)
        The parameter vector each run's law ran with (``controller.packed()``'s layout,
        zero-padded to the longest), one row when shared.  ``SimResult.controller_params`` is the
        readable form of one.
    params : ndarray, (N, 16) or (1, 16)
        The plant of each run (``SimResult.params``), its fields in the order of
        ``DIPCParams.field_names()`` (the rigid body of ``DIPCParams.as_array()``, then the
        friction of ``DIPCParams.friction()``), one row when shared:
        ``DIPCParams(**dict(zip(DIPCParams.field_names(), res.params[i])))`` is run ``i``'s plant.
    """

    code: NDArray[np.int8]
    k_last: NDArray[np.int64]
    t_fail: NDArray[np.float64]
    x_final: NDArray[np.float64]
    metrics: dict[str, NDArray[np.float64]]
    t: NDArray[np.float64] | None
    x: NDArray[np.float64] | None
    u: NDArray[np.float64] | None
    seeds: NDArray[np.uint64] | None
    settings: dict[str, Any] = field(default_factory=dict)
    controller: NDArray[np.str_] | None = None
    controller_params: NDArray[np.float64] | None = None
    params: NDArray[np.float64] | None = None

    def __len__(self) -> int:
        return int(self.code.shape[0])

    @property
    def status(self) -> NDArray[np.str_]:
        """``"ok"``, ``"fell"`` or ``"diverged"`` per run (``SimResult.status``)."""
        return np.asarray(STATUS_NAMES)[self.code]

    @property
    def status_names(self) -> NDArray[np.str_]:
        """The same as :attr:`status` (its name in earlier releases)."""
        return self.status

    @property
    def reason(self) -> NDArray[np.str_]:
        """``"completed"``, ``"pendulum_fell"``, ``"left_track"`` or ``"diverged"`` per run (``SimResult.reason``)."""
        return np.asarray([s.reason for s in Status])[self.code]

    @property
    def completed(self) -> NDArray[np.bool_]:
        """Per run: True when it did not fail (``code == 0``; ``SimResult.completed``)."""
        return self.code == 0

    success = renamed_attribute("success", "completed")

    def summary(self, i: int) -> dict[str, Any]:
        """Run ``i`` as a dict: status, reason, t_fail (None if ok), final state and metrics
        (``settling`` NaN -> None, as ``run_metrics``)."""
        code = Status(int(self.code[i]))
        out: dict[str, Any] = {
            "status": code.label,
            "reason": code.reason,
            "t_fail": None if self.code[i] == 0 else float(self.t_fail[i]),
            "x_final": self.x_final[i].tolist(),
        }
        for name, arr in self.metrics.items():
            v = float(arr[i])
            out[name] = None if (name.startswith("settling") and math.isnan(v)) else v
        return out


def collect(runs: BatchRuns, summ, xs, us, n, dt, substeps, decimate, u_max, track_limit, lanes, summaries_only):
    """Step 4: the summary rows as a :class:`BatchResult`."""
    code = summ[:, 0].astype(np.int8)
    k_last = summ[:, 1].astype(np.int64)
    t_fail = np.where(code == 0, np.nan, k_last * dt)
    metrics = {name: summ[:, engine.METRIC0 + i].copy() for i, name in enumerate(engine.metric_names())}
    settings = {
        "integrator": "rk4",
        "t_final": float(n * dt),
        "dt": float(dt),
        "substeps": int(substeps),
        "n": n,
        "record_every": int(decimate),
        "decimate": int(decimate),  # the deprecated name of record_every (one release)
        "u_max": u_max if u_max is None or np.ndim(u_max) == 0 else "per-run",
        "track_limit": track_limit if track_limit is None or np.ndim(track_limit) == 0 else "per-run",
        "bands": runs.bands.tolist(),
        "task": runs.task,
        "threads": threads(),
        "runs": runs.N,
        "lanes": int(lanes) if summaries_only else 1,
        "backend": "compiled",
    }
    if runs.realism_record is not None:
        settings["realism"] = runs.realism_record
    m = n // decimate + 1
    x0 = engine.X_FINAL0
    return BatchResult(
        code=code,
        k_last=k_last,
        t_fail=t_fail,
        x_final=summ[:, x0 : x0 + len(STATE_NAMES)].copy(),
        metrics=metrics,
        t=None if summaries_only else (np.arange(m) * decimate) * dt,
        x=None if summaries_only else xs,
        u=None if summaries_only else us,
        seeds=runs.seeds if runs.seeded else None,
        settings=settings,
        controller=np.asarray([law.name for law, _ in runs.laws])[runs.kinds],
        controller_params=runs.cps,
        params=np.hstack([runs.P, np.zeros((runs.P.shape[0], 6)) if runs.Fs is None else runs.Fs]),
    )


def threads() -> int:
    """The threads the parallel kernel runs on (numba's current setting)."""
    import numba

    return int(numba.get_num_threads())
