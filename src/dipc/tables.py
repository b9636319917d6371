"""The tables of dipc, each defined once: state names, the paper's initial state, run status
codes, metric names and the default settling bands.

Everything else (the numpy path, the compiled engine, the batch lanes, the analysis, the
reproduction, the CLI and the tests) imports these names from here.  This module imports
nothing of dipc, so every layer may use it.
"""

from __future__ import annotations

import enum
import math

import numpy as np

__all__ = [
    "STATE_NAMES",
    "STATE_UNITS",
    "STATE_INDEX",
    "PAPER_X0",
    "paper_x0",
    "Status",
    "STATUS_NAMES",
    "SIGNALS",
    "SIGNAL_METRICS",
    "FORCE_METRICS",
    "DEFAULT_BANDS",
    "metric_names",
    "FALL_ANGLE",
]

# ---- the state -------------------------------------------------------------------------------

#: State order everywhere (paper eq. 9): cart position and velocity, then the two absolute angles
#: from upright (positive towards +x) and their rates.
STATE_NAMES: tuple[str, ...] = ("x0", "x0_dot", "phi1", "phi1_dot", "phi2", "phi2_dot")
#: Unit of each state component, in :data:`STATE_NAMES` order.
STATE_UNITS: tuple[str, ...] = ("m", "m/s", "rad", "rad/s", "rad", "rad/s")
#: Index of each state component by name.
STATE_INDEX: dict[str, int] = {name: i for i, name in enumerate(STATE_NAMES)}

#: The initial state of the paper's section 4: ``x0 = 0``, ``phi1 = pi/12``, ``phi2 = 0.1``, at rest.
PAPER_X0: tuple[float, ...] = (0.0, 0.0, math.pi / 12, 0.0, 0.1, 0.0)


def paper_x0() -> np.ndarray:
    """A fresh (writable) array of :data:`PAPER_X0`."""
    return np.array(PAPER_X0, dtype=np.float64)


# ---- run status ------------------------------------------------------------------------------

#: A pendulum beyond this angle from upright [rad] counts as fallen.
FALL_ANGLE = math.pi / 2


class Status(enum.IntEnum):
    """How a run ended; the integer is the code the kernels return.

    ``name`` of the JSON ``status`` field is :attr:`label` (``ok``, ``fell`` or ``diverged``, the
    values of the earlier releases); :attr:`reason` tells a pendulum that fell from a cart that
    left the track.
    """

    OK = 0
    FELL = 1  # a pendulum beyond FALL_ANGLE
    LEFT_TRACK = 2  # the cart beyond the track limit
    DIVERGED = 3  # a non-finite state

    @property
    def label(self) -> str:
        """The run's JSON ``status``: ``"ok"``, ``"fell"`` (either kind of fall) or ``"diverged"``."""
        return _LABELS[self]

    @property
    def reason(self) -> str:
        """A machine-readable reason: ``"completed"``, ``"pendulum_fell"``, ``"left_track"``, ``"diverged"``."""
        return _REASONS[self]

    @property
    def message(self) -> str:
        """One human-readable sentence."""
        return _MESSAGES[self]


_LABELS = {Status.OK: "ok", Status.FELL: "fell", Status.LEFT_TRACK: "fell", Status.DIVERGED: "diverged"}
_REASONS = {
    Status.OK: "completed",
    Status.FELL: "pendulum_fell",
    Status.LEFT_TRACK: "left_track",
    Status.DIVERGED: "diverged",
}
_MESSAGES = {
    Status.OK: "completed",
    Status.FELL: "a pendulum fell beyond pi/2 from upright",
    Status.LEFT_TRACK: "the cart left the track",
    Status.DIVERGED: "state became non-finite",
}

#: JSON ``status`` of each code (index = :class:`Status` value).
STATUS_NAMES: tuple[str, ...] = tuple(s.label for s in Status)

# ---- metrics ---------------------------------------------------------------------------------

#: Signals reported by default (paper Table 2).
SIGNALS: tuple[str, ...] = ("x0", "phi1", "phi2")
#: Per-signal metrics (``docs/metrics.md``), in column order; the column of metric ``m`` of
#: signal ``s`` is ``m_s``.
SIGNAL_METRICS: tuple[str, ...] = ("nmae", "nrmse", "iae", "ise", "itae", "peak", "overshoot", "undershoot", "settling")
#: Force metrics, in column order.
FORCE_METRICS: tuple[str, ...] = ("peak_u", "effort", "chattering")
#: Default settling bands of :data:`SIGNALS` [m, rad, rad].
DEFAULT_BANDS: dict[str, float] = {"x0": 0.01, "phi1": 0.01, "phi2": 0.01}


def metric_names(signals: tuple[str, ...] = SIGNALS) -> list[str]:
    """``metric_signal`` for each signal and metric, then the force metrics (the column order of
    :func:`dipc.analysis.metrics.run_metrics` and of a batch's ``metrics``)."""
    return [f"{m}_{s}" for s in signals for m in SIGNAL_METRICS] + list(FORCE_METRICS)
