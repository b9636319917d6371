"""dipc's models as python-control systems (optional extra ``control``: ``pip install 'dipc[control]'``).

* :func:`linear_plant`: the upright linearization ``(A, B)`` as a ``control.StateSpace`` with the
  six states as outputs;
* :func:`nonlinear_plant`: the plant ``x_dot = F(x, u)`` (:func:`dipc.model.dynamics`) as a
  ``control.NonlinearIOSystem``, input the force ``u`` [N], outputs the state;
* :func:`loop`: a controller's linearized loop broken at the plant input,
  ``L(s) = -K_u (sI - A)^{-1} B`` (negative-feedback convention, so ``control.feedback(L)`` is the
  closed loop and ``control.stability_margins(L)`` applies; compare
  :func:`dipc.analysis.margins.controller_margins`, which takes the minimum over all crossovers);
* :func:`closed_loop`: the linearized closed loop ``A + B K_u`` with a force disturbance at the
  plant input as its input;
* :func:`controller_system`: the controller's full nonlinear law as a static
  ``control.NonlinearIOSystem`` from the state to ``u``, to close the loop with
  ``control.interconnect``.

State names are :data:`dipc.tables.STATE_NAMES` throughout.
"""

from __future__ import annotations

import numpy as np

try:
    import control
except ModuleNotFoundError as exc:  # pragma: no cover - depends on the installation
    raise ModuleNotFoundError(
        "dipc.interop.control needs python-control: pip install 'dipc[control]'", name=exc.name
    ) from None

from ..model import dynamics, linearize
from ..params import DIPCParams
from ..tables import STATE_NAMES

__all__ = ["linear_plant", "nonlinear_plant", "loop", "closed_loop", "controller_system"]


def linear_plant(params: DIPCParams | None = None) -> control.StateSpace:
    """``x_dot = A x + B u``, ``y = x`` about upright (:func:`dipc.model.linearize`), as a ``StateSpace``."""
    A, B = linearize(DIPCParams() if params is None else params)
    return control.ss(
        A,
        B,
        np.eye(6),
        np.zeros((6, 1)),
        inputs=["u"],
        outputs=list(STATE_NAMES),
        states=list(STATE_NAMES),
        name="dipc_linear",
    )


def nonlinear_plant(params: DIPCParams | None = None) -> control.NonlinearIOSystem:
    """The nonlinear plant ``x_dot = F(x, u)`` (:func:`dipc.model.dynamics`), ``y = x``."""
    p = DIPCParams() if params is None else params

    def update(t, x, u, _params):
        return dynamics(x, float(np.asarray(u).reshape(-1)[0]), p)

    def output(t, x, u, _params):
        return np.asarray(x, dtype=np.float64)

    return control.nlsys(update, output, inputs=["u"], outputs=list(STATE_NAMES), states=list(STATE_NAMES), name="dipc")


def _gain(controller) -> np.ndarray:
    return np.asarray(controller.gain_at_upright(), dtype=np.float64)


def loop(controller, params: DIPCParams | None = None) -> control.StateSpace:
    """``L(s) = -K_u (sI - A)^{-1} B``: the linearized loop broken at the plant input, on the plant
    ``params`` (default: the controller's model); input the force, output minus the control law."""
    A, B = linearize(controller.model if params is None else params)
    return control.ss(
        A,
        B,
        -_gain(controller)[None, :],
        0.0,
        inputs=["u"],
        outputs=["minus_u_law"],
        states=list(STATE_NAMES),
        name=f"{controller.name}_loop",
    )


def closed_loop(controller, params: DIPCParams | None = None) -> control.StateSpace:
    """The linearized closed loop ``x_dot = (A + B K_u) x + B d``, ``y = x``, with a force ``d`` [N]
    at the plant input (:func:`dipc.analysis.linear.closed_loop` gives the same ``A_cl``)."""
    A, B = linearize(controller.model if params is None else params)
    A_cl = A + np.outer(B[:, 0], _gain(controller))
    return control.ss(
        A_cl,
        B,
        np.eye(6),
        np.zeros((6, 1)),
        inputs=["d"],
        outputs=list(STATE_NAMES),
        states=list(STATE_NAMES),
        name=f"{controller.name}_closed_loop",
    )


def controller_system(controller) -> control.NonlinearIOSystem:
    """The controller's nonlinear law ``u = controller(t, x)`` as a static system (inputs the state)."""

    def output(t, x, y, _params):
        return np.array([float(controller(t, np.asarray(y, dtype=np.float64)))])

    return control.nlsys(None, output, inputs=list(STATE_NAMES), outputs=["u"], name=controller.name)
