"""Shared pieces of the sweeps' outputs: the per-run table, CSV and JSON text, the run set's
controllers.  Deterministic text only (same inputs, same bytes)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from ..io import json_safe
from ..params import DIPCParams
from ..tables import STATE_NAMES, Status
from .runset import RESULT_COLUMNS
from .success import Success

__all__ = [
    "named_controllers",
    "per_run_table",
    "csv_text",
    "json_text",
    "fmt",
    "col",
    "REPORTED_METRICS",
]

#: Metrics written to every per-run CSV (besides status, success and the final state).
REPORTED_METRICS: tuple[str, ...] = (
    "settling_x0",
    "settling_phi1",
    "settling_phi2",
    "peak_u",
    "iae_x0",
    "iae_phi1",
    "iae_phi2",
)


def named_controllers(controllers) -> tuple[tuple, tuple[str, ...]]:
    """``(controllers, names)`` from a mapping name -> controller or a sequence of controllers."""
    if isinstance(controllers, Mapping):
        names, ctrls = tuple(str(k) for k in controllers), tuple(controllers.values())
    else:
        ctrls = tuple(controllers) if isinstance(controllers, Sequence) else (controllers,)
        names = tuple(getattr(c, "name", f"c{i}") for i, c in enumerate(ctrls))
    if not ctrls:
        raise ValueError("controllers must not be empty")
    if len(set(names)) != len(names):
        raise ValueError(f"controller names must be distinct, got {', '.join(names)}")
    return ctrls, names


def nominal_params(params: DIPCParams | None) -> DIPCParams:
    return DIPCParams() if params is None else params


def col(results: NDArray, name: str) -> NDArray:
    """Column ``name`` (of :data:`RESULT_COLUMNS`) of a result array."""
    return results[:, RESULT_COLUMNS.index(name)]


def fmt(v, exact: bool = False) -> str:
    """A CSV cell: ``%.6g`` (``repr`` if ``exact``); empty for NaN/None."""
    if v is None:
        return ""
    if isinstance(v, (str, np.str_)):
        return str(v)
    if isinstance(v, (bool, np.bool_, int, np.integer)):
        return str(int(v))
    v = float(v)
    if math.isnan(v):
        return ""
    return repr(v) if exact else f"{v:.6g}"


def per_run_table(
    names: Sequence[str],
    ctrl: NDArray,
    inputs: Mapping[str, NDArray],
    results: NDArray,
    success: NDArray,
) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the per-run CSV: ``run, controller``, the swept/drawn ``inputs`` (exact),
    ``status, success, t_fail``, :data:`REPORTED_METRICS` and the final state."""
    code = col(results, "code").astype(int)
    header = ["run", "controller", *inputs, "status", "success", "t_fail", *REPORTED_METRICS]
    header += [f"{s}_final" for s in STATE_NAMES]
    cols = [np.asarray(v) for v in inputs.values()]
    metric_cols = [col(results, m) for m in (*REPORTED_METRICS, *(f"{s}_final" for s in STATE_NAMES))]
    t_fail = col(results, "t_fail")
    rows = []
    for i in range(results.shape[0]):
        row = [str(i), names[int(ctrl[i])]]
        row += [fmt(c[i], exact=True) for c in cols]
        row += [Status(int(code[i])).label, str(int(success[i])), fmt(t_fail[i])]
        row += [fmt(c[i]) for c in metric_cols]
        rows.append(row)
    return header, rows


def csv_text(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def json_text(obj) -> str:
    return json.dumps(json_safe(obj), indent=1, sort_keys=False, allow_nan=False) + "\n"


def success_of(results: NDArray, success: Success) -> NDArray[np.bool_]:
    xf = np.column_stack([col(results, f"{s}_final") for s in STATE_NAMES])
    return success.evaluate(col(results, "code"), xf)
