"""The tasks a run can be judged by, each defined once: ``balance`` and ``swingup``.

- ``balance``: the run fails when a pendulum passes :data:`FALL_ANGLE` (pi/2) from upright, the
  cart leaves the track or the state is not finite; success at ``t_final``: the final state inside
  the bands of upright at rest.
- ``swingup``: no fall check (the links swing through the bottom); the run fails when the cart
  leaves the track or the state is not finite; success at ``t_final``: the same bands, each angle
  taken modulo 2 pi to ``[-pi, pi]`` first.

The swing-up starts from :data:`HANGING_X0` (both links down, at rest) by default; the balance
task from the paper's initial state.  The compiled engine, the numpy loop, the batch, the sweeps
and the Gym env take the fall check from :func:`fall_angle` and judge with :func:`wrap_angles`.
This module imports nothing of dipc but :mod:`dipc.tables`, so every layer may use it.
"""

from __future__ import annotations

import math

import numpy as np

from .tables import FALL_ANGLE, STATE_INDEX

__all__ = ["TASKS", "DEFAULT_TASK", "HANGING_X0", "check_task", "fall_angle", "wrap_angles"]

#: The tasks, in the order the command line lists them.
TASKS: tuple[str, ...] = ("balance", "swingup")
#: The task of every run unless told otherwise.
DEFAULT_TASK = "balance"
#: Both links hanging at rest, the cart at 0: ``phi1 = phi2 = pi`` (the swing-up's default start).
HANGING_X0: tuple[float, ...] = (0.0, 0.0, math.pi, 0.0, math.pi, 0.0)

_ANGLES = (STATE_INDEX["phi1"], STATE_INDEX["phi2"])


def check_task(task, name: str = "task") -> str:
    """``task`` if it is one of :data:`TASKS`, else ``ValueError`` naming ``name``."""
    if task not in TASKS:
        raise ValueError(f"{name}: unknown task {task!r}; choose from {', '.join(TASKS)}")
    return task


def fall_angle(task: str) -> float:
    """The angle from upright [rad] beyond which a run of ``task`` has fallen: :data:`FALL_ANGLE`
    for ``balance``, ``inf`` (no fall check) for ``swingup``."""
    return FALL_ANGLE if check_task(task) == "balance" else math.inf


def wrap_angles(x) -> np.ndarray:
    """A copy of the state(s) ``x`` (``(..., 6)``) with ``phi1`` and ``phi2`` taken modulo 2 pi to
    ``[-pi, pi]``; an angle already there is kept bit for bit.

    >>> wrap_angles([0.5, 0.0, 2 * math.pi + 0.01, 0.0, -3 * math.pi, 0.0]).round(3).tolist()
    [0.5, 0.0, 0.01, 0.0, 3.142, 0.0]
    """
    out = np.array(x, dtype=np.float64, copy=True)
    for i in _ANGLES:
        a = out[..., i]
        out[..., i] = np.where(np.abs(a) <= math.pi, a, math.pi - np.mod(math.pi - a, 2 * math.pi))
    return out
