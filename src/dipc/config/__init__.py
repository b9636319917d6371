"""The validation schema of a run's configuration, and the bounds on a run's size.

Every table of a ``--config`` TOML file (``[plant]``, ``[model]``, ``[controller]``,
``[simulation]``, and any table declared later, such as ``[realism]``) is a :class:`Table` of
:class:`Field` s, each with its type, unit and range; the same fields check the command-line flags
that set them (:meth:`Field.parse`), so a value is validated once, the same way, wherever it comes
from.  Errors are :class:`ConfigError` (a ``ValueError``) whose message names where the value came
from: ``run.toml: [plant] mass: unknown key; valid: ...`` or ``--t-final: ...``.

Declaring a table is one statement::

    register_table(Table.of("realism", "sensor and actuator realism", (Field("tau_u", "float", "s", low=0), ...)))

Booleans are not numbers; dates, lists and tables are refused where a number or a string is
expected; unknown tables and keys are errors.

:func:`run_size` tells, before anything is allocated, how many control periods, RK4 steps, stored
samples and bytes a run needs; :func:`check_run_size` refuses one above :data:`MAX_RUN_BYTES` or
:data:`MAX_RUN_STEPS` with a message saying how much it would need and which setting reduces it.

One job a module: :mod:`~dipc.config.fields` (:class:`Field`, :class:`ConfigError`),
:mod:`~dipc.config.schema` (the table registry), :mod:`~dipc.config.run_tables` (the tables every
run reads, declared on import), :mod:`~dipc.config.files` (paths, TOML files, validation) and
:mod:`~dipc.config.runsize` (the run-size checks).
"""

from __future__ import annotations

from ..sim.arguments import BACKENDS  # noqa: F401  (the values of [simulation] backend, as before)
from . import run_tables  # noqa: F401  (declares the built-in tables)
from .fields import ConfigError, Field
from .files import NAME_MAX, PATH_MAX, check_path_text, load_config, read_toml, validate
from .runsize import (
    BYTES_PER_PERIOD,
    BYTES_PER_SAMPLE,
    MAX_RUN_BYTES,
    MAX_RUN_STEPS,
    RunSize,
    check_run_size,
    periods_of,
    run_size,
)
from .schema import TABLES, Table, register_table, table_fields

__all__ = [
    "ConfigError",
    "Field",
    "Table",
    "TABLES",
    "register_table",
    "table_fields",
    "check_path_text",
    "read_toml",
    "validate",
    "load_config",
    "RunSize",
    "run_size",
    "check_run_size",
    "periods_of",
    "MAX_RUN_BYTES",
    "MAX_RUN_STEPS",
    "BYTES_PER_SAMPLE",
    "BYTES_PER_PERIOD",
    "NAME_MAX",
    "PATH_MAX",
]
