"""The non-plant effects of real hardware: actuator lag and slew limit, measurement delay, sensor
noise, encoder quantisation and velocity estimation (``docs/realism.md``).

One frozen, validated object, :class:`Realism`, accepted by :func:`dipc.simulate` and
:func:`dipc.simulate_batch`.  Every effect is off by default (``Realism()`` is the paper's
ideal loop: the controller sees the exact state at once and the force acts instantly).  The
friction of the plant is not here: it is a property of the plant (the ``b*``, ``cf*`` fields of
:class:`dipc.DIPCParams`).

Examples
--------
>>> r = Realism(tau_u=0.01, delay=0.002, noise_std=1e-3, velocity="diff", velocity_cutoff=50.0)
>>> r.delay_periods(1e-3)
2
>>> r.noise_std
(0.001, 0.001, 0.001, 0.001, 0.001, 0.001)
>>> Realism().is_ideal
True
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .kernels import sensor as _rl
from .params import check_positive

__all__ = ["Realism", "REALISM_UNITS", "VELOCITY_MODES"]

#: Velocity estimates: the exact velocities (the paper) or backward differences of the measured positions.
VELOCITY_MODES = ("true", "diff")

#: Unit of every field of :class:`Realism`.
REALISM_UNITS: dict[str, str] = {
    "tau_u": "s",
    "du_max": "N/s",
    "delay": "s",
    "noise_std": "m, m/s, rad, rad/s, rad, rad/s",
    "quant_x0": "m",
    "quant_phi": "rad",
    "velocity": "",
    "velocity_cutoff": "Hz",
}

_DESCRIPTIONS: dict[str, str] = {
    "tau_u": "time constant of the first-order lag from the commanded to the applied force (0: none)",
    "du_max": "slew-rate limit of the applied force (None: none)",
    "delay": "measurement delay, a whole number of control periods (0: none)",
    "noise_std": "standard deviation of the additive Gaussian sensor noise, one value or one per state",
    "quant_x0": "encoder resolution of the cart position (None: exact)",
    "quant_phi": "encoder resolution of both angles (None: exact)",
    "velocity": "'true' (exact velocities) or 'diff' (backward differences of the measured positions)",
    "velocity_cutoff": "cutoff of the first-order low-pass on the differenced velocities (None: unfiltered)",
}

#: Relative tolerance of "a whole number of control periods".
_WHOLE_TOL = 1e-9


def _optional_positive(name: str, value: float | None) -> float | None:
    return None if value is None else check_positive(name, value)


@dataclass(frozen=True, slots=True)
class Realism:
    """What the controller sees and how the force acts (every field off by default).

    Attributes
    ----------
    tau_u : float
        Actuator lag [s]: the applied force follows the (saturated) command through
        ``tau_u du/dt = u_cmd - u``.  ``0`` (default): the force acts at once.
    du_max : float or None
        Slew-rate limit of the applied force [N/s] (``None``: none).
    delay : float
        Measurement delay [s], a whole number of control periods (checked against ``dt`` by
        :meth:`delay_periods`); the controller sees the measurement taken ``delay`` earlier, and
        the first samples see the initial state's.
    noise_std : float or 6 floats
        Standard deviation of the additive Gaussian noise on each measured state
        ``(x0, x0_dot, phi1, phi1_dot, phi2, phi2_dot)``; one value applies to all six.  Stored
        as a 6-tuple.  With ``velocity="diff"`` the velocities are computed from the (noisy)
        positions, so the three velocity entries are not used.
    quant_x0, quant_phi : float or None
        Encoder resolution of the cart position [m] and of the angles [rad]: the measured
        positions are rounded to a multiple of it (``None``: exact).
    velocity : {"true", "diff"}
        The velocities the controller sees: the exact ones (plus noise; default, as the paper) or
        the backward differences of the measured positions.
    velocity_cutoff : float or None
        Cutoff [Hz] of a first-order low-pass on the differenced velocities (``velocity="diff"``
        only; ``None``: unfiltered).

    Raises
    ------
    ValueError
        On a negative, zero (where that is meaningless) or non-finite value, an unknown
        ``velocity``, or a cutoff without ``velocity="diff"``; the message names the field.
    """

    tau_u: float = 0.0
    du_max: float | None = None
    delay: float = 0.0
    noise_std: float | tuple[float, ...] = 0.0
    quant_x0: float | None = None
    quant_phi: float | None = None
    velocity: str = "true"
    velocity_cutoff: float | None = None

    def __post_init__(self) -> None:
        setv = object.__setattr__
        setv(self, "tau_u", check_positive("Realism.tau_u", self.tau_u, allow_zero=True))
        setv(self, "du_max", _optional_positive("Realism.du_max", self.du_max))
        setv(self, "delay", check_positive("Realism.delay", self.delay, allow_zero=True))
        setv(self, "noise_std", _noise_tuple(self.noise_std))
        setv(self, "quant_x0", _optional_positive("Realism.quant_x0", self.quant_x0))
        setv(self, "quant_phi", _optional_positive("Realism.quant_phi", self.quant_phi))
        if not isinstance(self.velocity, str) or self.velocity not in VELOCITY_MODES:
            raise ValueError(f"Realism.velocity must be one of {', '.join(VELOCITY_MODES)}, got {self.velocity!r}")
        setv(self, "velocity_cutoff", _optional_positive("Realism.velocity_cutoff", self.velocity_cutoff))
        if self.velocity_cutoff is not None and self.velocity != "diff":
            raise ValueError("Realism.velocity_cutoff filters differenced velocities: it needs velocity='diff'")

    # ---- what is on ----
    @property
    def has_actuator(self) -> bool:
        """True when the applied force is not the command (a lag or a slew limit)."""
        return self.tau_u > 0.0 or self.du_max is not None

    @property
    def has_sensor(self) -> bool:
        """True when the controller does not see the exact current state."""
        return (
            self.delay > 0.0
            or any(s > 0.0 for s in self.noise_std)
            or self.quant_x0 is not None
            or self.quant_phi is not None
            or self.velocity != "true"
        )

    @property
    def has_noise(self) -> bool:
        """True when the measurement has random noise: a run needs a seed (:func:`dipc.simulate`).

        With ``velocity="diff"`` only the positions' ``noise_std`` count (the velocities are
        differenced from them), as in :meth:`packed`.
        """
        skip = (1, 3, 5) if self.velocity == "diff" else ()
        return any(s > 0.0 for i, s in enumerate(self.noise_std) if i not in skip)

    @property
    def is_ideal(self) -> bool:
        """True when every effect is off (the paper's loop)."""
        return not (self.has_actuator or self.has_sensor)

    def delay_periods(self, dt: float, n: int | None = None) -> int:
        """The delay as a whole number of control periods ``dt``; ``ValueError`` naming ``delay``
        when it is not one (relative tolerance 1e-9), or is longer than a run of ``n`` periods."""
        dt = check_positive("dt", dt)
        d = round(self.delay / dt)
        if abs(d * dt - self.delay) > _WHOLE_TOL * max(dt, self.delay):
            raise ValueError(f"Realism.delay ({self.delay}) must be a whole number of control periods dt ({dt})")
        if n is not None and d > n:
            raise ValueError(f"Realism.delay ({self.delay} s = {d} periods) is longer than the run ({n} periods)")
        return int(d)

    def packed(self, dt: float, substeps: int = 1, n: int | None = None) -> np.ndarray:
        """The float64 vector of the layout ``RL_*`` of :mod:`dipc.kernels.sensor` for a run with
        control period ``dt``, ``substeps`` RK4 steps per period and ``n`` periods (the delay is
        checked against both, :meth:`delay_periods`)."""
        rp = [0.0] * _rl.RL_LEN  # filled as a list, one array at the end (a call's cost, 1 us less)
        h = dt / substeps
        rp[_rl.RL_TAU] = self.tau_u
        rp[_rl.RL_DUMAX] = 0.0 if self.du_max is None else self.du_max
        if self.tau_u > 0.0:
            rp[_rl.RL_EH] = math.exp(-0.5 * h / self.tau_u)
            rp[_rl.RL_EF] = math.exp(-h / self.tau_u)
        rp[_rl.RL_DELAY] = self.delay_periods(dt, n)
        noise = list(self.noise_std)
        if self.velocity == "diff":  # the velocities come from the (noisy) positions
            noise[1] = noise[3] = noise[5] = 0.0
        rp[_rl.RL_NOISE : _rl.RL_NOISE + 6] = noise
        rp[_rl.RL_QX] = 0.0 if self.quant_x0 is None else self.quant_x0
        rp[_rl.RL_QPHI] = 0.0 if self.quant_phi is None else self.quant_phi
        rp[_rl.RL_DIFF] = 1.0 if self.velocity == "diff" else 0.0
        fc = self.velocity_cutoff
        rp[_rl.RL_ALPHA] = 1.0 if fc is None else 1.0 - math.exp(-2.0 * math.pi * fc * dt)
        rp[_rl.RL_ACT] = 1.0 if self.has_actuator else 0.0
        rp[_rl.RL_SENSE] = 1.0 if self.has_sensor else 0.0
        return np.array(rp, dtype=np.float64)

    # ---- records ----
    def to_dict(self) -> dict[str, Any]:
        """Plain dict of the fields (``noise_std`` as a list) for the run's metadata and JSON."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["noise_std"] = list(self.noise_std)
        return out

    @classmethod
    def from_mapping(cls, data: dict[str, Any], *, source: str = "mapping") -> Realism:
        """Build from a mapping of field names (a TOML ``[realism]`` table); unknown keys raise ``ValueError``."""
        unknown = sorted(set(data) - set(FIELD_NAMES))
        if unknown:
            raise ValueError(
                f"unknown realism setting(s) {', '.join(unknown)} in {source}; valid names: {', '.join(FIELD_NAMES)}"
            )
        return cls(**data)

    @classmethod
    def describe(cls) -> list[tuple[str, str, Any, str]]:
        """Rows ``(name, unit, default, description)`` for documentation and the CLI."""
        return [(f.name, REALISM_UNITS[f.name], f.default, _DESCRIPTIONS[f.name]) for f in fields(cls)]

    def replace(self, **changes: Any) -> Realism:
        """Same as ``dataclasses.replace(self, **changes)``."""
        return dataclasses.replace(self, **changes)


def _noise_tuple(value) -> tuple[float, ...]:
    if isinstance(value, (list, tuple)) or (hasattr(value, "shape") and getattr(value, "ndim", 0) == 1):
        values = list(value)
        if len(values) != 6:
            raise ValueError(f"Realism.noise_std must be one value or six (one per state), got {len(values)}")
        return tuple(check_positive(f"Realism.noise_std[{i}]", v, allow_zero=True) for i, v in enumerate(values))
    v = check_positive("Realism.noise_std", value, allow_zero=True)
    return (v,) * 6


FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in fields(Realism))
