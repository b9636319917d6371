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
    p.add_argument(
        "name", nargs="?", default=None, help="show only this controller (a name, module:attr or file.py:attr)"
    )
    p.set_defaults(handler=run)


def run(args) -> int:
    from ..analysis.linear import closed_loop
    from ..controllers import CONTROLLERS, describe_controller, entry_point_names
    from .common import CLIError

    names = list(CONTROLLERS) + sorted(entry_point_names())
    if args.name is not None:
        names = [args.name]
    np.set_printoptions(precision=5, suppress=False, linewidth=110)
    for name in names:
        try:
            description, rows = describe_controller(name)
        except ValueError as exc:
            raise CLIError(str(exc)) from None
        print(f"{name}: {description}")
        if rows:
            w = max(len(r[0]) for r in rows)
            wd = max(len(r[1]) for r in rows)
            wu = max(len(r[2]) for r in rows)
            for pname, default, unit, desc in rows:
                print(f"  {pname:<{w}}  {default:>{wd}}  {unit:<{wu}}  {desc}")
        else:
            print("  (no parameters)")
        if name == "lqr":
            c = CONTROLLERS["lqr"]()
            print(f"  K (default design)   = {np.array2string(c.K, separator=', ')}")
            print(f"  closed-loop poles    = {np.array2string(closed_loop(c).eigenvalues, separator=', ')}")
        print()
    return 0
