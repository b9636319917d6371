"""Energy-based swing-up: pump the total energy towards the upright's through the cart, then catch.

No plan: ``u = u_pump clip(k_e (E_up - E), -1, 1) sign(x0_dot) - k_x x0 - k_v x0_dot`` raises the
total energy ``E`` (``dE/dt = u x0_dot`` for the frictionless plant, so a force with the sign of
the cart's velocity adds energy) towards ``E_up``, the upright's at rest, while the centring terms
keep the cart on its track; the LQR catch takes over inside its level set (as
:class:`dipc.controllers.SwingUp`'s).  The law is :func:`dipc.kernels.energy_law`; where it swings
up and where it does not: ``docs/swingup.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .. import kernels
from .base import ControllerBase, ParamSpec, check_positive
from .law import Law
from .lqr import LQR
from .swingup import catch_set

__all__ = ["EnergySwingUp"]


@dataclass(frozen=True)
class EnergySwingUp(ControllerBase):
    """Energy pumping through the cart, then the LQR catch (see the module docstring)."""

    name: ClassVar[str] = "energy"
    description: ClassVar[str] = "energy-based swing-up: pump the energy through the cart, then the LQR catch"
    law: ClassVar[Law] = Law(
        kernels.energy_law, name="energy", description="energy pumping, then LQR", length=kernels.EN_LEN
    )
    specs: ClassVar[tuple[ParamSpec, ...]] = (
        ParamSpec("k_e", "1/J", "energy gain: the pump is saturated beyond 1/k_e J from the upright's energy"),
        ParamSpec("u_pump", "N", "the pumping force"),
        ParamSpec("k_x", "N/m", "cart centring, position"),
        ParamSpec("k_v", "N s/m", "cart centring, velocity"),
        ParamSpec("catch_angle", "rad", "the catch takes over inside the LQR level set within this angle"),
    )

    k_e: float = 2.0
    u_pump: float = 10.0
    k_x: float = 10.0
    k_v: float = 2.0
    catch_angle: float = 0.2

    def _validate(self) -> None:
        for name in ("k_e", "u_pump", "catch_angle"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        for name in ("k_x", "k_v"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name), allow_zero=True))
        if self.catch_angle > np.pi / 2:
            raise ValueError(f"catch_angle must be in (0, pi/2] rad, got {self.catch_angle!r}")

    @property
    def upright_energy(self) -> float:
        """The total energy of the upright at rest [J] (the model's)."""
        return float(kernels.energy((0.0, 0.0, 0.0, 0.0, 0.0, 0.0), self.model.as_array()))

    def _pack(self) -> np.ndarray:
        S, level = catch_set(self.model, self.catch_angle)
        catch = LQR(model=self.model)
        head = [self.k_e, self.u_pump, self.k_x, self.k_v, self.upright_energy, level]
        return np.concatenate([np.array(head), S.reshape(-1), catch.packed(), self.model.as_array()])

    def gain_at_upright(self) -> np.ndarray:
        """The catch's gain."""
        return LQR(model=self.model).gain_at_upright()

    def _derived(self) -> dict[str, Any]:
        return {"upright_energy": self.upright_energy}
