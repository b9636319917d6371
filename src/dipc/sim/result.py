"""The result of one closed-loop run (:class:`SimResult`), what it records of the controller, and the
result made from the rows a loop stored (:func:`run_result`)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..deprecation import renamed_attribute
from ..params import DIPCParams
from ..tables import STATE_INDEX, STATE_NAMES, Status
from .arguments import RunArgs, recorded_samples

__all__ = ["SimResult", "controller_info", "run_result"]


@dataclass(frozen=True)
class SimResult:
    """One closed-loop run.

    The same names and conventions as :class:`dipc.BatchResult` (which holds them per run,
    as arrays), all in one place in ``docs/run-results.md``: ``code`` (a
    :class:`dipc.tables.Status`), ``status`` (its JSON label ``ok``, ``fell`` or ``diverged``),
    ``reason`` (``completed``, ``pendulum_fell``, ``left_track`` or ``diverged``),
    :attr:`completed`, ``t_fail`` (``None`` for a completed run; NaN in a batch's array).  The
    arrays end at a failure (a batch's are NaN there).

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times [s] of the stored samples: ``t[k] = k * dt`` with ``record_every = 1``;
        with ``record_every = K`` every ``K``-th sample and the last one.
    x : ndarray, shape (N, 6)
        States at ``t`` in the paper's order.
    u : ndarray, shape (N,)
        Force applied [N] over ``[t[k], t[k] + dt)`` (after saturation, with the disturbance).
        The last entry is the force the controller would apply at the final state (on failure,
        the force held when the failure was detected).
    u_cmd : ndarray, shape (N,)
        The controller's command before saturation and disturbance.
    status : str
        ``"ok"``, ``"fell"`` or ``"diverged"`` (``code.label``).
    message : str
        Human-readable reason of the status.
    t_fail : float or None
        Time of the first failing sample.
    controller : str
        Controller name.
    controller_params : dict
        Its reported parameters.
    params : DIPCParams
        The plant simulated.
    settings : dict
        ``integrator`` (``"rk4"``), ``backend`` (``"compiled"`` or ``"numpy"``), ``dt``,
        ``substeps``, ``t_final``, ``u_max``, ``track_limit``, ``task``, ``record_every`` and,
        with a non-ideal realism, ``realism`` (the keys of ``BatchResult.settings``).
    seed : int or None
        The seed of the run's noise (see :func:`dipc.simulate`).
    code : Status
        How the run ended.
    y : ndarray, shape (N, 6), or None
        With a :class:`dipc.Realism` sensor effect: the measurement the controller used at each
        sample (delayed, noisy, quantised, estimated velocities); ``x`` stays the true state.
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    u: NDArray[np.float64]
    u_cmd: NDArray[np.float64]
    status: str
    message: str
    t_fail: float | None
    controller: str
    controller_params: dict[str, Any]
    params: DIPCParams
    settings: dict[str, Any]
    seed: int | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    code: Status = Status.OK
    y: NDArray[np.float64] | None = None

    @property
    def completed(self) -> bool:
        """True when the run did not fail (``code == Status.OK``, ``reason == "completed"``).

        Whether it ended upright within bands is the sweeps' ``success``
        (:class:`dipc.sweeps.success.Success`), another question.
        """
        return self.code == Status.OK

    success = renamed_attribute("success", "completed")

    @property
    def reason(self) -> str:
        """``"completed"``, ``"pendulum_fell"``, ``"left_track"`` or ``"diverged"``."""
        return self.code.reason

    def column(self, name: str) -> NDArray[np.float64]:
        """One state column by name (``"x0"``, ``"phi1_dot"``, ...) or ``"u"``/``"t"``."""
        if name == "t":
            return self.t
        if name == "u":
            return self.u
        return self.x[:, STATE_INDEX[name]]

    def metadata(self) -> dict[str, Any]:
        from .. import __version__

        return {
            "dipc_version": __version__,
            "plant": self.params.to_dict(),
            "controller": {"name": self.controller, "params": self.controller_params},
            "integration": dict(self.settings),
            "seed": self.seed,
            "reason": self.reason,
            "message": self.message,
            "t_fail": self.t_fail,
            **self.extra,
        }

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of a run: arrays ``t, x0, ..., u``, ``status``, ``metadata``."""
        out: dict[str, Any] = {"t": self.t.tolist()}
        for i, name in enumerate(STATE_NAMES):
            out[name] = self.x[:, i].tolist()
        out["u"] = self.u.tolist()
        if self.y is not None:  # the measurement the controller saw (realism), under new keys
            for i, name in enumerate(STATE_NAMES):
                out[f"measured_{name}"] = self.y[:, i].tolist()
        out["status"] = self.status
        out["metadata"] = self.metadata()
        return out


def controller_info(controller: Callable) -> tuple[str, dict[str, Any]]:
    """Name and parameters of a controller (dipc's own, or any callable)."""
    if controller is None:
        return "none", {}
    name = getattr(controller, "name", None) or getattr(controller, "__name__", type(controller).__name__)
    params = controller.params_dict() if hasattr(controller, "params_dict") else {}
    return str(name), params


def run_result(controller, run: RunArgs, dt: float, backend: str, rows, integrator: str = "rk4") -> SimResult:
    """The :class:`SimResult` of a run with the arguments ``run``, from the rows ``(xs, us, ucs,
    code, k_last, ys)`` that its loop stored (:func:`dipc.sim.loop.simulate_numpy`,
    :func:`dipc.engine.simulate_one`); ``y`` and the realism's record are the caller's to add."""
    xs, us, ucs, code, k_last, _ = rows
    status = Status(code)
    m = recorded_samples(k_last, run.record_every)
    name, cparams = controller_info(controller)
    settings = {
        "integrator": integrator,
        "backend": backend,
        "dt": dt,
        "substeps": int(run.substeps),
        "t_final": float(run.n * dt),
        "u_max": run.u_max,
        "track_limit": run.track_limit,
        "task": run.task,
        "record_every": int(run.record_every),
    }
    return SimResult(
        t=m * dt,
        x=xs[: m.size],
        u=us[: m.size],
        u_cmd=ucs[: m.size],
        status=status.label,
        message=f"completed {run.n} control periods" if status == Status.OK else status.message,
        t_fail=None if status == Status.OK else float(k_last * dt),
        controller=name,
        controller_params=cparams,
        params=run.params,
        settings=settings,
        seed=run.seed,
        code=status,
    )
