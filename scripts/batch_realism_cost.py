"""What a batch with friction or realism costs (docs/performance.md, "Batches with friction or
realism"; docs/tuning.md, "Timing").

Two measurements, through the public ``dipc.sim.simulate_batch`` only, so the script runs on
older trees too (``git checkout REV`` and run it there to compare):

* a tuner population: 12 default LQR candidates over the 50 scenarios of ``dipc tune`` (scenario
  seed 0, 10 s), the 35 ideal and the 15 realistic scenarios apart and all 50 together;
* 400 runs of 5 s with one effect each (viscous friction, Coulomb friction, actuator lag, sensor
  noise), LQR and DB-SMC, in the default lanes and one by one (``lanes=1``).

Each time is the smaller of two calls after a warm-up.  Run:
``PYTHONPATH=src python scripts/batch_realism_cost.py``.
"""

from __future__ import annotations

import time

import numpy as np

import dipc
from dipc.sim import simulate_batch, stack_controllers
from dipc.tables import paper_x0
from dipc.tuning.scenarios import make_scenarios


def _best(fn, repeats: int = 2) -> float:
    fn()
    out = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out = min(out, time.perf_counter() - t)
    return out


def population(candidates: int = 12) -> None:
    sc = make_scenarios(50, 0)
    laws, packed, kinds = stack_controllers([dipc.LQR()] * candidates)

    def run(idx):
        S = len(idx)
        simulate_batch(
            (laws, np.repeat(packed, S, axis=0), np.repeat(kinds, S)),
            np.tile(sc.x0s[idx], (candidates, 1)),
            params=[sc.params[i] for i in idx] * candidates,
            t_final=sc.t_final,
            disturbance=[sc.disturbances[i] for i in idx] * candidates,
            realism=[sc.realisms[i] for i in idx] * candidates,
            seeds=np.tile(sc.seeds[idx], candidates),
        )

    real = [i for i, g in enumerate(sc.groups) if g == "combined"]
    ideal = [i for i, g in enumerate(sc.groups) if g != "combined"]
    print(f"tuner population, {candidates} LQR candidates x 50 scenarios:")
    for name, idx in (("ideal scenarios", ideal), ("realistic scenarios", real), ("all 50", list(range(50)))):
        print(f"  {name:20s} ({len(idx):2d}) {_best(lambda idx=idx: run(idx)):.3f} s")


def one_effect(n: int = 400) -> None:
    x0s = np.tile(paper_x0(), (n, 1))
    x0s[:, 2] += np.linspace(-0.1, 0.1, n)
    cases = {
        "viscous friction": {"params": dipc.DIPCParams(b0=0.5, b1=0.002, b2=0.002)},
        "coulomb friction": {"params": dipc.DIPCParams(b0=0.5, b1=0.002, b2=0.002, cf0=0.3, cf1=0.001, cf2=0.001)},
        "actuator lag": {"realism": dipc.Realism(tau_u=0.005)},
        "sensor noise": {"realism": dipc.Realism(noise_std=1e-4)},
    }
    print(f"{n} runs of 5 s, one effect each: default lanes / one by one (lanes=1)")
    for name, kw in cases.items():
        for ctrl in (dipc.LQR(), dipc.DBSMC()):
            t = [
                _best(lambda c=ctrl, k=kw, lanes=lanes: simulate_batch(c, x0s, t_final=5.0, seed=1, lanes=lanes, **k))
                for lanes in (dipc.engine.LANES, 1)
            ]
            print(f"  {name:17s} {ctrl.name:6s} {t[0]:.3f} s / {t[1]:.3f} s")


if __name__ == "__main__":
    population()
    one_effect()
