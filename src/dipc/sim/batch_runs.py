"""Step 1 of :func:`dipc.simulate_batch`: every per-run argument in its array form (the forms of
:mod:`dipc.sim.batch_inputs`), the common number of runs ``N``, the noise seeds and the settling bands."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import engine, kernels
from ..tables import DEFAULT_BANDS, SIGNALS, STATE_NAMES
from ..tasks import DEFAULT_TASK
from .arguments import check_count, check_seed
from .batch_inputs import (
    controllers_arrays,
    derive_seeds,
    disturbance_arrays,
    limits_array,
    per_run,
    plants_array,
    realisms_array,
    seeds_array,
)

__all__ = ["BatchRuns", "gather_runs", "common_n", "check_bands"]


@dataclass
class BatchRuns:
    """The checked per-run inputs (each with 1 row when shared, else N) and N."""

    laws: tuple
    kinds: NDArray[np.int64]
    cps: NDArray[np.float64]
    x0: NDArray[np.float64]
    P: NDArray[np.float64]
    ds: NDArray[np.float64]
    dps: NDArray[np.float64]
    u_maxs: NDArray[np.float64]
    track_limits: NDArray[np.float64]
    seeds: NDArray[np.uint64]
    N: int
    seeded: bool
    Fs: NDArray[np.float64] | None = None
    rps: NDArray[np.float64] | None = None
    realism_record: Any = None
    bands: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    task: str = DEFAULT_TASK


def gather_runs(
    controllers, x0s, params, disturbance, u_max, track_limit, seed, seeds, n_runs, n, realism, dt, substeps
):
    """Step 1: every per-run argument in its array form, and the common number of runs N."""
    laws, kinds, cps = controllers_arrays(controllers)
    x0 = per_run(x0s, "x0s", (len(STATE_NAMES),))
    P, Fs = plants_array(params)
    rps, realism_record = realisms_array(realism, float(dt), int(substeps), n)
    ds, dps = disturbance_arrays(disturbance, n)
    u_maxs = limits_array(u_max, "u_max")
    track_limits = limits_array(track_limit, "track_limit")
    seed = check_seed(seed)
    seeds_a = None if seeds is None else seeds_array(seeds)
    rows = {
        "controllers": kinds.shape[0],
        "controllers (packed)": cps.shape[0],
        "x0s": x0.shape[0],
        "params": P.shape[0],
        "realism": 1 if rps is None else rps.shape[0],
        "disturbance": max(ds.shape[0], dps.shape[0]),
        "u_max": u_maxs.shape[0],
        "track_limit": track_limits.shape[0],
    }
    if seeds_a is not None:
        rows["seeds"] = seeds_a.shape[0]
    N = common_n(rows, n_runs)
    if seeds_a is None:
        noisy = bool(np.any(dps[:, engine.DIST_FIELDS.index("noise_std")] != 0.0)) if dps.shape[1] else False
        sl_noise = slice(kernels.RL_NOISE, kernels.RL_NOISE + 6)
        noisy = noisy or (rps is not None and bool(np.any(rps[:, sl_noise] != 0.0)))
        if seed is not None:
            seeds_a = derive_seeds(seed, N)
        elif noisy:
            raise ValueError("seed (or seeds) is required for a disturbance or realism with noise_std > 0")
        else:
            seeds_a = np.zeros(1, dtype=np.uint64)
    if seeds_a.shape[0] not in (1, N):
        raise ValueError(f"seeds must have N = {N} entries, got {seeds_a.shape[0]}")
    seeded = seed is not None or seeds is not None
    return BatchRuns(
        laws, kinds, cps, x0, P, ds, dps, u_maxs, track_limits, seeds_a, N, seeded, Fs, rps, realism_record
    )


def common_n(rows: dict[str, int], n_runs) -> int:
    """N: the one row count other than 1 of the inputs (or ``n_runs`` when every input is shared)."""
    sizes = {v for v in rows.values() if v != 1}
    if len(sizes) > 1:
        raise ValueError("per-run inputs disagree on N: " + ", ".join(f"{k}={v}" for k, v in rows.items() if v != 1))
    N = sizes.pop() if sizes else 1
    if n_runs is not None:
        n_runs = check_count("n_runs", n_runs)
        if N not in (1, n_runs):
            raise ValueError(f"n_runs ({n_runs}) disagrees with the inputs' N ({N})")
        N = n_runs
    return N


def check_bands(bands) -> NDArray[np.float64]:
    """The settling bands of x0, phi1, phi2: 3 non-negative finite numbers (default :data:`dipc.tables.DEFAULT_BANDS`)."""
    if bands is None:
        return np.array([DEFAULT_BANDS[s] for s in SIGNALS])
    try:
        a = np.asarray(bands, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        a = np.array([np.nan])
    if a.size != len(SIGNALS) or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"bands must be {len(SIGNALS)} non-negative finite numbers {SIGNALS}, got {bands!r}")
    return a
