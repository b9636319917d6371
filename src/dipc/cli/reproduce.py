"""``dipc reproduce``: the paper's figures, Table 2 and the claims check, in one folder."""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from .common import CLIError, check_path, nonnegative_int, path_arg


def register(sub) -> None:
    p = sub.add_parser(
        "reproduce",
        help="reproduce the paper's figures, Table 2 and check its claims",
        description="Run every study of the paper's sections 4-6 (nominal run, mass variations, initial "
        "conditions, actuator disturbance, Table 2 with its sensitivity) and write, in one folder, the "
        "figures (fig03_cart.png ... fig15_dist_phi2.png), metrics.csv, table2.csv/.md, claims.md and "
        "report.md/report.html.  See docs/reproduction.md.",
        epilog="Example: dipc reproduce --out results   (a few seconds once the compile cache exists)",
    )
    p.add_argument(
        "--out",
        default="results",
        metavar="DIR",
        type=path_arg("--out"),
        help="output folder, created if missing (default results/)",
    )
    p.add_argument("--quick", action="store_true", help="short horizon and reduced case sets (for tests)")
    p.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the random disturbance (default 0)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(handler=run)


def check_out_dir(path: str) -> Path:
    """Validate ``--out`` before any work: create it; refuse a file or an unwritable place."""
    p = Path(check_path(path, "--out"))
    if p.exists() and not p.is_dir():
        raise CLIError(f"--out: {str(p)!r} exists and is not a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CLIError(f"--out: cannot create {str(p)!r} ({exc.strerror or exc})") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise CLIError(f"--out: directory {str(p)!r} is not writable")
    return p


def run(args: argparse.Namespace) -> int:
    from ..reproduce import run_reproduction
    from ..reproduce.claims import VERDICTS

    out = check_out_dir(args.out)
    t0 = time.perf_counter()
    try:
        ctx = run_reproduction(out, quick=args.quick, seed=args.seed, progress=not args.no_progress)
    except PermissionError as exc:
        raise CLIError(f"--out: cannot write in {str(out)!r} ({exc.strerror or exc})") from None
    claims = ctx["claims"]
    counts = ", ".join(f"{sum(c.verdict == v for c in claims)} {v}" for v in VERDICTS)
    print(
        f"dipc reproduce: {len(ctx['runs'])} runs, {len(ctx['files'])} files in {out}/ "
        f"({time.perf_counter() - t0:.1f} s); claims: {counts}",
        file=sys.stdout,
    )
    return 0
