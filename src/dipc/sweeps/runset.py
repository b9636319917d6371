"""A sweep's runs as data: :class:`RunSet` holds every per-run input of the batch engine, and
:func:`run_chunk` runs a slice of it.

A run set is built once from the options (cheaply, before anything is simulated) and never
changes; a chunk ``[lo, hi)`` of it depends on nothing else, so chunks can run in any order, in
another process or on a Dask worker, and give the same numbers (the batch engine's results do
not depend on threads, lanes or the size of a call).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import NDArray

from ..batch import KernelDisturbance, simulate_batch, stack_controllers
from ..tables import STATE_NAMES, metric_names

__all__ = ["RunSet", "run_chunk", "RESULT_COLUMNS", "DIST_NAMES", "pulse_series", "PULSE_BATCH"]

#: Columns of a chunk's result array: status code, failure time (NaN if none), final state, metrics.
RESULT_COLUMNS: tuple[str, ...] = ("code", "t_fail", *(f"{s}_final" for s in STATE_NAMES), *metric_names())
#: The fields of :class:`dipc.batch.KernelDisturbance`, the columns of ``RunSet.disturbance``.
DIST_NAMES: tuple[str, ...] = tuple(f.name for f in fields(KernelDisturbance))
#: Runs per engine call when a run set carries explicit pulse trains (bounds their memory).
PULSE_BATCH = 64


@dataclass(frozen=True, eq=False)
class RunSet:
    """``N`` runs of ``K`` controllers.

    controllers, names : K controllers (each keeps its own design model) and their labels
    ctrl : (N,) index into ``controllers``
    x0 : (N, 6) initial states
    plants, plant : the distinct plants (``DIPCParams``) and the index of each run's plant
    u_max : None, float, or (N,) saturation [N]
    disturbance : None or (N, len(DIST_NAMES)) in-kernel disturbance fields
    pulses : None or (N, k, 3) force pulses ``(t_on, width, height)`` added to the force
    seeds : None or (N,) uint64 per-run seeds (noise of the in-kernel disturbance)
    """

    controllers: tuple
    names: tuple[str, ...]
    ctrl: NDArray[np.int64]
    x0: NDArray[np.float64]
    plants: tuple
    plant: NDArray[np.int64]
    t_final: float = 20.0
    dt: float = 1e-3
    substeps: int = 1
    u_max: object = None
    track_limit: float | None = None
    disturbance: NDArray[np.float64] | None = None
    pulses: NDArray[np.float64] | None = None
    seeds: NDArray[np.uint64] | None = None

    def __post_init__(self) -> None:
        n = self.ctrl.shape[0]
        if n < 1:
            raise ValueError("a sweep needs at least one run")
        for name in ("x0", "plant"):
            if getattr(self, name).shape[0] != n:
                raise ValueError(f"RunSet.{name} must have one row per run ({n})")
        for name in ("disturbance", "pulses", "seeds"):
            a = getattr(self, name)
            if a is not None and a.shape[0] != n:
                raise ValueError(f"RunSet.{name} must have one row per run ({n})")

    def __len__(self) -> int:
        return int(self.ctrl.shape[0])

    def run_columns(self) -> dict[str, NDArray]:
        """The controller label of each run (for tables)."""
        return {"controller": np.asarray(self.names, dtype=object)[self.ctrl]}


def pulse_series(pulses: NDArray[np.float64], n: int, dt: float) -> NDArray[np.float64]:
    """Force samples ``(R, n)`` of pulse trains ``(R, k, 3)``: ``height`` over ``[t_on, t_on + width)``,
    sampled at ``t_k = k dt`` (as :func:`dipc.disturbances.pulse`)."""
    t = np.arange(n) * dt
    out = np.zeros((pulses.shape[0], n))
    for j in range(pulses.shape[1]):
        on, width, height = pulses[:, j, 0:1], pulses[:, j, 1:2], pulses[:, j, 2:3]
        out += np.where((t >= on) & (t < on + width), height, 0.0)
    return out


def _slice(a, lo: int, hi: int):
    return a[lo:hi] if isinstance(a, np.ndarray) and a.ndim >= 1 else a


def _batch(rs: RunSet, kinds, packed, lo: int, hi: int) -> NDArray[np.float64]:
    idx = rs.ctrl[lo:hi]
    kw = {}
    n = int(round(rs.t_final / rs.dt))
    if rs.disturbance is not None:
        kw["disturbance"] = [KernelDisturbance(**dict(zip(DIST_NAMES, row.tolist()))) for row in rs.disturbance[lo:hi]]
    elif rs.pulses is not None:
        kw["disturbance"] = pulse_series(rs.pulses[lo:hi], n, rs.dt)
    if rs.seeds is not None:
        kw["seeds"] = rs.seeds[lo:hi]
    pidx = rs.plant[lo:hi]
    params = rs.plants[int(pidx[0])] if np.all(pidx == pidx[0]) else [rs.plants[int(i)] for i in pidx]
    res = simulate_batch(
        (kinds[idx], packed[idx]),
        rs.x0[lo:hi],
        params=params,
        t_final=rs.t_final,
        dt=rs.dt,
        substeps=rs.substeps,
        u_max=_slice(rs.u_max, lo, hi),
        track_limit=rs.track_limit,
        n_runs=hi - lo,
        **kw,
    )
    cols = [res.code.astype(np.float64), res.t_fail, *res.x_final.T, *(res.metrics[m] for m in metric_names())]
    return np.column_stack(cols)


def run_chunk(rs: RunSet, lo: int, hi: int) -> NDArray[np.float64]:
    """Run ``rs[lo:hi]``: an array ``(hi - lo, len(RESULT_COLUMNS))``."""
    if not 0 <= lo < hi <= len(rs):
        raise ValueError(f"chunk [{lo}, {hi}) outside the run set of {len(rs)} runs")
    kinds, packed = stack_controllers(rs.controllers)
    step = PULSE_BATCH if rs.pulses is not None else hi - lo
    parts = [_batch(rs, kinds, packed, a, min(hi, a + step)) for a in range(lo, hi, step)]
    return np.ascontiguousarray(np.vstack(parts))
