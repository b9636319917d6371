"""Writing files atomically, and runs as JSON (arrays + metadata) or CSV (columns + ``#`` metadata lines)."""

from __future__ import annotations

import csv
import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .sim import SimResult
from .tables import STATE_NAMES

__all__ = ["atomic_write", "write_run", "run_to_json", "read_run_json", "RUN_COLUMNS", "json_safe"]

RUN_COLUMNS: tuple[str, ...] = ("t", *STATE_NAMES, "u")


def atomic_write(path: str | os.PathLike, write: Callable[[Any], Any], mode: str = "w") -> None:
    """Write through a temporary file in the same directory, then rename: never a partial file."""
    p = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent if str(p.parent) else ".")
    try:
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})) as fh:
            write(fh)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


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
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".json":
        text = run_to_json(result)
        atomic_write(path, lambda fh: fh.write(text))
    elif suffix == ".csv":
        atomic_write(path, lambda fh: _write_csv(result, fh))
    else:
        raise ValueError(f"output must end in .json or .csv, got {str(path)!r}")
