"""The task rules of the Gymnasium envs, one scalar definition for the single and the vector env.

The reward terms, the observation of a task and the success test are plain Python that numba can
compile (``register_jitable``): :class:`dipc.gym.DIPCEnv` calls them from Python, the compiled step
of :class:`dipc.gym.DIPCVectorEnv` compiles the same source, so both give the same numbers (tested
bit for bit).  The physics is not here: both envs step :mod:`dipc.kernels` (the RK4 step, the
actuator, the sensor).

Tasks (:data:`dipc.tasks.TASKS`, by code :data:`TASK_CODES`):

``balance``
    The episode ends (``terminated``) when a link is beyond ``pi/2`` from upright, the cart leaves
    the track or the state is non-finite.  ``angle = -w_angle (phi1^2 + phi2^2)`` on the state
    clipped to the observation box.
``swingup``
    No fall check (the links swing through the bottom); the episode ends only at the track's edge or
    on a non-finite state.  ``angle = -w_angle (2 - cos phi1 - cos phi2) / 4``: ``-w_angle`` hanging,
    0 upright, so a hanging pendulum with the default weights earns ``alive - w_angle = 0`` a step,
    and leaving the track never pays.  The observed angles are taken to ``(-pi, pi]``
    (:func:`wrap`), so they stay inside the observation box however often the links turn over.

The other terms are the same for both tasks: ``alive = w_alive`` on a step that does not end the
episode (0 on the terminal step), ``position = -w_position (x0 / track)^2``, ``effort = -w_effort
action^2``; the reward is ``alive + angle + position + effort``.  ``success`` (``info["is_success"]``)
is "upright at rest": both angles, taken to ``(-pi, pi]``, within :data:`SUCCESS_ANGLE` of upright
and every velocity within :data:`SUCCESS_SPEED`.
"""

from __future__ import annotations

import math

from numba.extending import register_jitable

from ..tables import DEFAULT_BANDS

__all__ = [
    "TASK_CODES",
    "SUCCESS_ANGLE",
    "SUCCESS_SPEED",
    "wrap",
    "observed",
    "reward_terms",
    "success",
]

#: The integer code of each task in the compiled step.
TASK_CODES: dict[str, int] = {"balance": 0, "swingup": 1}
#: "Upright" for :func:`success` [rad]: the settling band of the angles (:data:`dipc.tables.DEFAULT_BANDS`).
SUCCESS_ANGLE = DEFAULT_BANDS["phi1"]
#: "At rest" for :func:`success`: the largest speed of the cart [m/s] and of each link [rad/s].
SUCCESS_SPEED = 0.1

_TWO_PI = 2.0 * math.pi


@register_jitable
def wrap(a):
    """The angle ``a`` taken to ``(-pi, pi]`` (``a`` itself when it is there already)."""
    if a > math.pi or a <= -math.pi:
        return math.pi - ((math.pi - a) % _TWO_PI)
    return a


@register_jitable
def observed(y, task):
    """What the agent sees of the state or measurement ``y`` (a 6-sequence) under ``task`` (a code of
    :data:`TASK_CODES`): ``y`` itself for ``balance``, its angles wrapped for ``swingup``."""
    if task == 1:
        return y[0], y[1], wrap(y[2]), y[3], wrap(y[4]), y[5]
    return y[0], y[1], y[2], y[3], y[4], y[5]


@register_jitable
def _clip(v, lo, hi):
    if v != v:  # NaN counts as the upper bound
        v = math.inf
    return min(max(v, lo), hi)


@register_jitable
def reward_terms(x, action, terminated, task, w, track, high):
    """``(alive, angle, position, effort)`` of the step that reached the true state ``x``.

    ``w``: the weights ``(alive, angle, position, effort)``; ``track``: the track half-length
    (``<= 0``: none, the position term is then ``-w x0^2``); ``high``: the observation box's upper
    bounds (the box is symmetric), inside which the state is taken for the balance terms.
    """
    alive = 0.0 if terminated else w[0]
    x0 = _clip(x[0], -high[0], high[0])
    if track > 0.0:
        x0 = x0 / track
    if task == 1:
        c = math.cos(x[2]) + math.cos(x[4])
        if not math.isfinite(c):
            c = -2.0
        angle = -w[1] * ((2.0 - c) * 0.25)
    else:
        p1 = _clip(x[2], -high[2], high[2])
        p2 = _clip(x[4], -high[4], high[4])
        angle = -w[1] * (p1 * p1 + p2 * p2)
    return alive, angle, -w[2] * (x0 * x0), -w[3] * (action * action)


@register_jitable
def success(x):
    """True when ``x`` is upright at rest: both angles (taken to ``(-pi, pi]``) within
    :data:`SUCCESS_ANGLE` and the three speeds within :data:`SUCCESS_SPEED`."""
    return (
        abs(wrap(x[2])) <= SUCCESS_ANGLE
        and abs(wrap(x[4])) <= SUCCESS_ANGLE
        and abs(x[1]) <= SUCCESS_SPEED
        and abs(x[3]) <= SUCCESS_SPEED
        and abs(x[5]) <= SUCCESS_SPEED
    )
