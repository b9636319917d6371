"""Shared CLI machinery: one-line errors with exit code 2, NAME=VALUE parsing, path checks.

``atomic_write`` and ``progress`` live in the library (:mod:`dipc.io`, :mod:`dipc.progress`) and
are re-exported here for the commands."""

from __future__ import annotations

import argparse
import math
import os
import re
from pathlib import Path

from ..config import ConfigError, check_path_text
from ..io import atomic_write as atomic_write
from ..progress import progress as progress

__all__ = [
    "CLIError",
    "Parser",
    "parse_assignments",
    "atomic_write",
    "check_output_path",
    "path_arg",
    "finite_float",
    "positive_float",
    "positive_int",
    "nonnegative_int",
    "progress",
]

EXIT_USAGE = 2


class CLIError(Exception):
    """Bad input from the user: printed as one line on stderr, exit code 2."""


#: What argparse takes for a value, not an option, when it starts with '-': a negative number or a
#: comma list that starts with one (``--phi1-range -0.5,0.5``, ``--noise-std -1,...`` to be refused).
_NEGATIVE_VALUE = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(,.*)?$")


class Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr and exit code 2, and which takes a value
    such as ``-0.5,0.5`` after an option as that option's value (argparse alone only knows plain
    negative numbers; dipc has no option that looks like a number)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_VALUE

    def error(self, message: str):  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def parse_assignments(items: list[str] | None, option: str) -> dict[str, str]:
    """``["a=1", "b=2"]`` -> ``{"a": "1", "b": "2"}``; malformed items raise CLIError."""
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise CLIError(f"{option} expects NAME=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        key = key.strip()
        if not key:
            raise CLIError(f"{option} expects NAME=VALUE, got {item!r}")
        out[key] = value.strip()
    return out


def finite_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


def positive_float(text: str) -> float:
    v = finite_float(text)
    if v <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def _int_at_least(text: str, low: int, what: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a {what} integer, got {text!r}") from None
    if v < low:
        raise argparse.ArgumentTypeError(f"expected a {what} integer, got {text!r}")
    return v


def positive_int(text: str) -> int:
    return _int_at_least(text, 1, "positive")


def nonnegative_int(text: str) -> int:
    return _int_at_least(text, 0, "non-negative")


def path_arg(option: str):
    """An argparse ``type=`` for a path option: refuses an empty, NUL-holding or over-long path
    (:func:`dipc.config.check_path_text`) at parse time."""

    def parse(text: str) -> str:
        try:
            return check_path_text(text, option)
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(str(exc).removeprefix(f"{option}: ")) from None

    parse.__name__ = "path"
    return parse


def check_path(path: str | os.PathLike, option: str) -> str:
    """:func:`dipc.config.check_path_text` as a CLIError."""
    try:
        return check_path_text(path, option)
    except ConfigError as exc:
        raise CLIError(str(exc)) from None


def check_output_path(
    path: str | os.PathLike, option: str = "--output", suffixes: tuple[str, ...] | None = None
) -> Path:
    """Validate an output file path before any work: not empty nor over-long, known suffix,
    writable existing directory."""
    p = Path(check_path(path, option))
    if suffixes is not None and p.suffix.lower() not in suffixes:
        raise CLIError(f"{option} must end in {' or '.join(suffixes)}, got {str(p)!r}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise CLIError(f"{option}: directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise CLIError(f"{option}: directory {str(parent)!r} is not writable")
    try:
        is_dir = p.is_dir()
    except OSError as exc:
        raise CLIError(f"{option}: cannot use {str(p)!r} ({exc.strerror or exc})") from None
    if is_dir:
        raise CLIError(f"{option}: {str(p)!r} is a directory")
    return p


#: The library's argument names and the flags of the run and sweep options they come from: a library
#: error names its own argument, the command line names the flag.
FLAGS_OF_ARGUMENTS = {
    "t_final": "--t-final",
    "dt": "--dt",
    "substeps": "--substeps",
    "axes": "--axes",
    "shape": "--grid",
    "chunk_size": "--chunk-size",
    "u_max": "--u-max",
    "track_limit": "--track-limit",
    "scheduler": "--scheduler",
}

#: The library's words for an argument inside a message (not at its start) -> the command line's.
CLI_WORDS = {
    "; choose another or use force=True": "; choose another or use --force",
    "); use force=True": "); use --force",
    "(weights=FILE.npz, or layers=)": "(--set weights=FILE.npz, or layers=)",
    "has no default; give it a value": "has no default; give it with --set",
    "its plan (plan=plan.csv of": "its plan (--set plan=plan.csv of",
}


def flag_error(exc: Exception, flags: dict[str, str] | None = None) -> CLIError:
    """A library's ``ValueError`` as the command line's error: a message that starts with an argument's
    name (``"t_final: ..."``, ``"axes needs ..."``) names its flag instead (``flags``, by default
    :data:`FLAGS_OF_ARGUMENTS`; a command whose library call has arguments of its own passes its table),
    and the library's words of :data:`CLI_WORDS` become the command line's."""
    msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
    for words, cli in CLI_WORDS.items():
        msg = msg.replace(words, cli)
    for name, flag in (FLAGS_OF_ARGUMENTS if flags is None else flags).items():
        if msg.startswith((f"{name}:", f"{name} ")):
            return CLIError(flag + msg[len(name) :])
    return CLIError(msg)
