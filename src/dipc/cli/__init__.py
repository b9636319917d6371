"""The ``dipc`` command line: a thin layer over the library.

Every subcommand lives in its own module with ``register(subparsers)``.  Exit codes: 0 the command
did its work (also for a run that fell: its status says so), 2 bad input (one line on stderr naming
the option or the file, table and key; nothing written), 1 an internal error (one line asking to
report it; ``DIPC_DEBUG=1`` shows the traceback) or a failure of the machine (out of memory, disk
full).  Numerical warnings of numpy/scipy never reach the terminal as they are: where they matter
they become the one-line error of the option that caused them; otherwise one note line.
"""

from __future__ import annotations

import errno
import os
import sys
import warnings

from ..sim.arguments import Note
from .common import EXIT_USAGE, CLIError, Parser

__all__ = ["main", "EXIT_OK", "EXIT_USAGE", "EXIT_INTERNAL", "BUG_URL"]

EXIT_OK = 0
EXIT_INTERNAL = 1
BUG_URL = "the dipc issue tracker"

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
    "swingup",
    "reproduce",
    "bench",
)
#: OSError numbers that mean the user gave a path that cannot be used (bad input, exit 2).
_PATH_ERRNOS = {errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.EACCES, errno.EPERM, errno.ENAMETOOLONG, errno.EROFS}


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


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _report_warnings(command: str, caught: list) -> None:
    """One line per distinct warning: numerical ones (RuntimeWarning) as a single note."""
    numeric = [w for w in caught if issubclass(w.category, RuntimeWarning)]
    if numeric:
        more = f" (and {len(numeric) - 1} more)" if len(numeric) > 1 else ""
        print(f"dipc {command}: note: numerical warning: {_first_line(numeric[0].message)}{more}", file=sys.stderr)
    seen = set()
    for w in caught:
        msg = _first_line(w.message)
        if not issubclass(w.category, RuntimeWarning) and msg not in seen:
            seen.add(msg)
            what = "note" if issubclass(w.category, Note) else "warning"
            print(f"dipc {command}: {what}: {msg}", file=sys.stderr)


def _run(args) -> int:
    """The command's handler; bad input as exit 2 with one line, warnings as at most a few lines."""
    name = f"dipc {args.command}"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        try:
            code = int(args.handler(args) or 0)
        except CLIError as exc:
            print(f"{name}: error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        except ValueError as exc:  # library validation errors name the argument
            print(f"{name}: error: {_first_line(exc)}", file=sys.stderr)
            return EXIT_USAGE
        except OSError as exc:
            where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
            print(f"{name}: error: cannot use{where}: {exc.strerror or _first_line(exc)}", file=sys.stderr)
            return EXIT_USAGE if exc.errno in _PATH_ERRNOS else EXIT_INTERNAL
        except MemoryError:
            print(f"{name}: error: out of memory", file=sys.stderr)
            return EXIT_INTERNAL
    _report_warnings(args.command, caught)
    return code


def main(argv: list[str] | None = None) -> int:
    """Run ``dipc argv``; returns the exit code (0 done, 2 bad input, 1 internal error)."""
    try:
        parser = build_parser()
        try:
            args, extra = parser.parse_known_args(argv)
        except SystemExit as exc:  # argparse: --help/--version (0) or a usage error (2, one line printed)
            return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_USAGE
        if extra:
            print(f"dipc {args.command}: error: unrecognized arguments: {' '.join(extra)}", file=sys.stderr)
            return EXIT_USAGE
        return _run(args)
    except KeyboardInterrupt:
        print("dipc: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: one line, unless DIPC_DEBUG asks for the traceback
        if os.environ.get("DIPC_DEBUG"):
            raise
        print(
            f"dipc: internal error: {type(exc).__name__}: {_first_line(exc)} -- this is a bug in dipc; please "
            f"report it to {BUG_URL} with the command line (DIPC_DEBUG=1 shows the traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
