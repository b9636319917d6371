"""The swing-up from hanging to upright: a plan at the limits (CasADi/IPOPT collocation,
:mod:`.collocation`, :mod:`.plan`), tracked by a time-varying LQR and caught
(:class:`dipc.controllers.SwingUp`), and the study of ``dipc swingup`` (:mod:`.study`).

CasADi is an optional extra (``pip install 'dipc[swingup]'``): importing this package works
without it; planning raises ``ImportError`` with that command.
"""

from __future__ import annotations

from ..controllers.swingup import SwingUp
from .plan import NoSwingUp, SwingUpPlan, open_loop_check, plan_swingup

__all__ = ["plan_swingup", "SwingUpPlan", "NoSwingUp", "open_loop_check", "SwingUp"]
