"""Writing runs: JSON (arrays + metadata) and CSV (columns + ``#`` metadata lines), atomically."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

from .model import STATE_NAMES
from .simulate import SimResult

__all__ = ["write_run", "run_to_json", "read_run_json", "RUN_COLUMNS", "json_safe"]

RUN_COLUMNS: tuple[str, ...] = ("t", *STATE_NAMES, "u")


def json_safe(obj: Any) -> Any:
    """Replace non-finite floats by None (JSON has no NaN/inf) recursively."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    return obj


def run_to_json(result: SimResult) -> str:
    return json.dumps(json_safe(result.to_dict()), allow_nan=False, indent=None, separators=(",", ":")) + "\n"


def read_run_json(path: str | Path) -> dict[str, Any]:
    return json.loads(Path(path).read_text())


def _write_csv(result: SimResult, fh) -> None:
    meta = json_safe(result.metadata())
    fh.write(f"# status: {result.status}\n")
    for key, value in meta.items():
        fh.write(f"# {key}: {json.dumps(value, allow_nan=False)}\n")
    w = csv.writer(fh, lineterminator="\n")
    w.writerow(RUN_COLUMNS)
    cols = [result.t] + [result.x[:, i] for i in range(6)] + [result.u]
    for row in zip(*cols):
        w.writerow([repr(float(v)) for v in row])


def write_run(result: SimResult, path: str | Path) -> None:
    """Write ``result`` to ``path`` (``.json`` or ``.csv``) through a temporary file and a rename."""
    from .cli.common import atomic_write

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        text = run_to_json(result)
        atomic_write(path, lambda fh: fh.write(text))
    elif suffix == ".csv":
        atomic_write(path, lambda fh: _write_csv(result, fh))
    else:
        raise ValueError(f"output must end in .json or .csv, got {str(path)!r}")
