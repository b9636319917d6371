"""The simulation layer: one closed-loop run, many at once, and what they return.

* :mod:`.single`: :func:`simulate` (backend ``auto``/``compiled``/``numpy``); the compiled engine
  (:mod:`dipc.engine`) is loaded at the first compiled run.
* :mod:`.loop`: the numpy zero-order-hold loop (never imports the engine), with the integrator of
  a period as an argument (:class:`.loop.RK4` on the kernels by default); one period of it is
  :func:`.loop.applied_force` / :func:`.loop.advance`, which the Gymnasium env steps with.
* :mod:`.reference`: :func:`simulate_reference`, the same numpy loop with ``solve_ivp`` (DOP853)
  for each period (:class:`.reference.SolveIVP`).
* :mod:`.result`: :class:`SimResult`; :mod:`.arguments`: the run arguments' checks shared by one
  run and a batch, the bound on what a run stores.
* :mod:`.batch`: :func:`simulate_batch` in named steps, on :mod:`.batch_inputs` (each per-run
  argument's forms, :class:`KernelDisturbance`, :class:`PackedControllers`), :mod:`.batch_runs`
  (every input as arrays), :mod:`.batch_result` (:class:`BatchResult`) and :mod:`.batch_numpy`
  (the runs of a law numba cannot compile).

The names a user reaches for are imported from here (``from dipc.sim import simulate_batch``);
the batch's are loaded at their first use, as they load the compiled engine.
"""

from __future__ import annotations

from .reference import simulate_reference
from .result import SimResult
from .single import simulate

__all__ = [
    "simulate",
    "simulate_reference",
    "SimResult",
    "simulate_batch",
    "BatchResult",
    "KernelDisturbance",
    "PackedControllers",
    "derive_seeds",
    "stack_controllers",
]

_BATCH = {
    "simulate_batch",
    "BatchResult",
    "KernelDisturbance",
    "PackedControllers",
    "derive_seeds",
    "stack_controllers",
}


def __getattr__(name: str):
    if name in _BATCH:
        from . import batch  # noqa: PLC0415  (loads the compiled engine)

        return getattr(batch, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
