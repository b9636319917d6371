"""Physical parameters of the double inverted pendulum on a cart.

The defaults are Table 1 of the DB-SMC paper.  Table 1 gives no joint-to-centre-of-mass
distances ``r1``, ``r2`` and does not say about which point ``J1``, ``J2`` are taken; dipc
takes uniform links (``r_i = L_i / 2``) and inertias about each link's centre of mass, which is
what the paper's own matrix form (7) implies (``rho4 = m_p1 r1^2 + m_p2 L1^2 + J1`` is the
parallel-axis theorem applied to a centroidal ``J1``).  See ``docs/model.md``.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "DIPCParams",
    "PARAM_UNITS",
    "FRICTION_FIELDS",
    "COULOMB_V0",
    "COULOMB_W",
    "rho_constants",
    "check_plant_rows",
]

#: Unit of every field of :class:`DIPCParams`.
PARAM_UNITS: dict[str, str] = {
    "m_c": "kg",
    "m_p1": "kg",
    "m_p2": "kg",
    "L1": "m",
    "L2": "m",
    "r1": "m",
    "r2": "m",
    "J1": "kg m^2",
    "J2": "kg m^2",
    "g": "m/s^2",
    "b0": "N s/m",
    "b1": "N m s/rad",
    "b2": "N m s/rad",
    "cf0": "N",
    "cf1": "N m",
    "cf2": "N m",
}

_DESCRIPTIONS: dict[str, str] = {
    "m_c": "cart mass",
    "m_p1": "mass of the first (lower) pendulum",
    "m_p2": "mass of the second (upper) pendulum",
    "L1": "length of the first pendulum (joint to joint)",
    "L2": "length of the second pendulum",
    "r1": "distance from the cart joint to the centre of mass of pendulum 1 (default L1/2)",
    "r2": "distance from the middle joint to the centre of mass of pendulum 2 (default L2/2)",
    "J1": "moment of inertia of pendulum 1 about its centre of mass",
    "J2": "moment of inertia of pendulum 2 about its centre of mass",
    "g": "gravitational acceleration",
    "b0": "viscous friction of the cart on its track (default 0: none)",
    "b1": "viscous friction of joint 1, cart to link 1, on phi1_dot (default 0)",
    "b2": "viscous friction of joint 2, link 1 to link 2, on phi2_dot - phi1_dot (default 0)",
    "cf0": "Coulomb friction of the cart, regularised cf0 v/sqrt(v^2 + COULOMB_V0^2) (default 0)",
    "cf1": "Coulomb friction torque of joint 1, regularised with COULOMB_W (default 0)",
    "cf2": "Coulomb friction torque of joint 2, on phi2_dot - phi1_dot, regularised with COULOMB_W (default 0)",
}

#: The friction fields (``>= 0``, default 0); every other field must be positive.
FRICTION_FIELDS: tuple[str, ...] = ("b0", "b1", "b2", "cf0", "cf1", "cf2")

#: Regularisation velocities of the Coulomb friction (``docs/model.md``, section 6): the cart's
#: ``cf0 v / sqrt(v^2 + COULOMB_V0^2)`` [m/s] and the joints' ``cf v / sqrt(v^2 + COULOMB_W^2)``
#: [rad/s].  Chosen so that RK4 at ``dt = 1e-3`` s integrates the friction stably over the range
#: documented there (its stiffness ``h |lambda|`` stays <= 1 for Table 1).
COULOMB_V0 = 0.01
COULOMB_W = 0.02


def check_finite(name: str, value: float) -> float:
    """``value`` as a float; ``ValueError`` naming ``name`` unless it is a finite real number."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return value


def check_positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    """:func:`check_finite`, and ``value > 0`` (``>= 0`` with ``allow_zero``)."""
    value = check_finite(name, value)
    if value < 0.0 or (value == 0.0 and not allow_zero):
        raise ValueError(f"{name} must be {'non-negative' if allow_zero else 'positive'}, got {value!r}")
    return value


@dataclass(frozen=True, slots=True)
class DIPCParams:
    """Physical parameters of the DIPC (SI units), frozen and validated.

    Attributes
    ----------
    m_c, m_p1, m_p2 : float
        Cart mass and the two pendulum masses [kg].  Table 1: 0.8, 0.5, 0.3.
    L1, L2 : float
        Pendulum lengths [m].  Table 1: 0.3, 0.2.  Only ``L1`` enters the dynamics (the
        second joint sits at distance ``L1`` from the first); ``L2`` bounds ``r2``.
    r1, r2 : float or None
        Joint-to-centre-of-mass distances [m].  ``None`` (the default) means ``L_i / 2``
        (uniform links); the stored value is then the resolved number.
    J1, J2 : float
        Moments of inertia about each pendulum's centre of mass [kg m^2].  Table 1: 0.006.
    g : float
        Gravitational acceleration [m/s^2].  Table 1: 9.8.
    b0, b1, b2 : float
        Viscous friction (default 0, the paper's frictionless plant): ``b0`` of the cart on the
        track [N s/m], ``b1`` in joint 1 (cart to link 1, acting on ``phi1_dot``) and ``b2`` in
        joint 2 (link 1 to link 2, acting on the relative rate ``phi2_dot - phi1_dot``)
        [N m s/rad].
    cf0, cf1, cf2 : float
        Coulomb friction (default 0): force of the cart [N], torques of joints 1 and 2 [N m], on
        the same rates, regularised as ``cf v / sqrt(v^2 + v_s^2)`` with :data:`COULOMB_V0`,
        :data:`COULOMB_W`.  The generalized forces are derived in ``docs/model.md``.

    Raises
    ------
    ValueError
        If any field is non-finite, a friction field negative or another field non-positive, or
        ``r_i > L_i``; the message names the field.

    Examples
    --------
    >>> import dataclasses
    >>> p = DIPCParams()
    >>> p.r1, p.r2
    (0.15, 0.1)
    >>> heavy = dataclasses.replace(p, m_p2=1.2 * p.m_p2)
    >>> round(heavy.m_p2, 3)
    0.36
    """

    m_c: float = 0.8
    m_p1: float = 0.5
    m_p2: float = 0.3
    L1: float = 0.3
    L2: float = 0.2
    r1: float | None = None
    r2: float | None = None
    J1: float = 0.006
    J2: float = 0.006
    g: float = 9.8
    b0: float = 0.0
    b1: float = 0.0
    b2: float = 0.0
    cf0: float = 0.0
    cf1: float = 0.0
    cf2: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name in ("r1", "r2"):
                continue
            allow_zero = f.name in FRICTION_FIELDS
            object.__setattr__(self, f.name, check_positive(f"DIPCParams.{f.name}", value, allow_zero=allow_zero))
        if self.r1 is None:
            object.__setattr__(self, "r1", self.L1 / 2.0)
        if self.r2 is None:
            object.__setattr__(self, "r2", self.L2 / 2.0)
        check_plant_rows(self.as_array()[None], "DIPCParams")

    # ---- derived constants of eq. (7); properties so that they never go stale ----
    @property
    def has_friction(self) -> bool:
        """True when any friction coefficient is non-zero."""
        return any(c != 0.0 for c in self.friction())

    def without_friction(self) -> DIPCParams:
        """The same plant with every friction coefficient 0 (a friction-free design model)."""
        return dataclasses.replace(self, **dict.fromkeys(FRICTION_FIELDS, 0.0))

    @property
    def rho(self) -> tuple[float, float, float, float, float, float]:
        """The constants rho_1 .. rho_6 of eq. (7) (:func:`rho_constants` of :meth:`as_array`)."""
        return tuple(float(v) for v in rho_constants(self.as_array()))

    def as_array(self) -> np.ndarray:
        """The packed float64 vector used by the compiled kernels.

        Order: ``(m_c, m_p1, m_p2, L1, L2, r1, r2, J1, J2, g)`` (the rigid body, :data:`P_RIGID`
        entries; the indices ``P_*`` of this module name them).  The friction is :meth:`friction`.
        """
        return np.array([getattr(self, name) for name in FIELD_NAMES[:P_RIGID]], dtype=np.float64)

    def friction(self) -> tuple[float, float, float, float, float, float]:
        """The friction coefficients ``(b0, b1, b2, cf0, cf1, cf2)`` (:func:`dipc.kernels.friction.friction_forces`)."""
        return (self.b0, self.b1, self.b2, self.cf0, self.cf1, self.cf2)

    def to_dict(self) -> dict[str, float]:
        """Plain dict of all fields (``r1``, ``r2`` resolved)."""
        return {name: float(getattr(self, name)) for name in FIELD_NAMES}

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return FIELD_NAMES

    @classmethod
    def describe(cls) -> list[tuple[str, str, float | None, str]]:
        """Rows ``(name, unit, default, description)`` for documentation and the CLI."""
        return [(f.name, PARAM_UNITS[f.name], f.default, _DESCRIPTIONS[f.name]) for f in fields(cls)]

    # ---- TOML ----
    @classmethod
    def from_mapping(cls, data: dict[str, Any], *, source: str = "mapping") -> DIPCParams:
        """Build from a mapping of field names; unknown keys raise ``ValueError``."""
        unknown = sorted(set(data) - set(FIELD_NAMES))
        if unknown:
            raise ValueError(
                f"unknown plant parameter(s) {', '.join(unknown)} in {source}; valid names: {', '.join(FIELD_NAMES)}"
            )
        return cls(**data)

    @classmethod
    def from_toml(cls, path: str | Path) -> DIPCParams:
        """Load from a TOML file: either top-level keys or a ``[plant]`` table."""
        path = Path(path)
        with path.open("rb") as fh:
            data = tomllib.load(fh)
        if "plant" in data and isinstance(data["plant"], dict):
            data = data["plant"]
        return cls.from_mapping(data, source=str(path))

    def to_toml(self, path: str | Path | None = None) -> str:
        """Serialise as a ``[plant]`` TOML table; write it to ``path`` if given."""
        lines = ["[plant]"]
        for name in FIELD_NAMES:
            lines.append(f"{name} = {float(getattr(self, name))!r}  # {PARAM_UNITS[name]}")
        text = "\n".join(lines) + "\n"
        if path is not None:
            Path(path).write_text(text)
        return text

    def replace(self, **changes: Any) -> DIPCParams:
        """Same as ``dataclasses.replace(self, **changes)``."""
        return dataclasses.replace(self, **changes)


FIELD_NAMES: tuple[str, ...] = tuple(f.name for f in fields(DIPCParams))

# Indices of the packed parameter vector (see DIPCParams.as_array).
P_MC, P_M1, P_M2, P_L1, P_L2, P_R1, P_R2, P_J1, P_J2, P_G = range(10)
#: Length of the packed rigid-body vector (:meth:`DIPCParams.as_array`).
P_RIGID = 10
if FIELD_NAMES[P_RIGID:] != FRICTION_FIELDS:  # pragma: no cover - layout guard
    raise RuntimeError("dipc.params: the friction fields must follow the rigid-body fields")


def rho_constants(P):
    """rho_1 .. rho_6 of eq. (7) from a packed parameter vector ``P`` (:meth:`DIPCParams.as_array`).

    The one definition: :attr:`DIPCParams.rho` calls it, and :mod:`dipc.kernels` compiles it
    (``register_jitable``) into the engine.
    """
    mc, m1, m2, L1, r1, r2, J1, J2 = P[P_MC], P[P_M1], P[P_M2], P[P_L1], P[P_R1], P[P_R2], P[P_J1], P[P_J2]
    rho1 = mc + m1 + m2
    rho2 = m1 * r1 + m2 * L1
    rho3 = m2 * r2
    rho4 = m1 * r1 * r1 + m2 * L1 * L1 + J1
    rho5 = m2 * L1 * r2
    rho6 = m2 * r2 * r2 + J2
    return rho1, rho2, rho3, rho4, rho5, rho6


def check_plant_rows(P: np.ndarray, name: str = "params") -> None:
    """The checks of :class:`DIPCParams` on packed rigid-body rows ``P`` (shape ``(N, P_RIGID)``):
    every entry finite and positive, ``r1 <= L1`` and ``r2 <= L2``.

    ``ValueError`` names the first bad row and field: ``DIPCParams.r1 ...`` for ``name =
    "DIPCParams"`` (one row), ``params[3].g ...`` for a batch's rows.  Used by :class:`DIPCParams`
    and by :func:`dipc.simulate_batch` for raw parameter arrays.
    """
    P = np.asarray(P, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != P_RIGID:
        raise ValueError(f"{name} must have {P_RIGID} columns {FIELD_NAMES[:P_RIGID]}, got shape {P.shape}")
    bad = ~np.isfinite(P) | (P <= 0.0)
    bad_r1 = P[:, P_R1] > P[:, P_L1]
    bad_r2 = P[:, P_R2] > P[:, P_L2]
    rows = np.flatnonzero(bad.any(axis=1) | bad_r1 | bad_r2)
    if rows.size == 0:
        return
    i = int(rows[0])
    where = name if P.shape[0] == 1 and name == "DIPCParams" else f"{name}[{i}]"
    if bad[i].any():
        j = int(np.flatnonzero(bad[i])[0])
        v = float(P[i, j])
        what = "finite" if not math.isfinite(v) else "positive"
        raise ValueError(f"{where}.{FIELD_NAMES[j]} must be {what}, got {v!r}")
    if bad_r1[i]:
        raise ValueError(f"{where}.r1 must not exceed L1 = {float(P[i, P_L1])}, got {float(P[i, P_R1])}")
    raise ValueError(f"{where}.r2 must not exceed L2 = {float(P[i, P_L2])}, got {float(P[i, P_R2])}")
