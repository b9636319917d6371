"""The registry of TOML tables: :class:`Table`, :data:`TABLES`, :func:`register_table`.

Declaring a table is one statement::

    register_table(Table.of("realism", "sensor and actuator realism", (Field("tau_u", "float", "s", low=0), ...)))
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .fields import Field

__all__ = ["Table", "TABLES", "register_table", "table_fields"]


@dataclass(frozen=True)
class Table:
    """One TOML table: its name, what it is for, and its fields (``fields(raw)`` may depend on the
    table's own content, e.g. ``[controller]`` on its ``name``).

    How the run commands use it (``dipc.cli.options``): with ``kwargs=True`` each field with a
    ``flag`` becomes a command-line option and each value a keyword argument of
    :func:`dipc.simulate` of the same name (``[simulation]``); with ``kwarg="name"`` the fields get
    their flags too and the values set (flag or file) become one object ``build(values)`` passed as
    ``simulate(name=...)`` (e.g. ``[realism]``: ``kwarg="realism", build=lambda v: Realism(**v)``).
    """

    name: str
    doc: str
    fields: Callable[[Mapping[str, Any]], tuple[Field, ...]]
    kwargs: bool = False
    kwarg: str | None = None
    build: Callable[[dict[str, Any]], Any] | None = None

    @property
    def has_flags(self) -> bool:
        return self.kwargs or self.kwarg is not None

    @classmethod
    def of(
        cls,
        name: str,
        doc: str,
        fields: tuple[Field, ...],
        kwargs: bool = False,
        kwarg: str | None = None,
        build: Callable[[dict[str, Any]], Any] | None = None,
    ) -> Table:
        """A table with a fixed set of fields."""
        return cls(name, doc, lambda _raw: fields, kwargs, kwarg, build)


TABLES: dict[str, Table] = {}


def register_table(table: Table) -> Table:
    """Declare a table (its name must be new)."""
    if table.name in TABLES:
        raise ValueError(f"table [{table.name}] is already declared")
    TABLES[table.name] = table
    return table


def table_fields(name: str, raw: Mapping[str, Any] | None = None) -> dict[str, Field]:
    """The fields of table ``name`` (for ``raw`` content, where they depend on it)."""
    return {f.name: f for f in TABLES[name].fields(raw or {})}
