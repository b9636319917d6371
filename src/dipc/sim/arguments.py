"""The run arguments shared by :func:`dipc.simulate`, :func:`dipc.simulate_reference` and
:func:`dipc.simulate_batch`, checked once.

Every check raises ``ValueError`` with a message that names the argument.  Booleans are not
numbers here (``substeps=True`` is an error), and neither are strings (``u_max='5'``).

Bounded runs: before it allocates, a run computes how many floats it will store
(:func:`check_storage`); above :data:`MAX_STORED_FLOATS` it is refused with a message that says
how much it would need and which option reduces it.
"""

from __future__ import annotations

import numbers
import sys
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..controllers.law import Law
from ..model import as_state
from ..params import DIPCParams, check_finite
from ..tasks import check_task, fall_angle

__all__ = [
    "Note",
    "MAX_STORED_FLOATS",
    "MAX_STEPS",
    "check_number",
    "check_horizon",
    "check_count",
    "check_limit",
    "check_seed",
    "check_storage",
    "recorded_samples",
    "BACKENDS",
    "check_backend",
    "FLOATS_PER_SAMPLE",
    "RunArgs",
    "check_run",
    "check_controller",
    "sample_disturbance",
]


class Note(UserWarning):
    """Something a user should know that changes no number: the command line prints it as one
    ``note:`` line (a law that numba cannot compile, run on the numpy path, say)."""


#: The most float64 values one call may store (trajectories and per-sample inputs): 2e8 floats,
#: 1.6 GB.  A run that needs more is refused before it allocates (:func:`check_storage`).
MAX_STORED_FLOATS = 2e8
#: The most control periods of one run (``t_final / dt``): sample indices and times stay exact.
MAX_STEPS = 2**53
#: The values of ``backend``.
BACKENDS = ("auto", "compiled", "numpy")
#: Per stored sample of one run: the state (6), the applied force, the command and the time.
FLOATS_PER_SAMPLE = 9


def check_number(name: str, value) -> float:
    """``value`` as a finite float; bools, strings and other types are errors naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    return check_finite(name, value)


def check_horizon(t_final, dt) -> int:
    """The number of control periods ``n = round(t_final / dt)``: both positive and finite,
    ``n >= 1``, ``t_final`` a whole number of ``dt`` and ``n <= MAX_STEPS``."""
    for name, v in (("t_final", t_final), ("dt", dt)):
        if not check_number(name, v) > 0:
            raise ValueError(f"{name} must be a positive finite number, got {v!r}")
    ratio = float(t_final) / float(dt)
    if not ratio <= MAX_STEPS:  # also catches an overflow to inf
        raise ValueError(
            f"t_final / dt = {ratio:.3g} control periods is more than one run can take ({MAX_STEPS:.3g}); "
            "shorten t_final or lengthen dt"
        )
    n = int(round(ratio))
    if n < 1:
        raise ValueError(f"t_final ({t_final}) must be at least one control period dt ({dt})")
    if abs(n * dt - t_final) > 1e-9 * max(1.0, t_final):
        raise ValueError(f"t_final ({t_final}) must be a whole number of control periods dt ({dt})")
    return n


def check_count(name: str, value, minimum: int = 1) -> int:
    """An integer ``>= minimum`` (not a bool, not a float)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_limit(name: str, value) -> float | None:
    """``None`` (no limit) or a positive finite number (``u_max``, ``track_limit``)."""
    if value is None:
        return None
    v = check_number(name, value)
    if not v > 0:
        raise ValueError(f"{name} must be a positive finite number or None, got {value!r}")
    return v


def check_seed(value) -> int | None:
    """``None`` or a 64-bit unsigned integer (a run's noise seed)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= value < 2**64:
        raise ValueError(f"seed must be an integer in [0, 2**64), got {value!r}")
    return int(value)


def check_storage(floats: float, hint: str) -> None:
    """Refuse a run that would store more than :data:`MAX_STORED_FLOATS` floats; ``hint`` names
    the options that reduce it."""
    if floats > MAX_STORED_FLOATS:
        raise ValueError(
            f"this run would store {floats:.3g} floats ({floats * 8 / 1e9:.3g} GB), more than the limit of "
            f"{MAX_STORED_FLOATS:.3g} ({MAX_STORED_FLOATS * 8 / 1e9:.3g} GB, dipc.sim.arguments.MAX_STORED_FLOATS); {hint}"
        )


def check_backend(backend, method=None) -> str:
    """The backend from ``backend`` and the deprecated keyword ``method`` (one release)."""
    if method is not None:
        import warnings

        warnings.warn(
            "the keyword method= of dipc.simulate is renamed backend= (method= goes in the next release)",
            DeprecationWarning,
            stacklevel=3,
        )
        if method not in BACKENDS:
            raise ValueError(f"method (now backend) must be 'auto', 'compiled' or 'numpy', got {method!r}")
        if backend not in ("auto", method):
            raise ValueError(f"backend={backend!r} and the deprecated method={method!r} disagree; give backend only")
        backend = method
    if backend not in BACKENDS:
        raise ValueError(f"backend must be 'auto', 'compiled' or 'numpy', got {backend!r}")
    return backend


def recorded_samples(k_last: int, every: int) -> np.ndarray:
    """Indices of the samples a run that ended at sample ``k_last`` stores with ``record_every =
    every``: ``0, every, 2 every, ...`` up to ``k_last``, and ``k_last`` itself (always the last)."""
    idx = np.arange(0, k_last + 1, every)
    return idx if k_last % every == 0 else np.append(idx, k_last)


class RunArgs(NamedTuple):
    """The checked arguments of one run (:func:`check_run`)."""

    params: DIPCParams
    x: NDArray[np.float64]
    n: int
    substeps: int
    record_every: int
    u_max: float | None
    track_limit: float | None
    task: str
    fall_angle: float
    seed: int | None


def check_run(
    params, x0, t_final, dt, *, substeps=1, record_every=1, u_max=None, track_limit=None, task, seed=None
) -> RunArgs:
    """The arguments of one run checked, in this order (the first bad one is the error): the plant
    (``None``: Table 1), the initial state, the horizon (``n`` control periods), ``substeps``,
    ``record_every``, the limits, the task (and so the fall angle) and the seed."""
    params = DIPCParams() if params is None else params
    if not isinstance(params, DIPCParams):
        raise ValueError(f"params must be a DIPCParams, got {type(params).__name__}")
    x = as_state(x0, "x0")
    n = check_horizon(t_final, dt)
    substeps = check_count("substeps", substeps)
    record_every = check_count("record_every", record_every)
    u_max = check_limit("u_max", u_max)
    track_limit = check_limit("track_limit", track_limit)
    task = check_task(task)
    return RunArgs(params, x, n, substeps, record_every, u_max, track_limit, task, fall_angle(task), check_seed(seed))


def check_controller(controller):
    """A controller ``(t, x) -> u`` or ``None``; a :class:`dipc.Law` is its controller with the defaults."""
    if isinstance(controller, Law):
        controller = controller.controller()
    if controller is not None and not callable(controller):
        raise ValueError(f"controller must be callable (t, x) -> u, got {type(controller).__name__}")
    return controller


def sample_disturbance(
    disturbance, t: NDArray[np.float64], seed: int | None = None, dt: float | None = None
) -> NDArray[np.float64]:
    """Disturbance samples at the control instants ``t``: ``None`` -> zeros; an array of ``len(t)``;
    a callable ``d(t)``; or a :class:`dipc.sim.KernelDisturbance`, generated as
    :func:`dipc.simulate_batch` generates it for a run with the same ``seed`` (``dt``: the control
    period, default ``t[1] - t[0]``)."""
    if disturbance is None:
        return np.zeros_like(t)
    inputs = sys.modules.get("dipc.sim.batch_inputs")  # a KernelDisturbance exists only once it is imported
    if inputs is not None and isinstance(disturbance, inputs.KernelDisturbance):
        if seed is None and disturbance.noise_std != 0.0:
            raise ValueError("seed is required for a disturbance with noise_std > 0")
        run_seed = 0 if seed is None else int(seed)
        if dt is None:
            dt = float(t[1] - t[0]) if t.size > 1 else 1.0
        from .. import engine  # noqa: PLC0415  (loaded with dipc.sim.batch_inputs)

        return engine.disturbance_series(disturbance.packed(), run_seed, t.size, float(dt))
    if callable(disturbance):
        d = np.array([float(disturbance(float(tk))) for tk in t])
    else:
        try:
            d = np.asarray(disturbance, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError("disturbance must be None, a callable d(t), samples or a KernelDisturbance") from None
        if d.shape != t.shape:
            raise ValueError(f"disturbance array must have {t.size} samples (one per control period), got {d.size}")
    if not np.all(np.isfinite(d)):
        raise ValueError("disturbance must be finite at every sample")
    return d
