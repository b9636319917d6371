"""What is tuned: each controller's parameters, their bounds and the law's constraints.

A :class:`SearchSpace` maps a point of the unit cube ``[0, 1]^n`` (where CMA-ES searches) to the
physical parameters (linearly, or logarithmically for the gains that span decades) and builds the
controller from them.  Box bounds keep every parameter inside its law's validity (positive gains,
``0 < zu < 1``, negative sliding poles); the constraint that the box cannot express -- the
linearized closed loop on the design model must be stable (for the DB-SMC that is where the
boundary layer ``Delta`` is wide enough, ``dipc analyze`` prints the same eigenvalues) -- is
checked per candidate by :meth:`SearchSpace.violation`; a violating candidate is rejected without
being simulated.

==========  ====================================================================  ============
controller  tuned parameters (bounds; ``log``: searched on a log scale)           fixed
==========  ====================================================================  ============
``dbsmc``   c0 [0.01, 10] log, c1 [0.05, 20] log, c2 [0.5, 50] log,               yd*, g2_min
            c3 [0.01, 50] log, C [0.01, 50] log, Delta [0.1, 50] log,
            Dz1, Dz2 [0.1, 50] log, zu1, zu2 [0.05, 0.99]
``lqr``     Q_x0 .. Q_phi2_dot (the diagonal of Q) [1e-3, 1e4] log,               yd0
            R [1e-5, 1] log
``smc``     p1 .. p5 (sliding poles ``-p_i``) [0.2, 20] log, lam [0.01, 50] log,  den_min, yd0
            eta [0.01, 50] log, phi [0.01, 5] log
==========  ====================================================================  ============

A user's law (:class:`dipc.Law`) is tunable where its declared parameters have ``bounds``: each
such scalar, and each entry ``NAME_i`` of such a vector, is searched on the parameter's ``scale``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..analysis.linear import closed_loop
from ..controllers import LQR, SMC, ControllerBase, LawController
from ..tables import STATE_NAMES

__all__ = ["Param", "SearchSpace", "SPACES", "TUNABLE", "make_space", "parse_bound"]


@dataclass(frozen=True)
class Param:
    """One tuned parameter: ``low <= value <= high``; ``log``: searched on a log scale."""

    name: str
    low: float
    high: float
    log: bool = True
    unit: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"bounds of {self.name} must be finite with low < high, got [{self.low}, {self.high}]")
        if self.log and self.low <= 0:
            raise ValueError(f"bounds of {self.name} must be positive (log scale), got [{self.low}, {self.high}]")

    def to_unit(self, v: float) -> float:
        if self.log:
            return (math.log(v) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        return (v - self.low) / (self.high - self.low)

    def from_unit(self, z: float) -> float:
        z = min(1.0, max(0.0, float(z)))
        if self.log:
            return math.exp(math.log(self.low) + z * (math.log(self.high) - math.log(self.low)))
        return self.low + z * (self.high - self.low)


#: Default search space per controller name (see the module table).
SPACES: dict[str, tuple[Param, ...]] = {
    "dbsmc": (
        Param("c0", 0.01, 10.0, unit="1/s"),
        Param("c1", 0.05, 20.0, unit="1/s"),
        Param("c2", 0.5, 50.0, unit="1/s"),
        Param("c3", 0.01, 50.0, unit="1/s"),
        Param("C", 0.01, 50.0, unit="rad/s^2"),
        Param("Delta", 0.1, 50.0, unit="rad/s"),
        Param("Dz1", 0.1, 50.0, unit="m/s"),
        Param("Dz2", 0.1, 50.0, unit="rad/s"),
        Param("zu1", 0.05, 0.99, log=False, unit="rad"),
        Param("zu2", 0.05, 0.99, log=False, unit="rad"),
    ),
    "lqr": tuple(Param(f"Q_{s}", 1e-3, 1e4, unit="SI^-2") for s in STATE_NAMES)
    + (Param("R", 1e-5, 1.0, unit="1/N^2"),),
    "smc": tuple(Param(f"p{i}", 0.2, 20.0, unit="1/s") for i in range(1, 6))
    + (
        Param("lam", 0.01, 50.0, unit="1/s"),
        Param("eta", 0.01, 50.0, unit="m/s^2"),
        Param("phi", 0.01, 5.0, unit="m/s"),
    ),
}
TUNABLE: tuple[str, ...] = tuple(SPACES)

#: Hard limits of each law a user's ``--bound`` may not cross: name -> (lowest low, highest high).
_LAW_LIMITS: dict[str, tuple[float, float]] = {"zu1": (0.0, 1.0), "zu2": (0.0, 1.0)}


def _law_params(ctrl: LawController) -> tuple[Param, ...]:
    """The tuned parameters of a user's law: its declared parameters with bounds (a vector's entries
    ``NAME_i``)."""
    out = []
    for p in ctrl.law.params:
        if p.bounds is None:
            continue
        names = [p.name] if not p.vector else [f"{p.name}_{i}" for i in range(p.vector)]
        out += [Param(n, p.bounds[0], p.bounds[1], log=p.scale == "log", unit=p.unit) for n in names]
    return tuple(out)


def _law_values(ctrl: LawController) -> dict[str, float]:
    out = {}
    for p in ctrl.law.params:
        v = ctrl.values[p.name]
        if p.vector:
            out.update({f"{p.name}_{i}": float(x) for i, x in enumerate(v)})
        else:
            out[p.name] = float(v)
    return out


def _law_build(ctrl: LawController, values: Mapping[str, float]) -> LawController:
    changes = {}
    for p in ctrl.law.params:
        if p.vector:
            keys = [f"{p.name}_{i}" for i in range(p.vector)]
            if any(k in values for k in keys):
                old = ctrl.values[p.name]
                changes[p.name] = tuple(float(values.get(k, old[i])) for i, k in enumerate(keys))
        elif p.name in values:
            changes[p.name] = float(values[p.name])
    return ctrl.replace(**changes)


def _values_of(controller: ControllerBase) -> dict[str, float]:
    """The tuned parameters' values of a controller (the start of a search)."""
    if isinstance(controller, LawController):
        return _law_values(controller)
    if isinstance(controller, LQR):
        return {**{f"Q_{s}": float(q) for s, q in zip(STATE_NAMES, controller.Q)}, "R": float(controller.R)}
    if isinstance(controller, SMC):
        out = {f"p{i + 1}": -float(p) for i, p in enumerate(controller.poles)}
        return {**out, "lam": controller.lam, "eta": controller.eta, "phi": controller.phi}
    return {p.name: float(getattr(controller, p.name)) for p in SPACES["dbsmc"]}


@dataclass(frozen=True)
class SearchSpace:
    """The tuned parameters of one controller around a base controller (fixed settings, model)."""

    base: ControllerBase
    params: tuple[Param, ...]

    @property
    def controller(self) -> str:
        return self.base.name

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    @property
    def dim(self) -> int:
        return len(self.params)

    def start(self) -> dict[str, float]:
        return _values_of(self.base)

    def to_unit(self, values: Mapping[str, float]) -> np.ndarray:
        return np.array([p.to_unit(values[p.name]) for p in self.params])

    def from_unit(self, z: Sequence[float]) -> dict[str, float]:
        return {p.name: p.from_unit(v) for p, v in zip(self.params, z)}

    def in_bounds(self, values: Mapping[str, float]) -> bool:
        return all(p.low <= values[p.name] <= p.high for p in self.params)

    def build(self, values: Mapping[str, float]) -> ControllerBase:
        """The controller with these parameter values (the base's other settings and model)."""
        v = dict(values)
        if isinstance(self.base, LawController):
            return _law_build(self.base, v)
        if isinstance(self.base, LQR):
            return replace(self.base, Q=tuple(v[f"Q_{s}"] for s in STATE_NAMES), R=v["R"])
        if isinstance(self.base, SMC):
            poles = tuple(-v[f"p{i}"] for i in range(1, 6))
            return replace(self.base, poles=poles, lam=v["lam"], eta=v["eta"], phi=v["phi"])
        return replace(self.base, **{p.name: v[p.name] for p in self.params})

    def violation(self, values: Mapping[str, float]) -> tuple[float, ControllerBase | None]:
        """``(0, controller)`` for an admissible candidate; ``(v > 0, None)`` for one to reject.

        Rejected: outside the box, a law that refuses the values (``ValueError``), or a linearized
        closed loop on the design model with an eigenvalue of real part ``>= 0`` (``v`` is then
        ``1 + max Re``, so that less unstable candidates rank better).
        """
        if not self.in_bounds(values):
            return 1.0 + float(np.sum(np.abs(self.to_unit(values) - np.clip(self.to_unit(values), 0, 1)))), None
        try:
            ctrl = self.build(values)
        except (ValueError, np.linalg.LinAlgError):
            return 1.0, None
        ev = closed_loop(ctrl).eigenvalues
        re = float(np.max(ev.real))
        if not math.isfinite(re) or re >= 0.0:
            return 1.0 + (min(re, 1e3) if math.isfinite(re) else 1e3), None
        return 0.0, ctrl


def parse_bound(text: str) -> tuple[str, float, float]:
    """``NAME=LO:HI`` -> ``(name, lo, hi)``; ``ValueError`` on bad syntax."""
    if "=" not in text or ":" not in text.split("=", 1)[1]:
        raise ValueError(f"bound expects NAME=LOW:HIGH, got {text!r}")
    name, rng = text.split("=", 1)
    lo, hi = rng.split(":", 1)
    try:
        return name.strip(), float(lo), float(hi)
    except ValueError:
        raise ValueError(f"bound expects NAME=LOW:HIGH with numbers, got {text!r}") from None


def make_space(base: ControllerBase, bounds: Mapping[str, tuple[float, float]] | None = None) -> SearchSpace:
    """The search space of ``base``'s law, with ``bounds`` overriding some default bounds.

    Raises ``ValueError`` (naming ``controller`` or ``bounds``) for an untunable controller, an unknown parameter,
    bounds outside the law's limits, or a start (``base``'s values) outside the bounds.
    """
    user = isinstance(base, LawController)
    if user:
        params = {p.name: p for p in _law_params(base)}
        if not params:
            raise ValueError(
                f"controller: cannot tune {base.name!r}: none of its declared parameters has bounds (dipc.Param(bounds=...))"
            )
    elif base.name not in SPACES:
        raise ValueError(
            f"controller: cannot tune {base.name!r}; choose from {', '.join(TUNABLE)} or a law with bounds"
        )
    else:
        params = {p.name: p for p in SPACES[base.name]}
    for name, (lo, hi) in (bounds or {}).items():
        if name not in params:
            raise ValueError(f"bounds: unknown parameter {name!r} for {base.name}; valid: {', '.join(params)}")
        lim = (-math.inf, math.inf) if user and not params[name].log else _LAW_LIMITS.get(name, (0.0, math.inf))
        if not lim[0] < lo < hi < lim[1]:
            raise ValueError(f"bounds: {name} needs {lim[0]:g} < LOW < HIGH < {lim[1]:g}, got [{lo:g}, {hi:g}]")
        params[name] = replace(params[name], low=float(lo), high=float(hi))
    space = SearchSpace(base, tuple(params.values()))
    start = space.start()
    for p in space.params:
        if not p.low <= start[p.name] <= p.high:
            raise ValueError(
                f"bounds: the start {p.name} = {start[p.name]:g} lies outside its bounds [{p.low:g}, {p.high:g}]"
            )
    return space
