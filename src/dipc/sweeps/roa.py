"""Regions of attraction: which initial states each controller recovers from.

:func:`roa_grid` sweeps two state components over a grid (the others fixed), :func:`roa_sample`
draws uniform samples of a box of all six.  Every controller runs on the same initial states, on
the same plant; success is :class:`~dipc.sweeps.success.Success`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..deprecation import renamed_keywords, warn_renamed
from ..params import DIPCParams
from ..tables import STATE_INDEX, STATE_NAMES
from .output import col, named_controllers, success_of
from .result import SweepResult
from .runner import DEFAULT_CHUNK, execute
from .runset import RunSet
from .stats import wilson_interval
from .success import DEFAULT_SWEEP_T_FINAL, Success

__all__ = [
    "DEFAULT_RANGES",
    "RoaResult",
    "roa_grid_runset",
    "roa_sample_runset",
    "roa_grid",
    "roa_sample",
    "roa_summary",
    "g2_edges",
    "g2_edge_gaps",
]

#: Default range of each state component (``--x0-range`` ... ``--phi2-dot-range``).
DEFAULT_RANGES: dict[str, tuple[float, float]] = {
    "x0": (-0.5, 0.5),
    "x0_dot": (-0.5, 0.5),
    "phi1": (-0.5, 0.5),
    "phi1_dot": (-1.0, 1.0),
    "phi2": (-0.5, 0.5),
    "phi2_dot": (-1.0, 1.0),
}


def check_range(name: str, lo: float, hi: float, *, strict: bool) -> tuple[float, float]:
    lo, hi = float(lo), float(hi)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"ranges[{name!r}] must be finite, got {lo!r},{hi!r}")
    if hi < lo or (strict and hi == lo):
        raise ValueError(f"ranges[{name!r}] must be increasing (A < B), got {lo!r},{hi!r}")
    return lo, hi


def _axis_values(lo: float, hi: float, n: int) -> NDArray[np.float64]:
    return np.array([(lo + hi) / 2]) if n == 1 else np.linspace(lo, hi, n)


def _check_common(axes, shape):
    if len(axes) != 2 or axes[0] == axes[1]:
        raise ValueError(f"axes needs two different state components, got {','.join(axes)}")
    for a in axes:
        if a not in STATE_INDEX:
            raise ValueError(f"axes: unknown state component {a!r}; valid: {', '.join(STATE_NAMES)}")
    if len(shape) != 2 or any(isinstance(s, bool) or int(s) != s or s < 1 for s in shape):
        raise ValueError(f"shape must be two positive integers (N, M), got {shape!r}")


def realism_kw(realism, n: int, k: int, seed: int) -> dict:
    """RunSet fields of one realism shared by ``k`` controllers x ``n`` cases: the same per-case
    noise seeds (``dipc.sim.derive_seeds(seed, n)``) for every controller."""
    if realism is None:
        return {}
    from ..sim.batch import derive_seeds

    return {
        "realisms": (realism,),
        "realism": np.zeros(k * n, dtype=np.int64),
        "seeds": np.tile(derive_seeds(int(seed), n), k),
    }


def _runset(ctrls, names, x0s, params, settings) -> RunSet:
    k, n = len(ctrls), x0s.shape[0]
    settings = dict(settings)
    extra = realism_kw(settings.pop("realism", None), n, k, settings.pop("seed", 0))
    return RunSet(
        controllers=ctrls,
        names=names,
        ctrl=np.repeat(np.arange(k, dtype=np.int64), n),
        x0=np.tile(x0s, (k, 1)),
        plants=(params,),
        plant=np.zeros(k * n, dtype=np.int64),
        **extra,
        **settings,
    )


def roa_grid_runset(
    controllers, *, axes=("phi1", "phi2"), ranges=None, shape=(101, 101), x0=None, params=None, **settings
) -> tuple[RunSet, tuple[NDArray, NDArray]]:
    """The run set of a grid (controller-major, then axis 0, then axis 1) and the axis values."""
    axes = tuple(axes)
    _check_common(axes, shape)
    ranges = dict(ranges or {})
    vals = []
    for a, n in zip(axes, shape):
        lo, hi = check_range(a, *ranges.get(a, DEFAULT_RANGES[a]), strict=int(n) > 1)
        vals.append(_axis_values(lo, hi, int(n)))
    base = np.zeros(6) if x0 is None else np.asarray(x0, dtype=np.float64).reshape(6)
    A, B = np.meshgrid(vals[0], vals[1], indexing="ij")
    x0s = np.tile(base, (A.size, 1))
    x0s[:, STATE_INDEX[axes[0]]] = A.ravel()
    x0s[:, STATE_INDEX[axes[1]]] = B.ravel()
    ctrls, names = named_controllers(controllers)
    return _runset(ctrls, names, x0s, params or DIPCParams(), settings), (vals[0], vals[1])


def roa_sample_runset(controllers, *, n: int, ranges=None, seed: int = 0, params=None, **settings) -> RunSet:
    """``n`` initial states uniform in the box of ``ranges`` (every component; defaults
    :data:`DEFAULT_RANGES`), drawn by ``numpy.random.default_rng(seed)``."""
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    ranges = dict(ranges or {})
    box = np.array([check_range(s, *ranges.get(s, DEFAULT_RANGES[s]), strict=False) for s in STATE_NAMES])
    rng = np.random.default_rng(int(seed))
    x0s = box[:, 0] + (box[:, 1] - box[:, 0]) * rng.random((int(n), 6))
    ctrls, names = named_controllers(controllers)
    return _runset(ctrls, names, x0s, params or DIPCParams(), {"seed": seed, **settings})


@dataclass(frozen=True, eq=False)
class RoaResult(SweepResult):
    """Outcome of a ROA sweep: per controller, success and the angles' settling time per point.

    The flat per-run forms every sweep result has (``docs/run-results.md``): ``results`` (one row
    per run, :meth:`column` typed), ``success_flags`` ``(N,)``, :meth:`per_controller`.  ``success``
    and ``settling`` are their views per point: for a grid of shape ``(K, n0, n1)``, for samples
    ``(K, n)``.  ``settling`` is the larger of ``settling_phi1`` and ``settling_phi2`` where the
    run succeeds, NaN elsewhere.  ``success_criterion`` is the :class:`Success` that judged the
    runs (``criterion``: its deprecated name); :meth:`summary` the numbers of ``summary.json``.
    """

    runset: RunSet
    results: NDArray[np.float64]
    success_flags: NDArray[np.bool_]
    success: NDArray[np.bool_]
    settling: NDArray[np.float64]
    names: tuple[str, ...]
    axes: tuple[str, ...] | None = None
    values: tuple[NDArray, ...] | None = None
    success_criterion: Success = field(default_factory=Success)

    @property
    def fraction(self) -> NDArray[np.float64]:
        """Fraction of the points each controller succeeds from (the area fraction for a grid)."""
        k = len(self.names)
        return self.success.reshape(k, -1).mean(axis=1)

    def interval(self, i: int) -> tuple[float, float]:
        """95 % Wilson interval of controller ``i``'s fraction."""
        flat = self.success[i].ravel()
        return wilson_interval(int(flat.sum()), flat.size)

    def summary(self) -> dict:
        """Per controller: points, successes, fraction, its 95 % Wilson interval (and the area for a
        grid); the criterion (the numbers of ``dipc roa``'s ``summary.json``)."""
        return _summary(self)


def _result(rs: RunSet, results, criterion: Success, shape, axes=None, values=None) -> RoaResult:
    ok = success_of(results, criterion)
    settle = np.fmax(col(results, "settling_phi1"), col(results, "settling_phi2"))
    both = np.isfinite(col(results, "settling_phi1")) & np.isfinite(col(results, "settling_phi2"))
    settle = np.where(ok & both, settle, np.nan)
    k = len(rs.names)
    return RoaResult(
        runset=rs,
        results=results,
        success_flags=ok,
        success=ok.reshape(k, *shape),
        settling=settle.reshape(k, *shape),
        names=rs.names,
        axes=axes,
        values=values,
        success_criterion=criterion,
    )


@renamed_keywords(out="out_dir", show_progress="progress")
def roa_grid(
    controllers,
    *,
    axes=("phi1", "phi2"),
    ranges=None,
    shape=(101, 101),
    x0=None,
    params=None,
    success: Success | None = None,
    t_final: float = DEFAULT_SWEEP_T_FINAL,
    out_dir=None,
    scheduler=None,
    chunk_size: int = DEFAULT_CHUNK,
    progress: bool = False,
    **settings,
) -> RoaResult:
    """Grid ROA of each controller (see :func:`roa_grid_runset`); ``out_dir`` a :class:`SweepDir` to resume
    (``out=`` and ``show_progress=`` are deprecated names of ``out_dir=`` and ``progress=``)."""
    rs, values = roa_grid_runset(
        controllers, axes=axes, ranges=ranges, shape=shape, x0=x0, params=params, t_final=t_final, **settings
    )
    results = execute(rs, out_dir=out_dir, chunk_size=chunk_size, scheduler=scheduler, progress=progress, desc="roa")
    return _result(rs, results, success or Success(), tuple(int(s) for s in shape), tuple(axes), values)


@renamed_keywords(out="out_dir", show_progress="progress")
def roa_sample(
    controllers,
    *,
    n: int,
    ranges=None,
    seed: int = 0,
    params=None,
    success: Success | None = None,
    t_final: float = DEFAULT_SWEEP_T_FINAL,
    out_dir=None,
    scheduler=None,
    chunk_size: int = DEFAULT_CHUNK,
    progress: bool = False,
    **settings,
) -> RoaResult:
    """Sampled ROA: the fraction of a box of initial states each controller recovers from."""
    rs = roa_sample_runset(controllers, n=n, ranges=ranges, seed=seed, params=params, t_final=t_final, **settings)
    results = execute(rs, out_dir=out_dir, chunk_size=chunk_size, scheduler=scheduler, progress=progress, desc="roa")
    return _result(rs, results, success or Success(), (int(n),))


def g2_edges(res: RoaResult, model: DIPCParams) -> list[dict] | None:
    """For a ``(phi1, phi2)`` grid: per ``phi2`` row, the zero of the DB-SMC's divisor ``g2`` in
    ``phi1 >= 0`` (``dipc.analysis.linear.g2_zero_phi1``) and each controller's ROA edge there: the
    largest grid ``phi1 >= 0`` up to which every point (from the one nearest 0) succeeds."""
    if res.axes != ("phi1", "phi2") or res.values is None:
        return None
    from ..analysis.linear import g2_zero_phi1

    p1, p2 = res.values
    start = int(np.argmin(np.abs(p1)))
    rows = []
    for j, phi2 in enumerate(p2):
        row = {"phi2": float(phi2), "g2_zero_phi1": g2_zero_phi1(float(phi2), model)}
        for i, name in enumerate(res.names):
            line = res.success[i, start:, j]
            if not line[0]:
                row[name] = None
            else:
                stop = int(np.argmin(line)) if not line.all() else line.size
                row[name] = float(p1[start + stop - 1])
        rows.append(row)
    return rows


def g2_edge_gaps(edges: list[dict], names, phi1_max: float, step: float) -> dict:
    """Per controller, ``g2_zero_phi1 - edge`` over the rows where both exist inside the grid
    (positive: the ROA ends before ``g2`` changes sign), and the rows where ``0 <= gap < step``
    (the edge is the last grid point before the zero)."""
    out = {}
    for name in names:
        gaps = [
            e["g2_zero_phi1"] - e[name]
            for e in edges
            if e[name] is not None and e["g2_zero_phi1"] is not None and e["g2_zero_phi1"] <= phi1_max
        ]
        out[name] = {
            "rows": len(gaps),
            "min": min(gaps) if gaps else None,
            "max": max(gaps) if gaps else None,
            "last_point_before_zero": sum(1 for g in gaps if 0 <= g < step),
        }
    return out


def roa_summary(res: RoaResult) -> dict:
    """Deprecated name of :meth:`RoaResult.summary` (one release, with a ``DeprecationWarning``)."""
    warn_renamed("roa_summary(res)", "res.summary()")
    return res.summary()


def _summary(res: RoaResult) -> dict:
    """The numbers of a ROA sweep (for ``summary.json``)."""
    out = {"criterion": res.success_criterion.to_dict(), "controllers": {}}
    for i, name in enumerate(res.names):
        lo, hi = res.interval(i)
        s = res.settling[i]
        fin = s[np.isfinite(s)]
        out["controllers"][name] = {
            "points": int(res.success[i].size),
            "successes": int(res.success[i].sum()),
            "fraction": float(res.fraction[i]),
            "wilson95": [lo, hi],
            "settling_median": float(np.median(fin)) if fin.size else None,
            "settling_max": float(np.max(fin)) if fin.size else None,
        }
    return out
