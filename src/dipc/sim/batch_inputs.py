"""The per-run inputs of :func:`dipc.simulate_batch`: each argument's documented forms, checked.

Every per-run argument is either shared (one value) or has one row per run (``N`` rows).  The
forms, each told apart by its type (never guessed from a shape):

==============  ===========================================================================
argument        forms
==============  ===========================================================================
controllers     a controller with a law (dipc's own, a user's :class:`~dipc.Law` or its
                :class:`~dipc.LawController`) or ``None``; a sequence of ``N`` of them (laws
                may differ); or :class:`PackedControllers` ``(laws, packed, kinds)``: a law (or
                a tuple of them), parameter vectors (L,) or (N, L), and each run's index into
                the laws (``None`` with one law)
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

import warnings
from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from .. import engine
from ..controllers.law import Law
from ..params import P_RIGID, DIPCParams, check_finite, check_plant_rows, check_positive
from ..realism import Realism
from .arguments import check_horizon, check_number, check_seed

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
    """Controllers as a law and parameter vectors (for gain sweeps without building objects).

    ``laws``: a :class:`dipc.Law` (``dipc.LQR.law``, a user's law) or a tuple of them; ``packed``:
    parameter vectors (L,) or (N, L) in the layout of ``controller.packed()`` (rows shorter than
    ``L`` zero-padded); ``kinds``: each run's index into ``laws`` ((N,) integers), ``None`` with
    one law."""

    laws: Any
    packed: NDArray[np.float64]
    kinds: NDArray[np.int64] | None = None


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
        from ..disturbances import DEFAULTS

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
    """:class:`PackedControllers` of a sequence of controllers (``None`` = no control): their laws
    (each once), their parameter vectors zero-padded to the longest, each run's law index."""
    return _stack([engine.controller_spec(c) for c in controllers])[0]


def _stack(specs) -> tuple[PackedControllers, list[int]]:
    """:func:`stack_controllers` of ``(law, p)`` pairs, and the length of each law's longest ``p``."""
    if not specs:
        raise ValueError("controllers must not be empty")
    laws: list = []
    sizes: list[int] = []
    kinds = np.empty(len(specs), dtype=np.int64)
    for i, (law, cp) in enumerate(specs):
        j = next((m for m, other in enumerate(laws) if other is law), None)
        if j is None:
            laws.append(law)
            sizes.append(0)
            j = len(laws) - 1
        kinds[i] = j
        sizes[j] = max(sizes[j], cp.size)
    cps = np.zeros((len(specs), max(cp.size for _, cp in specs)))
    for i, (_, cp) in enumerate(specs):
        cps[i, : cp.size] = cp
    return PackedControllers(tuple(laws), cps, kinds), sizes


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
    return c is None or isinstance(c, Law) or engine.supports(c) or callable(c)


def _as_controller(c, memo: dict | None = None):
    """A law with its defaults, a plain Python callable as a :class:`~dipc.controllers.PythonController`
    (one per callable in ``memo``, so that runs of the same callable share one law)."""
    from ..controllers import PythonController

    memo = {} if memo is None else memo
    if isinstance(c, Law):
        if id(c) not in memo:
            memo[id(c)] = c.controller()
        return memo[id(c)]
    if c is not None and not engine.supports(c):
        if id(c) not in memo:
            memo[id(c)] = PythonController(c)
        return memo[id(c)]
    return c


#: The laws of the integer kinds of an earlier release (``PackedControllers(kinds, packed)``).
_OLD_KINDS = ("none", "lqr", "dbsmc", "smc")


def controllers_arrays(controllers):
    """``(laws, kinds (R,), packed (R, L))`` of the ``controllers`` argument (R = 1 when shared):
    ``laws`` pairs ``(law, length of its parameter vector)``, ``kinds`` each run's index into them."""
    if _is_controller(controllers) and not isinstance(controllers, (tuple, list)):
        controllers = _as_controller(controllers)
        law, cp = engine.controller_spec(controllers)
        return ((law, cp.size),), np.zeros(1, dtype=np.int64), cp[None].copy()
    if isinstance(controllers, PackedControllers) or (
        isinstance(controllers, tuple) and len(controllers) in (2, 3) and not all(map(_is_controller, controllers))
    ):
        return _packed_arrays(*controllers)
    if isinstance(controllers, (list, tuple)) and controllers:
        if all(map(_is_controller, controllers)):
            memo: dict = {}
            specs = [engine.controller_spec(_as_controller(c, memo)) for c in controllers]
            (laws, cps, kinds), sizes = _stack(specs)
            return tuple(zip(laws, sizes)), kinds, cps
    raise ValueError(
        "controllers must be a controller with a law (dipc's own, a dipc.Law, a LawController) or None, "
        f"a sequence of them, or PackedControllers(laws, packed, kinds); got {type(controllers).__name__}"
    )


def _packed_arrays(laws, packed, kinds=None):
    if isinstance(laws, Law):
        laws = (laws,)
    elif not (isinstance(laws, (tuple, list)) and laws and all(isinstance(a, Law) for a in laws)):
        laws, kinds = _old_kinds(laws)
    laws = tuple(laws)
    cps = np.asarray(packed, dtype=np.float64)
    cps = cps[None] if cps.ndim == 1 else cps
    if cps.ndim != 2:
        raise ValueError(f"controllers: PackedControllers.packed must have shape (L,) or (N, L), got {cps.shape}")
    if kinds is None:
        if len(laws) != 1:
            raise ValueError("controllers: PackedControllers.kinds is required with more than one law")
        kinds = np.zeros(1, dtype=np.int64)
    kinds = np.atleast_1d(np.asarray(kinds))
    if kinds.ndim != 1 or kinds.dtype.kind not in "iu" or np.any(kinds < 0) or np.any(kinds >= len(laws)):
        raise ValueError(f"controllers: PackedControllers.kinds must be (N,) integers in [0, {len(laws)})")
    for law in laws:
        if cps.shape[1] < law.size:
            raise ValueError(
                f"controllers: parameter vectors of length {cps.shape[1]} are shorter than law {law.name!r} needs ({law.size})"
            )
    if cps.shape[0] != kinds.shape[0] and 1 not in (cps.shape[0], kinds.shape[0]):
        raise ValueError("controllers: kinds and packed disagree on N")
    # a law without a declared length (an MLP's weights, a swing-up's plan) takes the vectors' width
    pairs = tuple((law, law.size or cps.shape[1]) for law in laws)
    return pairs, np.ascontiguousarray(kinds.astype(np.int64)), np.ascontiguousarray(cps)


def _old_kinds(kinds):
    """The laws and indices of an earlier release's integer kinds (0 none, 1 LQR, 2 DB-SMC, 3 SMC)."""
    from ..controllers import CONTROLLERS

    arr = np.atleast_1d(np.asarray(kinds))
    if arr.ndim != 1 or arr.dtype.kind not in "iu" or np.any(arr < 0) or np.any(arr >= len(_OLD_KINDS)):
        raise ValueError("controllers: PackedControllers.laws must be a dipc.Law or a tuple of them")
    warnings.warn(
        "PackedControllers(kinds, packed) with integer kinds is deprecated: give the law, "
        "PackedControllers(dipc.LQR.law, packed) (or laws and kinds)",
        DeprecationWarning,
        stacklevel=4,
    )
    return tuple(CONTROLLERS[name].law for name in _OLD_KINDS), arr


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
