"""Per-episode domain randomisation of the plant, the realism and the start (:class:`Randomization`).

One frozen object, given as ``randomization=`` to :class:`dipc.gym.DIPCEnv` and
:class:`dipc.gym.DIPCVectorEnv` alike; both draw an episode with :meth:`Randomization.draw` from
the env's ``np_random``, so the same seed gives the same plant in either (tested).  The draw of an
episode is in the ``info`` of its ``reset`` (``info["randomization"]``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..params import FIELD_NAMES, FRICTION_FIELDS, DIPCParams
from ..realism import Realism

__all__ = ["Uniform", "Normal", "Randomization", "EpisodeDraw"]


@dataclass(frozen=True)
class Uniform:
    """A value drawn uniformly from ``[low, high]`` (``rng.uniform(low, high)``)."""

    low: float
    high: float

    def sample(self, rng: np.random.Generator) -> float:
        return float(rng.uniform(self.low, self.high))


@dataclass(frozen=True)
class Normal:
    """A value drawn from the normal ``N(mean, std^2)`` and clipped to ``[low, high]``
    (``rng.normal(mean, std)``); a plant field needs finite bounds that keep it valid."""

    mean: float
    std: float
    low: float = -math.inf
    high: float = math.inf

    def sample(self, rng: np.random.Generator) -> float:
        return float(min(max(rng.normal(self.mean, self.std), self.low), self.high))


def _spec(name: str, value) -> Uniform | Normal:
    """``value`` (a :class:`Uniform`, a :class:`Normal` or a pair ``(low, high)``) as a distribution,
    its numbers checked; ``ValueError`` naming ``name``."""
    if isinstance(value, (tuple, list)) and len(value) == 2:
        value = Uniform(*value)
    if not isinstance(value, (Uniform, Normal)):
        raise ValueError(f"{name} must be a pair (low, high), a Uniform or a Normal, got {value!r}")
    nums = (value.low, value.high) if isinstance(value, Uniform) else (value.mean, value.std, value.low, value.high)
    if any(isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) for v in nums):
        raise ValueError(f"{name} must hold real numbers, got {value!r}")
    if isinstance(value, Uniform) and not (math.isfinite(value.low) and math.isfinite(value.high)):
        raise ValueError(f"{name}: the bounds must be finite, got {value!r}")
    if isinstance(value, Normal) and not (math.isfinite(value.mean) and math.isfinite(value.std) and value.std >= 0):
        raise ValueError(f"{name}: mean must be finite and std finite and >= 0, got {value!r}")
    if value.low > value.high:
        raise ValueError(f"{name}: low must not exceed high, got {value!r}")
    return value


def _check_low(name: str, spec, allow_zero: bool) -> None:
    low = spec.low
    if not (low > 0.0 or (allow_zero and low >= 0.0)):
        need = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name}: every draw must be {need}, but the low bound is {low!r}")


@dataclass(frozen=True)
class EpisodeDraw:
    """One episode's draw: the plant, the realism and the drawn values by name (``delay_periods``
    for the delay)."""

    params: DIPCParams
    realism: Realism
    values: dict[str, float]


@dataclass(frozen=True)
class Randomization:
    """What changes from one episode to the next, each drawn once per episode from the env's
    ``np_random`` (so seeded by the ``reset`` seed).

    Every distribution is a pair ``(low, high)`` (uniform), a :class:`Uniform` or a :class:`Normal`
    (clipped to its bounds).  Nothing is randomised by default.

    Attributes
    ----------
    plant : mapping of str to distribution
        Fields of :class:`dipc.DIPCParams` (masses, lengths, ``r1``, ``r2``, inertias, ``g``, the
        friction coefficients) and their distributions.  A length ``L_i`` drawn without its ``r_i``
        keeps the env plant's ratio ``r_i / L_i`` (a link scaled uniformly).
    tau_u : distribution or None
        The actuator lag [s] (:attr:`dipc.Realism.tau_u`).
    noise_std : distribution or None
        The sensor noise's standard deviation, one draw for all six states
        (:attr:`dipc.Realism.noise_std` given one value).
    delay : (int, int) or None
        The measurement delay in control periods, drawn uniformly from ``low .. high`` inclusive.
    start : float, 6 floats or None
        Half-widths of the uniform perturbation of the start around the env's ``initial_state``
        (``None``: the env's ``init_noise``).

    Raises
    ------
    ValueError
        At construction when a distribution could draw an invalid value: a mass, length or inertia
        not positive, a friction coefficient or lag or noise negative, ``r_i`` above ``L_i``, an
        unknown plant field, a negative delay; the message names the field.

    Notes
    -----
    The order of the draws of a ``reset``: the start (six uniforms, as without randomisation), the
    episode's seed when ``reset`` got none, then the plant fields in :class:`dipc.DIPCParams`'s
    order, ``tau_u``, ``noise_std`` and ``delay``, each only when it is randomised.
    """

    plant: Mapping[str, Any] = field(default_factory=dict)
    tau_u: Any = None
    noise_std: Any = None
    delay: tuple[int, int] | None = None
    start: Any = None

    def __post_init__(self) -> None:
        setv = object.__setattr__
        if not isinstance(self.plant, Mapping):
            raise ValueError(f"randomization.plant must be a mapping of field names, got {type(self.plant).__name__}")
        unknown = sorted(set(self.plant) - set(FIELD_NAMES))
        if unknown:
            raise ValueError(f"randomization.plant: unknown field(s) {', '.join(map(str, unknown))}")
        plant = {}
        for name in FIELD_NAMES:  # kept in the dataclass's field order: the order of the draws
            if name in self.plant:
                key = f"randomization.plant[{name!r}]"
                plant[name] = _spec(key, self.plant[name])
                _check_low(key, plant[name], allow_zero=name in FRICTION_FIELDS)
        for r, L in (("r1", "L1"), ("r2", "L2")):
            if r in plant and L in plant and plant[r].high > plant[L].low:
                raise ValueError(f"randomization.plant[{r!r}]: its high bound exceeds the low bound of {L}")
        setv(self, "plant", plant)
        for name in ("tau_u", "noise_std"):
            value = getattr(self, name)
            if value is not None:
                setv(self, name, _spec(f"randomization.{name}", value))
                _check_low(f"randomization.{name}", getattr(self, name), allow_zero=True)
        if self.delay is not None:
            d = self.delay
            ok = isinstance(d, (tuple, list)) and len(d) == 2 and all(isinstance(v, (int, np.integer)) for v in d)
            if not ok or d[0] < 0 or d[0] > d[1]:
                raise ValueError(f"randomization.delay must be two integers 0 <= low <= high [periods], got {d!r}")
            setv(self, "delay", (int(d[0]), int(d[1])))
        if self.start is not None:
            w = np.broadcast_to(np.asarray(self.start, dtype=np.float64), (6,)).copy()
            if not np.all(np.isfinite(w) & (w >= 0)):
                raise ValueError(f"randomization.start must be one or six finite numbers >= 0, got {self.start!r}")
            setv(self, "start", tuple(float(v) for v in w))

    @property
    def is_empty(self) -> bool:
        """True when nothing is randomised (the start's half-widths aside)."""
        return not self.plant and self.tau_u is None and self.noise_std is None and self.delay is None

    @property
    def max_delay(self) -> int:
        """The longest delay a draw can give [periods] (0 when the delay is not randomised)."""
        return 0 if self.delay is None else self.delay[1]

    def check_against(self, params: DIPCParams, realism: Realism, episode_steps: int) -> None:
        """``ValueError`` when a draw around the env's plant could be invalid (``r_i > L_i`` at a
        length's low bound with ``r_i`` fixed) or a delay outlast an episode."""
        for r, L in (("r1", "L1"), ("r2", "L2")):
            if r in self.plant and L not in self.plant and self.plant[r].high > getattr(params, L):
                raise ValueError(f"randomization.plant[{r!r}]: its high bound exceeds the plant's {L}")
        if self.max_delay > episode_steps:
            raise ValueError(f"randomization.delay: {self.max_delay} periods outlast an episode ({episode_steps})")
        if self.delay is not None and realism.delay > 0:
            raise ValueError("randomization.delay replaces the realism's delay: give Realism(delay=0)")

    def draw(self, rng: np.random.Generator, params: DIPCParams, realism: Realism, dt: float) -> EpisodeDraw:
        """One episode's plant and realism around the env's ``params`` and ``realism`` (the draws
        after the start's and the seed's, in the order of the class's notes)."""
        values: dict[str, float] = {}
        base = params.to_dict()
        plant = dict(base)
        for name, spec in self.plant.items():
            values[name] = plant[name] = spec.sample(rng)
        for r, L in (("r1", "L1"), ("r2", "L2")):
            if L in self.plant and r not in self.plant:
                plant[r] = base[r] * (plant[L] / base[L])
        changes: dict[str, Any] = {}
        for name in ("tau_u", "noise_std"):
            spec = getattr(self, name)
            if spec is not None:
                values[name] = changes[name] = spec.sample(rng)
        if self.delay is not None:
            d = int(rng.integers(self.delay[0], self.delay[1] + 1))
            values["delay_periods"] = float(d)
            changes["delay"] = d * dt
        episode_params = DIPCParams(**plant) if self.plant else params
        episode_realism = realism.replace(**changes) if changes else realism
        return EpisodeDraw(episode_params, episode_realism, values)
