"""The delay margin of each controller's linearized loop against a simulated delay sweep.

For DB-SMC, LQR and SMC with their default gains: the margins of the loop broken at the plant
input (``dipc.analysis.margins``) and, sweeping the measurement delay of ``dipc.Realism`` period by
period around the delay margin, the first delay at which the nonlinear loop (1 ms periods, from a
0.01 rad tilt, 20 s) no longer settles.  The zero-order hold adds about half a period of lag, so
the first failing delay is expected within one period of the margin.  Run from the repository root::

    python examples/delay_margin_sweep.py
"""

from __future__ import annotations

import numpy as np

import dipc
from dipc.analysis.margins import controller_margins

DT = 1e-3


def settles(controller, periods: int) -> bool:
    x0 = np.array([0.0, 0.0, 0.01, 0.0, 0.0, 0.0])
    run = dipc.simulate(controller, x0, t_final=20.0, dt=DT, realism=dipc.Realism(delay=periods * DT))
    return run.status == "ok" and np.max(np.abs(run.x[-2000:, 2])) < np.max(np.abs(run.x[:2000, 2]))


def main() -> int:
    print("controller  gain margins      phase [deg]  delay margin [ms]  first delay that does not settle [periods of 1 ms]")
    for name in ("dbsmc", "lqr", "smc"):
        ctrl = dipc.make_controller(name)
        m = controller_margins(ctrl)
        centre = int(m.delay_s / DT)
        first_bad = next(p for p in range(max(centre - 3, 0), centre + 10) if not settles(ctrl, p))
        print(
            f"{name:<10}  x{m.gain_lower:.4g} .. x{m.gain_upper:.4g}  {m.phase_deg:11.2f}  {1e3 * m.delay_s:17.2f}  {first_bad}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
