"""``dipc controllers``: the controllers, their parameters, defaults and units."""

from __future__ import annotations

import numpy as np


def register(sub) -> None:
    p = sub.add_parser(
        "controllers",
        help="list the controllers with their parameters, defaults and units",
        description="List every controller usable with 'dipc simulate --controller NAME' and its "
        "parameters (set them with --set NAME=VALUE). For LQR also the gain K and the "
        "closed-loop poles of the default design.",
    )
    p.add_argument("name", nargs="?", default=None, help="show only this controller")
    p.set_defaults(handler=run)


def run(args) -> int:
    from ..analysis.linear import closed_loop
    from ..controllers import CONTROLLERS
    from .common import CLIError

    names = list(CONTROLLERS)
    if args.name is not None:
        if args.name not in CONTROLLERS:
            raise CLIError(f"unknown controller {args.name!r}; choose from {', '.join(CONTROLLERS)}")
        names = [args.name]
    np.set_printoptions(precision=5, suppress=False, linewidth=110)
    for name in names:
        cls = CONTROLLERS[name]
        print(f"{name}: {cls.description}")
        rows = cls.describe()
        if rows:
            w = max(len(r[0]) for r in rows)
            wd = max(len(r[1]) for r in rows)
            wu = max(len(r[2]) for r in rows)
            for pname, default, unit, desc in rows:
                print(f"  {pname:<{w}}  {default:>{wd}}  {unit:<{wu}}  {desc}")
        else:
            print("  (no parameters)")
        if name == "lqr":
            c = cls()
            print(f"  K (default design)   = {np.array2string(c.K, separator=', ')}")
            print(f"  closed-loop poles    = {np.array2string(closed_loop(c).eigenvalues, separator=', ')}")
        print()
    return 0
