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

from ..disturbances import pulse
from ..sim.batch import KernelDisturbance, PackedControllers, simulate_batch, stack_controllers
from ..tables import STATE_NAMES, metric_names
from ..tasks import DEFAULT_TASK, check_task

__all__ = ["RunSet", "run_chunk", "RESULT_COLUMNS", "DIST_NAMES", "pulse_series", "PULSE_BATCH"]

#: Columns of a chunk's result array: status code, failure time (NaN if none), final state, metrics.
RESULT_COLUMNS: tuple[str, ...] = ("code", "t_fail", *(f"{s}_final" for s in STATE_NAMES), *metric_names())
#: The fields of :class:`dipc.sim.KernelDisturbance`, the columns of ``RunSet.disturbance``.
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
    seeds : None or (N,) uint64 per-run seeds (noise of the in-kernel disturbance and of the sensors)
    realisms, realism : None, or the distinct :class:`dipc.Realism` and the index of each run's
    task : ``"balance"`` or ``"swingup"`` (:mod:`dipc.tasks`), every run's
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
    realisms: tuple | None = None
    realism: NDArray[np.int64] | None = None
    task: str = DEFAULT_TASK

    def __post_init__(self) -> None:
        check_task(self.task)
        n = self.ctrl.shape[0]
        if n < 1:
            raise ValueError("a sweep needs at least one run")
        for name in ("x0", "plant"):
            if getattr(self, name).shape[0] != n:
                raise ValueError(f"RunSet.{name} must have one row per run ({n})")
        if (self.realisms is None) != (self.realism is None):
            raise ValueError("RunSet.realisms and RunSet.realism go together")
        for name in ("disturbance", "pulses", "seeds", "realism"):
            a = getattr(self, name)
            if a is not None and a.shape[0] != n:
                raise ValueError(f"RunSet.{name} must have one row per run ({n})")

    def __len__(self) -> int:
        return int(self.ctrl.shape[0])

    def run_columns(self) -> dict[str, NDArray]:
        """The controller label of each run (for tables)."""
        return {"controller": np.asarray(self.names, dtype=object)[self.ctrl]}


def pulse_series(pulses: NDArray[np.float64], n: int, dt: float) -> NDArray[np.float64]:
    """Force samples ``(R, n)`` of pulse trains ``(R, k, 3)``: the sum of their pulses
    :func:`dipc.disturbances.pulse` (``height`` over ``[t_on, t_on + width)``), sampled at ``t_k = k dt``."""
    t = np.arange(n) * dt
    out = np.zeros((pulses.shape[0], n))
    for j in range(pulses.shape[1]):
        on, width, height = pulses[:, j, 0:1], pulses[:, j, 1:2], pulses[:, j, 2:3]
        out += pulse(t, height=height, t_on=on, width=width)
    return out


def _kernel_disturbances(rows) -> list[KernelDisturbance]:
    return [KernelDisturbance(**dict(zip(DIST_NAMES, row.tolist()))) for row in rows]


def _batch(rs: RunSet, laws, kinds, packed, idx: NDArray[np.int64], explicit: bool) -> NDArray[np.float64]:
    """Runs ``idx`` in one engine call; ``explicit``: their pulse trains (plus any in-kernel terms,
    as the samples the kernel would generate) as explicit force samples."""
    kw = {}
    n = int(round(rs.t_final / rs.dt))
    seeds = None if rs.seeds is None else rs.seeds[idx]
    if explicit:
        d = pulse_series(rs.pulses[idx], n, rs.dt)
        if rs.disturbance is not None:
            for j, kd in enumerate(_kernel_disturbances(rs.disturbance[idx])):
                if np.any(kd.packed() != 0.0):
                    d[j] += kd.series(rs.t_final, rs.dt, int(seeds[j]) if seeds is not None else 0)
        kw["disturbance"] = d
    elif rs.disturbance is not None:
        kw["disturbance"] = _kernel_disturbances(rs.disturbance[idx])
        if seeds is not None:
            kw["seeds"] = seeds
    pidx = rs.plant[idx]
    params = rs.plants[int(pidx[0])] if np.all(pidx == pidx[0]) else [rs.plants[int(i)] for i in pidx]
    u_max = rs.u_max[idx] if isinstance(rs.u_max, np.ndarray) and rs.u_max.ndim else rs.u_max
    if rs.realisms is not None:
        ridx = rs.realism[idx]
        kw["realism"] = rs.realisms[int(ridx[0])] if np.all(ridx == ridx[0]) else [rs.realisms[int(i)] for i in ridx]
        if seeds is not None:
            kw["seeds"] = seeds
    res = simulate_batch(
        PackedControllers(laws, packed[rs.ctrl[idx]], kinds[rs.ctrl[idx]]),
        rs.x0[idx],
        params=params,
        t_final=rs.t_final,
        dt=rs.dt,
        substeps=rs.substeps,
        u_max=u_max,
        track_limit=rs.track_limit,
        task=rs.task,
        n_runs=idx.size,
        **kw,
    )
    cols = [res.code.astype(np.float64), res.t_fail, *res.x_final.T, *(res.metrics[m] for m in metric_names())]
    return np.column_stack(cols)


def run_chunk(rs: RunSet, lo: int, hi: int) -> NDArray[np.float64]:
    """Run ``rs[lo:hi]``: an array ``(hi - lo, len(RESULT_COLUMNS))``.

    Runs with a pulse train go through the engine with explicit force samples, at most
    :data:`PULSE_BATCH` per call; the others with in-kernel disturbances, all in one call.  Each
    run's numbers do not depend on the grouping."""
    if not 0 <= lo < hi <= len(rs):
        raise ValueError(f"chunk [{lo}, {hi}) outside the run set of {len(rs)} runs")
    laws, packed, kinds = stack_controllers(rs.controllers)
    idx = np.arange(lo, hi)
    pulsed = np.zeros(idx.size, bool) if rs.pulses is None else np.any(rs.pulses[lo:hi, :, 2] != 0.0, axis=1)
    out = np.empty((idx.size, len(RESULT_COLUMNS)))
    if np.any(~pulsed):
        out[~pulsed] = _batch(rs, laws, kinds, packed, idx[~pulsed], False)
    where = np.nonzero(pulsed)[0]
    for a in range(0, where.size, PULSE_BATCH):
        w = where[a : a + PULSE_BATCH]
        out[w] = _batch(rs, laws, kinds, packed, idx[w], True)
    return out
