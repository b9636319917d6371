"""The per-run inputs of :func:`dipc.simulate_batch`: each argument's documented forms, checked.

Every per-run argument is either shared (one value) or has one row per run (``N`` rows).  The
forms, each told apart by its type (never guessed from a shape):

==============  ===========================================================================
argument        forms
==============  ===========================================================================
controllers     a dipc controller or ``None``; a sequence of ``N`` of them; or packed laws,
                :class:`PackedControllers` ``(kinds, packed)`` (a plain 2-tuple of arrays of
                numbers is the same), ``kinds`` () or (N,), ``packed`` (L,) or (N, L) with
                ``L`` at least the layout length of every kind present
x0s             array (6,) or (N, 6)
params          ``None`` (Table 1); a :class:`~dipc.DIPCParams`; a sequence of ``N`` of them;
                or an array (10,) / (N, 10) of ``DIPCParams.as_array()`` rows, checked as
                :class:`~dipc.DIPCParams` checks its fields (:func:`dipc.params.check_plant_rows`)
realism         ``None``; a :class:`~dipc.Realism`; or a sequence of ``N`` of them
disturbance     ``None``; an array (n,) or (N, n) of samples; a :class:`KernelDisturbance`;
                or a sequence of ``N`` of them
u_max,          ``None``, a positive number or an (N,) array of them
track_limit
seeds           an (N,) (or (1,)) array of non-negative integers
==============  ===========================================================================
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from . import engine, kernels
from .controllers.base import ControllerBase
from .params import P_RIGID, DIPCParams, check_finite, check_plant_rows, check_positive
from .realism import Realism
from .runargs import check_horizon, check_number, check_seed

__all__ = [
    "KernelDisturbance",
    "PackedControllers",
    "derive_seeds",
    "stack_controllers",
    "per_run",
    "controllers_arrays",
    "plants_array",
    "realisms_array",
    "limits_array",
    "disturbance_arrays",
    "seeds_array",
]


class PackedControllers(NamedTuple):
    """Controllers as packed laws: ``kinds`` (``KIND_*``, () or (N,)) and ``packed`` ((L,) or (N, L))
    in the layouts of ``Controller.packed()`` (for gain sweeps without building objects)."""

    kinds: NDArray[np.int64]
    packed: NDArray[np.float64]


@dataclass(frozen=True)
class KernelDisturbance:
    """A disturbance generated inside the kernel: the sum of the enabled terms [N].

    ``sin_amp sin(2 pi sin_freq t + sin_phase)`` (``disturbances.sinusoid``), ``bias`` from
    ``bias_t_on`` (``disturbances.bias``), ``pulse_height`` over ``[pulse_t_on, pulse_t_on +
    pulse_width)`` (``disturbances.pulse``) and white Gaussian noise of std ``noise_std``
    (seeded per run).  A zero amplitude disables a term.
    """

    sin_amp: float = 0.0
    sin_freq: float = 0.0
    sin_phase: float = 0.0
    bias: float = 0.0
    bias_t_on: float = 0.0
    pulse_height: float = 0.0
    pulse_t_on: float = 0.0
    pulse_width: float = 0.0
    noise_std: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            name = f"KernelDisturbance.{f.name}"
            v = getattr(self, f.name)
            if f.name in ("noise_std", "pulse_width"):
                object.__setattr__(self, f.name, check_positive(name, v, allow_zero=True))
            else:
                object.__setattr__(self, f.name, check_finite(name, v))

    @classmethod
    def from_profile(cls, name: str, **params) -> KernelDisturbance:
        """The in-kernel form of a :mod:`dipc.disturbances` profile (its defaults included).

        ``noise`` there is filtered and rescaled over the whole run, which cannot be generated
        sample by sample: use ``KernelDisturbance(noise_std=...)`` (white) or pass the arrays.
        """
        from .disturbances import DEFAULTS

        if name == "noise":
            raise ValueError(
                "disturbance 'noise' (filtered, rescaled) cannot be generated in the kernel; "
                "use KernelDisturbance(noise_std=...) for white noise or pass precomputed arrays"
            )
        if name not in DEFAULTS:
            raise ValueError(f"unknown disturbance {name!r}; choose from sinusoid, bias, pulse")
        p = {**DEFAULTS[name], **params}
        try:
            if name == "sinusoid":
                return cls(
                    sin_amp=p.pop("amplitude"),
                    sin_freq=p.pop("freq"),
                    sin_phase=p.pop("phase", 0.0),
                    **_no_more(p, name),
                )
            if name == "bias":
                return cls(bias=p.pop("value"), bias_t_on=p.pop("t_on"), **_no_more(p, name))
            return cls(
                pulse_height=p.pop("height"), pulse_t_on=p.pop("t_on"), pulse_width=p.pop("width"), **_no_more(p, name)
            )
        except KeyError as exc:
            raise ValueError(f"disturbance {name!r}: missing parameter {exc}") from None

    def packed(self) -> NDArray[np.float64]:
        """The vector of :data:`dipc.engine.DIST_FIELDS`."""
        return np.array([getattr(self, name) for name in engine.DIST_FIELDS], dtype=np.float64)

    def series(self, t_final: float, dt: float = 1e-3, seed: int = 0) -> NDArray[np.float64]:
        """The samples applied to a run with this seed (for ``dipc.simulate(disturbance=...)``)."""
        n = check_horizon(t_final, dt)
        return engine.disturbance_series(self.packed(), int(seed), n, dt)


def _no_more(p: dict, name: str) -> dict:
    if p:
        raise ValueError(f"disturbance {name!r}: unknown parameter(s) {', '.join(sorted(p))}")
    return {}


def derive_seeds(seed: int, n: int) -> NDArray[np.uint64]:
    """Per-run 64-bit seeds: ``numpy.random.SeedSequence(seed).generate_state(n, numpy.uint64)``
    (the first ``k`` of them do not depend on ``n``: run 0's seed is ``derive_seeds(seed, 1)[0]``)."""
    if seed is None:
        raise ValueError("seed must be a non-negative integer, got None")
    return np.random.SeedSequence(check_seed(seed)).generate_state(int(n), np.uint64)


def stack_controllers(controllers) -> PackedControllers:
    """``(kinds (N,), packed (N, L))`` of a sequence of dipc controllers (``None`` = no control);
    shorter packed vectors are zero-padded (each law reads only its own layout)."""
    specs = [engine.controller_spec(c) for c in controllers]
    if not specs:
        raise ValueError("controllers must not be empty")
    width = max(cp.size for _, cp in specs)
    cps = np.zeros((len(specs), width))
    for i, (_, cp) in enumerate(specs):
        cps[i, : cp.size] = cp
    return PackedControllers(np.array([k for k, _ in specs], dtype=np.int64), cps)


def per_run(a, name: str, inner: tuple[int, ...], finite: bool = True) -> NDArray[np.float64]:
    """``a`` of shape ``inner`` (shared) or ``(N,) + inner`` (and finite, unless ``finite=False``);
    returned with a leading run axis (1 when shared), C-contiguous."""
    try:
        a = np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers of shape {inner} or (N, {', '.join(map(str, inner))})") from None
    if a.shape == inner:
        a = a[None]
    elif a.ndim != len(inner) + 1 or a.shape[1:] != inner or a.shape[0] < 1:
        raise ValueError(f"{name} must have shape {inner} or (N, {', '.join(map(str, inner))}), got {a.shape}")
    if finite and not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return np.ascontiguousarray(a)


def _is_controller(c) -> bool:
    return c is None or isinstance(c, ControllerBase)


def _is_numeric_array(a) -> bool:
    if _is_controller(a):
        return False
    try:
        arr = np.asarray(a)
    except (TypeError, ValueError):
        return False
    return arr.dtype.kind in "iuf"


def controllers_arrays(controllers) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """``(kinds (R,), packed (R, L))`` of the ``controllers`` argument (R = 1 when shared)."""
    if _is_controller(controllers):
        kind, cp = engine.controller_spec(controllers)
        return np.array([kind], dtype=np.int64), cp[None].copy()
    if isinstance(controllers, tuple) and len(controllers) == 2 and all(map(_is_numeric_array, controllers)):
        return _packed_arrays(*controllers)
    if isinstance(controllers, (list, tuple)) and controllers and all(map(_is_controller, controllers)):
        return tuple(stack_controllers(controllers))
    raise ValueError(
        "controllers must be a dipc controller or None, a sequence of them, or PackedControllers(kinds, packed); "
        f"got {type(controllers).__name__}"
    )


def _packed_arrays(kinds, packed) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    kinds = np.atleast_1d(np.asarray(kinds))
    if kinds.ndim != 1 or kinds.dtype.kind not in "iu":
        raise ValueError("controllers: PackedControllers.kinds must be an integer kind or an (N,) array of them")
    kinds = kinds.astype(np.int64)
    cps = np.asarray(packed, dtype=np.float64)
    cps = cps[None] if cps.ndim == 1 else cps
    if cps.ndim != 2:
        raise ValueError(f"controllers: PackedControllers.packed must have shape (L,) or (N, L), got {cps.shape}")
    bad = set(kinds.tolist()) - set(kernels.PACKED_LEN)
    if bad:
        raise ValueError(f"controllers: unknown controller kind(s) {sorted(bad)}")
    need = max(kernels.PACKED_LEN[k] for k in set(kinds.tolist()))
    if cps.shape[1] < need:
        raise ValueError(
            f"controllers: packed vectors of length {cps.shape[1]} are shorter than the layout of their laws ({need})"
        )
    if cps.shape[0] != kinds.shape[0] and 1 not in (cps.shape[0], kinds.shape[0]):
        raise ValueError("controllers: kinds and packed disagree on N")
    return np.ascontiguousarray(kinds), np.ascontiguousarray(cps)


def plants_array(params) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
    """Packed rigid-body rows ``(R, P_RIGID)`` of the ``params`` argument, checked, and the
    friction rows ``(R, 6)`` (``None`` when no plant has friction; raw arrays have none)."""
    if params is None:
        params = DIPCParams()
    if isinstance(params, DIPCParams):
        params = [params]
    if isinstance(params, (list, tuple)) and params and all(isinstance(p, DIPCParams) for p in params):
        P = np.ascontiguousarray(np.stack([p.as_array() for p in params]))
        if not any(p.has_friction for p in params):
            return P, None
        return P, np.ascontiguousarray(np.array([p.friction() for p in params], dtype=np.float64))
    if isinstance(params, (list, tuple)) and any(isinstance(p, DIPCParams) for p in params):
        raise ValueError("params: a sequence must hold only DIPCParams")
    a = per_run(params, "params", (P_RIGID,), finite=False)
    check_plant_rows(a, "params")
    return a, None


def realisms_array(realism, dt: float, substeps: int, n: int) -> tuple[NDArray[np.float64] | None, Any]:
    """-> (packed realism (R, RL_LEN) or None when every run is ideal, what the settings record)."""
    if realism is None:
        return None, None
    seq = [realism] if isinstance(realism, Realism) else realism
    if not isinstance(seq, (list, tuple)) or not seq or not all(isinstance(r, Realism) for r in seq):
        raise ValueError("realism must be None, a dipc.Realism or a sequence of N of them")
    if all(r.is_ideal for r in seq):
        return None, None
    rps = np.ascontiguousarray(np.stack([r.packed(dt, substeps, n) for r in seq]))
    return rps, (seq[0].to_dict() if len(seq) == 1 else "per-run")


def limits_array(v, name: str) -> NDArray[np.float64]:
    """``u_max`` / ``track_limit``: ``(1,)`` of -1 for none, else positive finite ``(R,)``."""
    if v is None:
        return np.array([-1.0])
    if np.ndim(v) == 0:
        check_number(name, v)
    try:
        a = np.atleast_1d(np.asarray(v, dtype=np.float64))
    except (TypeError, ValueError):
        a = np.array([np.nan])
    if a.ndim != 1 or not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError(f"{name} must be None, a positive finite number or an (N,) array of them")
    return np.ascontiguousarray(a)


def disturbance_arrays(disturbance, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(samples (R, n) or (1, 0), in-kernel vectors (R, DIST_LEN) or (1, 0))``."""
    none_d = np.empty((1, 0))
    if disturbance is None:
        return none_d, none_d
    if isinstance(disturbance, KernelDisturbance):
        return none_d, disturbance.packed()[None]
    if isinstance(disturbance, (list, tuple)) and disturbance and isinstance(disturbance[0], KernelDisturbance):
        if not all(isinstance(d, KernelDisturbance) for d in disturbance):
            raise ValueError("disturbance: a sequence must hold only KernelDisturbance")
        return none_d, np.ascontiguousarray(np.stack([d.packed() for d in disturbance]))
    try:
        a = np.asarray(disturbance, dtype=np.float64)
    except (TypeError, ValueError):
        a = np.empty((0, 0, 0))
    if a.ndim == 1:
        a = a[None]
    if a.ndim != 2 or a.shape[1] != n:
        raise ValueError(
            f"disturbance must be None, a KernelDisturbance (or N of them), or samples of shape ({n},) or (N, {n}) "
            f"(one per control period), got {np.shape(disturbance) if a.size else type(disturbance).__name__}"
        )
    if not np.all(np.isfinite(a)):
        raise ValueError("disturbance must be finite at every sample")
    return np.ascontiguousarray(a), none_d


def seeds_array(seeds) -> NDArray[np.uint64]:
    """An explicit ``seeds`` argument as ``(R,)`` uint64."""
    a = np.atleast_1d(np.asarray(seeds))
    if a.ndim != 1 or not np.issubdtype(a.dtype, np.integer) or np.any(a < 0):
        raise ValueError("seeds must be a 1-D array of non-negative integers")
    return np.ascontiguousarray(a.astype(np.uint64))
