"""Progress bars for long work (on stderr, so that stdout stays machine-readable)."""

from __future__ import annotations

import sys

__all__ = ["progress"]


def progress(iterable, *, total: int | None = None, desc: str = "", enabled: bool = True):
    """A tqdm progress bar on stderr (disabled with ``enabled=False``)."""
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=desc, disable=not enabled, file=sys.stderr, leave=False, dynamic_ncols=True)
