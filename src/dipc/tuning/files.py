"""The files of a tuning run: ``history.csv`` (one row per evaluation), ``best.toml`` (loads back
with ``--config``) and ``tune.json`` (the settings, checked on resume).  All written atomically."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any

from ..controllers import ControllerBase
from ..io import atomic_write
from ..params import FIELD_NAMES, DIPCParams

__all__ = ["HISTORY_HEAD", "write_history", "read_history", "best_toml", "write_text", "write_json", "read_json"]

#: Leading columns of history.csv; the tuned parameters follow, in the search space's order.
HISTORY_HEAD: tuple[str, ...] = ("evaluation", "generation", "cost", "best_cost", "rejected", "failed")


def write_text(path: Path, text: str) -> None:
    atomic_write(path, lambda fh: fh.write(text))


def write_json(path: Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def read_json(path: Path) -> Any:
    return json.loads(Path(path).read_text())


def write_history(path: Path, rows: list[dict[str, Any]], names: tuple[str, ...]) -> None:
    """Rows as CSV; floats as ``repr`` so that a resumed run reads back exactly what it wrote."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([*HISTORY_HEAD, *names])
    for r in rows:
        w.writerow(
            [r["evaluation"], r["generation"], repr(r["cost"]), repr(r["best_cost"]), int(r["rejected"]), r["failed"]]
            + [repr(r["params"][n]) for n in names]
        )
    write_text(path, buf.getvalue())


def read_history(path: Path, names: tuple[str, ...]) -> list[dict[str, Any]]:
    """The rows of ``history.csv``; ``ValueError`` (naming the file) if its columns differ or a row is malformed."""
    with Path(path).open(newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header != [*HISTORY_HEAD, *names]:
            raise ValueError(f"{path} has other columns than this tuning run")
        rows = []
        for rec in reader:
            try:
                rows.append(
                    {
                        "evaluation": int(rec[0]),
                        "generation": int(rec[1]),
                        "cost": float(rec[2]),
                        "best_cost": float(rec[3]),
                        "rejected": bool(int(rec[4])),
                        "failed": int(rec[5]),
                        "params": {n: float(v) for n, v in zip(names, rec[6:], strict=True)},
                    }
                )
            except (ValueError, IndexError):
                raise ValueError(f"{path} has a malformed row {len(rows) + 2}") from None
    return rows


def _toml_value(v: Any) -> str:
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, str):
        return json.dumps(v)
    f = float(v)
    if not math.isfinite(f):
        raise ValueError(f"cannot write a non-finite number {f!r} to TOML")
    return repr(f)


def best_toml(controller: ControllerBase, plant: DIPCParams, header: list[str]) -> str:
    """``[controller]`` (name and every parameter of the law), plus ``[plant]`` / ``[model]`` where
    they differ from Table 1 / the plant: the file ``--config`` reads."""
    lines = [f"# {h}" for h in header]
    lines += ["[controller]", f"name = {json.dumps(getattr(controller, 'origin', controller.name))}"]
    for spec in controller.specs:
        lines.append(f"{spec.name} = {_toml_value(getattr(controller, spec.name))}")
    for table, p, ref in (("plant", plant, DIPCParams()), ("model", controller.model, plant)):
        if p != ref:
            lines += ["", f"[{table}]"] + [f"{n} = {_toml_value(getattr(p, n))}" for n in FIELD_NAMES]
    return "\n".join(lines) + "\n"
