"""The ``dipc`` command line: a thin layer over the library.

Every subcommand lives in its own module with ``register(subparsers)``; bad input gives a
one-line message on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import sys

from .common import EXIT_USAGE, CLIError, Parser

__all__ = ["main"]

# modules providing subcommands, in the order shown by --help
_COMMANDS = (
    "simulate",
    "animate",
    "controllers",
    "analyze",
    "roa",
    "montecarlo",
    "benchmark",
    "tune",
    "reproduce",
    "bench",
)


def build_parser() -> Parser:
    from importlib import import_module

    from .. import __version__

    parser = Parser(
        prog="dipc", description="Double inverted pendulum on a cart: simulate, analyse, reproduce the DB-SMC paper."
    )
    parser.add_argument("--version", action="version", version=f"dipc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for name in _COMMANDS:
        try:
            module = import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:
            if exc.name == f"{__name__}.{name}":
                continue  # subcommand not built yet
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
    except SystemExit as exc:  # argparse: --help/--version (0) or a usage error (2, one line printed)
        return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_USAGE
    if extra:
        print(f"dipc {args.command}: error: unrecognized arguments: {' '.join(extra)}", file=sys.stderr)
        return EXIT_USAGE
    try:
        return int(args.handler(args) or 0)
    except CLIError as exc:
        print(f"dipc {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except (ValueError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        # library validation errors name the argument; shown as one line
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"dipc {args.command}: error: {msg}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("dipc: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
