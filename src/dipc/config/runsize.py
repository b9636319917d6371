"""The bounds on a run's size, checked before anything is allocated.

:func:`run_size` tells how many control periods, RK4 steps, stored samples and bytes a run needs;
:func:`check_run_size` refuses one above :data:`MAX_RUN_BYTES` or :data:`MAX_RUN_STEPS` with a
message saying how much it would need and which setting reduces it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from ..sim.arguments import MAX_STORED_FLOATS
from .fields import ConfigError

__all__ = [
    "RunSize",
    "run_size",
    "check_run_size",
    "periods_of",
    "MAX_RUN_BYTES",
    "MAX_RUN_STEPS",
    "BYTES_PER_SAMPLE",
    "BYTES_PER_PERIOD",
]

#: Largest memory a single run may store [bytes]: :data:`dipc.sim.arguments.MAX_STORED_FLOATS` floats,
#: the limit :func:`dipc.simulate` enforces itself (here checked first, to name the option).
MAX_RUN_BYTES = int(MAX_STORED_FLOATS) * 8
#: Most RK4 steps a single run may take (about two minutes on the compiled path at ~50 ns/step).
MAX_RUN_STEPS = 2_000_000_000
#: Stored per recorded sample: state (6), force, command, time [8-byte floats] (as in dipc.simulate).
BYTES_PER_SAMPLE = 9 * 8
#: Stored per control period whatever is recorded, when the run has a disturbance array (one sample
#: per period).  (The time grid and the stored arrays are assumed to be those of the recorded
#: samples only, as with ``simulate(record_every=K)``.)
BYTES_PER_PERIOD = 8


@dataclass(frozen=True)
class RunSize:
    """What a run needs (floats: a run may be too big for an int): ``periods`` control periods,
    ``steps`` RK4 steps, ``samples`` stored samples, ``bytes`` of memory."""

    periods: float
    steps: float
    samples: float
    bytes: float


def run_size(t_final: float, dt: float, substeps: int = 1, record_every: int = 1, disturbance: bool = False) -> RunSize:
    """The size of a run, computed in floating point (no overflow for any finite input);
    ``disturbance``: the run is given a disturbance array (one sample per period)."""
    periods = float(t_final) / float(dt)
    periods = float(round(periods)) if periods < 1e18 else periods
    if periods < 1e18:
        n = int(periods)
        samples = float(min(n // record_every + 2, n + 1))
    else:
        samples = periods / record_every
    per_period = periods * BYTES_PER_PERIOD if disturbance else 0.0
    return RunSize(periods, periods * substeps, samples, samples * BYTES_PER_SAMPLE + per_period)


def _human(n: float) -> str:
    if not math.isfinite(n) or n >= 1e30:
        return "more than 1e30 bytes"
    for unit, size in (("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


class _Where:
    """Where each run setting came from: ``labels[name]`` (a flag or ``file: [table] key``) and
    which of them the user gave; the culprit of a refusal is the first given, else the first."""

    def __init__(self, labels: Mapping[str, str] | None, given) -> None:
        self.labels = dict(labels or {})
        self.given = set(given or ())

    def label(self, name: str) -> str:
        return self.labels.get(name, name)

    def culprit(self, *names: str) -> str:
        return self.label(next((n for n in names if n in self.given), names[0]))


def periods_of(t_final: float, dt: float, labels: Mapping[str, str] | None = None, given=()) -> int:
    """Control periods in ``t_final``: at least one, a whole number, at most 1e18 (else a
    :class:`ConfigError` naming the setting: ``labels`` maps ``t_final``/``dt`` to a flag or a
    ``file: [table] key``, ``given`` lists those the user set)."""
    w = _Where(labels, given)
    periods = float(t_final) / float(dt)
    if not periods <= 1e18:
        raise ConfigError(
            f"{w.culprit('t_final', 'dt')}: t_final {t_final:g} s / dt {dt:g} s is {periods:.3g} control periods; "
            f"the limit is {MAX_RUN_STEPS:.3g} RK4 steps"
        )
    n = int(round(periods))
    if n < 1:
        raise ConfigError(f"{w.culprit('t_final', 'dt')}: t_final {t_final:g} s is shorter than dt {dt:g} s")
    if abs(n * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise ConfigError(
            f"{w.culprit('t_final', 'dt')}: t_final {t_final:g} s is not a whole number of control periods dt {dt:g} s"
        )
    return n


def check_run_size(
    t_final: float,
    dt: float,
    substeps: int = 1,
    record_every: int = 1,
    labels: Mapping[str, str] | None = None,
    given=(),
    disturbance: bool = False,
) -> RunSize:
    """:func:`run_size`, refused with a :class:`ConfigError` unless :func:`periods_of` accepts it
    and it stays within :data:`MAX_RUN_STEPS` and :data:`MAX_RUN_BYTES`.  ``labels`` maps each
    setting (``t_final``, ``dt``, ``substeps``, ``record_every``) to where it is set (``"--t-final"``,
    ``"run.toml: [simulation] dt"``), ``given`` lists those the user set; the message names the
    setting and says how much the run would need and what reduces it."""
    w = _Where(labels, given)
    periods_of(t_final, dt, labels, given)
    size = run_size(t_final, dt, substeps, record_every, disturbance)
    if size.steps > MAX_RUN_STEPS:
        who = w.culprit("substeps", "t_final", "dt") if substeps > 1 else w.culprit("t_final", "dt")
        raise ConfigError(
            f"{who}: the run would take {size.steps:.3g} RK4 steps ({size.periods:.3g} control periods x "
            f"{substeps} substeps); the limit is {MAX_RUN_STEPS:.3g}: shorten t_final, raise dt or lower substeps"
        )
    if size.bytes > MAX_RUN_BYTES:
        room = MAX_RUN_BYTES - (size.periods * BYTES_PER_PERIOD if disturbance else 0.0)
        if room > 4 * BYTES_PER_SAMPLE:
            k = math.ceil(size.periods / (room / BYTES_PER_SAMPLE - 2))
            hint = f"store every K-th sample with {w.label('record_every')} {k} (or more)"
        else:
            hint = "shorten t_final or raise dt"
        raise ConfigError(
            f"{w.culprit('t_final', 'dt', 'record_every')}: the run would store {size.samples:.4g} samples "
            f"({_human(size.bytes)}); the limit is {_human(MAX_RUN_BYTES)}: {hint}"
        )
    return size
