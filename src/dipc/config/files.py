"""Reading a ``--config`` TOML file: the checks of a path the user gives, decoding, and the
validation of every table and key against :data:`dipc.config.TABLES`."""

from __future__ import annotations

import os
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .fields import ConfigError, describe_value
from .schema import TABLES, table_fields

__all__ = ["NAME_MAX", "PATH_MAX", "check_path_text", "read_toml", "validate", "load_config"]

#: Longest file name (one path component) and path accepted [characters].
NAME_MAX = 255
PATH_MAX = 4096


def check_path_text(text: Any, option: str) -> str:
    """A path given by the user: not empty, no NUL, each name at most :data:`NAME_MAX` and the
    whole at most :data:`PATH_MAX` characters (before the filesystem is asked anything)."""
    s = os.fspath(text) if isinstance(text, os.PathLike) else text
    if not isinstance(s, str):
        raise ConfigError(f"{option}: expected a path, got {describe_value(s)}")
    if s.strip() == "":
        raise ConfigError(f"{option}: the path must not be empty")
    if "\0" in s:
        raise ConfigError(f"{option}: the path contains a NUL character")
    if len(s) > PATH_MAX:
        raise ConfigError(f"{option}: the path is too long ({len(s)} characters; the limit is {PATH_MAX})")
    longest = max(Path(s).parts, key=len, default="")
    if len(longest.encode("utf-8", "surrogateescape")) > NAME_MAX:
        raise ConfigError(
            f"{option}: file name too long ({len(longest)} characters; the limit is {NAME_MAX}): {longest[:40]}..."
        )
    return s


def read_toml(path: str | os.PathLike, option: str = "path") -> dict[str, Any]:
    """Decode a TOML file; every error names ``option`` and the file."""
    s = check_path_text(path, option)
    p = Path(s)
    if not p.exists():
        raise ConfigError(f"{option}: no such file {s!r}")
    if not p.is_file():
        raise ConfigError(f"{option}: {s!r} is not a file")
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ConfigError(f"{option}: cannot read {s!r} ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{option}: {s}: not UTF-8 text (byte {exc.start}); a TOML file is UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{option}: {s}: not valid TOML ({exc})") from None


def validate(doc: Mapping[str, Any], source: str) -> dict[str, dict[str, Any]]:
    """Check every table and key of a decoded document against :data:`TABLES`; returns the values
    as the fields' types.  ``source`` (the file name) starts every message."""
    out: dict[str, dict[str, Any]] = {}
    for tname, raw in doc.items():
        if tname not in TABLES:
            raise ConfigError(f"{source}: [{tname}]: unknown table; valid: {', '.join(TABLES)}")
        if not isinstance(raw, dict):
            raise ConfigError(f"{source}: {tname}: expected a table [{tname}], got {describe_value(raw)}")
        fields = table_fields(tname, raw)
        values = {}
        for key, value in raw.items():
            where = f"{source}: [{tname}] {key}"
            if key not in fields:
                raise ConfigError(f"{where}: unknown key; valid: {', '.join(fields)}")
            values[key] = fields[key].check(value, where)
        out[tname] = values
    return out


def load_config(path: str | os.PathLike, option: str = "path") -> dict[str, dict[str, Any]]:
    """:func:`read_toml` then :func:`validate` (messages start with the file name)."""
    return validate(read_toml(path, option), str(path))
