"""Running a :class:`~dipc.sweeps.runset.RunSet` in chunks: locally or on Dask, resumable on disk.

The runs are cut into chunks of ``chunk_size`` consecutive runs.  With an output directory
(:class:`SweepDir`) each finished chunk is written at once, atomically, as
``DIR/chunks/chunk-NNNNN.npy``; a sweep stopped at any moment (Ctrl-C, kill) and started again with
the same options finds those files and runs only the missing chunks.  ``DIR/sweep.json`` records
the options; a directory holding a sweep of other options is refused unless ``force``.

Schedulers: ``None`` (this process, the batch engine on all cores), ``"local"`` (a
``dask.distributed.LocalCluster`` of one worker process, whose batch engine uses every core),
``"tcp://HOST:PORT"`` (an existing Dask scheduler) or a ``distributed.Client`` of the caller's.  The
chunks are the same whichever runs them, and so are the numbers.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..deprecation import renamed_keywords
from ..io import atomic_write
from ..progress import progress as progress_bar
from .runset import RESULT_COLUMNS, RunSet, run_chunk

__all__ = ["SweepDir", "execute", "chunk_bounds", "DEFAULT_CHUNK", "check_scheduler", "connect", "DASK_MISSING"]

DEFAULT_CHUNK = 1024
MANIFEST = "sweep.json"
CHUNKS = "chunks"
DASK_MISSING = "scheduler needs Dask: pip install 'dipc[dask]'"


def chunk_bounds(n: int, chunk_size: int) -> list[tuple[int, int]]:
    if isinstance(chunk_size, bool) or int(chunk_size) != chunk_size or chunk_size < 1:
        raise ValueError(f"chunk size must be a positive integer, got {chunk_size!r}")
    return [(lo, min(n, lo + int(chunk_size))) for lo in range(0, n, int(chunk_size))]


def check_scheduler(scheduler: str | None) -> None:
    """Validate a scheduler name (``None``, ``local`` or ``tcp://HOST:PORT``) and that Dask is there."""
    if scheduler is None or not isinstance(scheduler, str):
        return  # None, or a distributed.Client given by the caller
    if scheduler != "local" and not (scheduler.startswith("tcp://") and len(scheduler) > 6):
        raise ValueError(f"scheduler must be 'local' or tcp://HOST:PORT, got {scheduler!r}")
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise ValueError(DASK_MISSING) from None


class SweepDir:
    """The output directory of one sweep: its manifest and its chunks.

    :meth:`check` validates without writing anything; :meth:`open` creates the directory (or
    clears it, with ``force``) and writes the manifest.
    """

    def __init__(self, path: str | os.PathLike, manifest: dict[str, Any], *, force: bool = False, option: str = "path"):
        self.path = Path(path)
        self.manifest = json.loads(json.dumps(manifest, sort_keys=True))
        self.force = force
        self.option = option
        self.resuming = False

    @property
    def chunk_dir(self) -> Path:
        return self.path / CHUNKS

    def check(self) -> None:
        """Raise ``ValueError`` (naming the option) if the sweep cannot be written here."""
        p, opt = self.path, self.option
        if p.exists() and not p.is_dir():
            raise ValueError(f"{opt}: {str(p)!r} exists and is not a directory")
        parent = p.parent if str(p.parent) else Path(".")
        if not p.exists() and not parent.is_dir():
            raise ValueError(f"{opt}: directory {str(parent)!r} does not exist")
        target = p if p.exists() else parent
        if not os.access(target, os.W_OK | os.X_OK):
            raise ValueError(f"{opt}: directory {str(target)!r} is not writable")
        self.resuming = False
        if not p.exists() or not any(p.iterdir()):
            return
        old = self._read_manifest()
        if old == self.manifest:
            self.resuming = True
            return
        if self.force:
            return
        if old is None:
            raise ValueError(f"{opt}: {str(p)!r} is not empty and holds no sweep; choose another or use force=True")
        diff = _differences(old, self.manifest)
        raise ValueError(f"{opt}: {str(p)!r} holds a sweep with other options ({', '.join(diff)}); use force=True")

    def _read_manifest(self) -> dict | None:
        try:
            return json.loads((self.path / MANIFEST).read_text())
        except (FileNotFoundError, json.JSONDecodeError, UnicodeDecodeError):
            return None

    def open(self, outputs: Iterable[str] = ()) -> None:
        """Create the directory, or with ``force`` remove the earlier sweep's files
        (``sweep.json``, ``chunks/`` and the named ``outputs``); write the manifest."""
        self.check()
        if self.path.exists() and not self.resuming and self.force:
            for name in (MANIFEST, *outputs):
                (self.path / name).unlink(missing_ok=True)
            shutil.rmtree(self.chunk_dir, ignore_errors=True)
        self.chunk_dir.mkdir(parents=True, exist_ok=True)
        for stale in self.chunk_dir.glob(".*.tmp"):  # left by a kill during a write
            stale.unlink(missing_ok=True)
        if not self.resuming:
            text = json.dumps(self.manifest, indent=1, sort_keys=True) + "\n"
            atomic_write(self.path / MANIFEST, lambda fh: fh.write(text))

    def chunk_path(self, i: int) -> Path:
        return self.chunk_dir / f"chunk-{i:05d}.npy"

    def load(self, i: int, rows: int) -> NDArray[np.float64] | None:
        """Chunk ``i`` if it is on disk and complete (else None)."""
        try:
            a = np.load(self.chunk_path(i), allow_pickle=False)
        except (FileNotFoundError, ValueError, OSError):
            return None
        if a.shape != (rows, len(RESULT_COLUMNS)) or a.dtype != np.float64:
            return None
        return a

    def save(self, i: int, a: NDArray[np.float64]) -> None:
        atomic_write(self.chunk_path(i), lambda fh: np.save(fh, a, allow_pickle=False), mode="wb")

    def write_text(self, name: str, text: str) -> None:
        atomic_write(self.path / name, lambda fh: fh.write(text))

    def write_bytes(self, name: str, data: bytes) -> None:
        atomic_write(self.path / name, lambda fh: fh.write(data), mode="wb")


_MISSING = object()


def _differences(old: dict, new: dict) -> list[str]:
    out = []
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k, _MISSING), new.get(k, _MISSING)
        if isinstance(a, dict) and isinstance(b, dict):
            out += [f"{k2}" for k2 in sorted(set(a) | set(b)) if a.get(k2, _MISSING) != b.get(k2, _MISSING)]
        elif a != b:
            out.append(k)
    return out


@renamed_keywords(out="out_dir", show_progress="progress")
def execute(
    rs: RunSet,
    *,
    out_dir: SweepDir | None = None,
    chunk_size: int = DEFAULT_CHUNK,
    scheduler: str | None = None,
    progress: bool = True,
    desc: str = "sweep",
) -> NDArray[np.float64]:
    """Every run of ``rs``: an array ``(N, len(RESULT_COLUMNS))``, chunks read from / written to ``out_dir``
    (``out=`` and ``show_progress=`` are deprecated names of ``out_dir=`` and ``progress=``)."""
    bounds = chunk_bounds(len(rs), chunk_size)
    check_scheduler(scheduler)
    parts: dict[int, NDArray] = {}
    if out_dir is not None:
        for i, (lo, hi) in enumerate(bounds):
            a = out_dir.load(i, hi - lo)
            if a is not None:
                parts[i] = a
    todo = [i for i in range(len(bounds)) if i not in parts]

    def done(i: int, a: NDArray) -> None:
        parts[i] = a
        if out_dir is not None:
            out_dir.save(i, a)

    if todo:
        if scheduler is None:
            for i in progress_bar(todo, total=len(todo), desc=desc, enabled=progress):
                done(i, run_chunk(rs, *bounds[i]))
        else:
            _run_dask(rs, bounds, todo, scheduler, done, progress, desc)
    return np.vstack([parts[i] for i in range(len(bounds))])


def connect(scheduler, *, timeout: float = 30):
    """``(client, close)``: a ``distributed.Client`` for ``scheduler`` (``"local"``: a LocalCluster of
    one worker process; ``"tcp://HOST:PORT"``: that scheduler, waiting at most ``timeout`` s for it)
    and the function that closes it (and its cluster).  A Client of the caller's is returned as it is,
    with a ``close`` that does nothing.  Raises ``OSError`` when the scheduler cannot be reached."""
    from distributed import Client, LocalCluster

    if not isinstance(scheduler, str):  # a Client of the caller's: used, not closed
        return scheduler, lambda: None
    cluster = None
    if scheduler == "local":
        cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout=timeout)

    def close() -> None:
        client.close()
        if cluster is not None:
            cluster.close()

    return client, close


def _run_dask(rs, bounds, todo, scheduler, done, show_progress, desc) -> None:
    client, close = connect(scheduler)
    try:
        _submit_all(client, rs, bounds, todo, done, show_progress, desc)
    finally:
        close()


def _submit_all(client, rs, bounds, todo, done, show_progress, desc) -> None:
    from distributed import as_completed

    rs_f = client.scatter(rs, broadcast=True)
    futures = {client.submit(run_chunk, rs_f, *bounds[i], pure=False): i for i in todo}
    for fut in progress_bar(as_completed(futures), total=len(futures), desc=desc, enabled=show_progress):
        done(futures[fut], fut.result())
