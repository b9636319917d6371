"""The text of the tuned-vs-tuned report (``docs/tuned-vs-tuned.md``): one function per section,
every number from the measurements :func:`dipc.tuning.compare.write_comparison` passes in."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..controllers import ControllerBase, make_controller
from ..reproduce.studies import Config
from ..reproduce.table2 import METHODS, PAPER_TABLE2
from ..tables import SIGNALS
from .costs import Cost
from .space import TUNABLE, make_space

__all__ = ["Measured", "LABELS", "markdown"]

LABELS = {"dbsmc": "DB-SMC", "lqr": "LQR", "smc": "SMC"}


@dataclass(frozen=True)
class Measured:
    """Everything the report prints; keys of the dicts are ``NAME/default`` and ``NAME/tuned``."""

    table2: dict[str, dict[str, Any]]
    in_sample: dict[str, tuple[float, int, bool]]
    held_out: dict[str, tuple[float, int, bool]]
    roa: dict[str, tuple[float, float, float]]
    bench: dict[str, dict]
    tuned: dict[str, ControllerBase]
    records: dict[str, list[str]]
    cfg: Config
    cost: Cost
    scenarios: int
    t_final: float
    held_out_seed: int
    roa_n: int
    command: str


def _f(v: float, spec: str = "%.4g") -> str:
    return spec % v if np.isfinite(v) else "—"


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _table(head, rows) -> list[str]:
    return [_row(head), "|" + "---|" * len(head), *(_row(r) for r in rows), ""]


def _intro(m: Measured) -> list[str]:
    out = [
        "# Tuned against tuned: DB-SMC, LQR and SMC, default and tuned\n",
        f"Regenerate: `{m.command}` (a few minutes on 2 cores; no tuning: the tuned parameters are read from "
        "`docs/tuned/*.toml`).  Every number below is computed by that command.\n",
        "Each controller appears twice: with the paper's (DB-SMC) or dipc's default (LQR: Bryson's rule; "
        "SMC: docs/controllers.md) parameters, and with the parameters `dipc tune` found for the same cost, "
        "the same scenario set and the same budget (docs/tuning.md).  What changes between the two rows of a "
        "law is due to the tuning; what still differs between the tuned rows is due to the method.\n",
        "## How the tuned parameters were found\n",
    ]
    out += [f"* `docs/tuned/{name}.toml`: " + " ".join(m.records[name]) for name in TUNABLE]
    return out + [""]


def _parameters(m: Measured) -> list[str]:
    rows = []
    for name in TUNABLE:
        space = make_space(make_controller(name))
        d, t = space.start(), make_space(m.tuned[name]).start()
        for p in space.params:
            z = p.to_unit(min(max(t[p.name], p.low), p.high))
            edge = "low" if z <= 0.01 else "high" if z >= 0.99 else ""
            rows.append([name, p.name, f"{d[p.name]:.4g}", f"{t[p.name]:.4g}", f"{p.low:g} - {p.high:g}", edge])
    return [
        "## The parameters\n",
        "Default and tuned values; `at bound`: the tuned value lies within 1 % (of the searched range, on its "
        "scale) of a bound of the default search space (docs/tuning.md), i.e. the optimum may lie beyond it.\n",
        *_table(["controller", "parameter", "default", "tuned", "bounds", "at bound"], rows),
    ]


def _table2(m: Measured) -> list[str]:
    c = m.cfg
    head = ["controller", "status", "peak abs(u) [N]", "chattering [N/s]"]
    head += [f"{s} {q}" for s in SIGNALS for q in ("NMAE", "NRMSE", "IAE")]
    rows = []
    for k, t in m.table2.items():
        cells = [k, t["status"], _f(t["peak_u"], "%.2f"), _f(t["chattering"], "%.4g")]
        rows.append(cells + [_f(t[s][q], "%.4f") for s in SIGNALS for q in ("nmae", "nrmse", "iae")])
    for method, label in METHODS.items():
        cells = [f"paper, {label}", "", "", ""]
        for s in SIGNALS:
            a, b = PAPER_TABLE2[(s, method)]
            cells += [f"{a:.4f}", f"{b:.4f}", ""]
        rows.append(cells)
    return [
        "## Table 2's metrics (paper initial state)\n",
        f"Protocol of docs/reproduction.md: run of {c.t_sim:g} s, metrics over the first {c.t_table:g} s, "
        f"dt = {c.dt:g} s, reference 0, NMAE/NRMSE normalised by each signal's range (eq. 26-27).  The "
        "paper's own Table 2 values are in the last rows.  Lower is better; docs/reproduction.md explains why "
        "NMAE/NRMSE reward a larger swing, so IAE is printed beside them.  Chattering: total variation of u per "
        "second (docs/metrics.md); the tuning cost does not weight it.\n",
        *_table(head, rows),
        "![responses](tuned-vs-tuned.png)\n",
    ]


def _costs(m: Measured) -> list[str]:
    w = ", ".join(f"{k} = {v:g}" for k, v in m.cost.weights().items())
    rows = [[k, _f(a[0]), a[1], _f(m.held_out[k][0]), m.held_out[k][1]] for k, a in m.in_sample.items()]
    return [
        "## The tuning cost over the scenario set, in sample and held out\n",
        f"Cost `{m.cost.name}` ({w}; docs/tuning.md), mean over {m.scenarios} scenarios of {m.t_final:g} s.  In "
        f"sample: the tuning set (scenario seed 0).  Held out: a set drawn the same way with scenario seed "
        f"{m.held_out_seed}, never seen by the tuner.  `failed`: runs of the set in which a pendulum fell or the "
        "state diverged.\n",
        *_table(["controller", "cost, in sample", "failed", "cost, held out", "failed"], rows),
    ]


def _roa(m: Measured) -> list[str]:
    from ..sweeps import DEFAULT_RANGES, DEFAULT_SWEEP_T_FINAL

    (a0, a1), (b0, b1) = DEFAULT_RANGES["phi1"], DEFAULT_RANGES["phi2"]
    rows = [[k, f"{a:.4f}", f"{lo:.4f} - {hi:.4f}"] for k, (a, lo, hi) in m.roa.items()]
    return [
        "## Region of attraction\n",
        f"`dipc.sweeps.roa_grid` (as `dipc roa`): initial `(phi1, phi2)` on a {m.roa_n} x {m.roa_n} grid over "
        f"[{a0:g}, {a1:g}] x [{b0:g}, {b1:g}] rad, the cart and velocities at 0, nominal plant, "
        f"{DEFAULT_SWEEP_T_FINAL:g} s, the sweeps' default success criterion (`dipc.sweeps.Success`: no fall, "
        "and upright at rest within its bands at the end).  Area = fraction of successful grid points x the "
        "box's area; the interval is the 95 % Wilson interval of the fraction, scaled.\n",
        *_table(["controller", "ROA area [rad^2]", "95 % interval"], rows),
    ]


def _bench(m: Measured) -> list[str]:
    crits = list(next(iter(m.bench.values()))["criteria"])
    rows = [
        [k, f"{b['overall']:.3f}", *(f"{b['criteria'][c]['score']:.2f}" for c in crits)] for k, b in m.bench.items()
    ]
    return [
        "## Benchmark score\n",
        "`dipc.sweeps.benchmark.benchmark` (as `dipc benchmark`, seed 0): each criterion sweeps one effect over "
        "its severities from the paper's initial state; a deterministic criterion scores the fraction of its "
        "runs that succeed, a stochastic one the fraction of its levels at which more than half of the "
        "repetitions succeed; overall = the mean over the criteria (1 is best).\n",
        *_table(["controller", "overall", *crits], rows),
    ]


def _reading(m: Measured) -> list[str]:
    """Sentences generated from the numbers (nothing typed in)."""

    def order(d, key):
        return [LABELS[n] for n in sorted(TUNABLE, key=lambda n: key(d[f"{n}/tuned"]))]

    out = ["## Reading\n"]
    for n in TUNABLE:
        a, b = m.in_sample[f"{n}/default"][0], m.in_sample[f"{n}/tuned"][0]
        c, d = m.held_out[f"{n}/default"][0], m.held_out[f"{n}/tuned"][0]
        ra, rb = m.roa[f"{n}/default"][0], m.roa[f"{n}/tuned"][0]
        sa, sb = m.bench[f"{n}/default"]["overall"], m.bench[f"{n}/tuned"]["overall"]
        out.append(
            f"- {LABELS[n]}: tuning changes the in-sample cost by a factor {b / a:.3g} and the held-out cost by "
            f"{d / c:.3g}; the ROA area goes from {ra:.3f} to {rb:.3f} rad^2 ({'larger' if rb > ra else 'smaller'}) "
            f"and the benchmark score from {sa:.3f} to {sb:.3f}."
        )
    cost = lambda v: v[0]  # noqa: E731
    out.append(
        f"- Tuned against tuned, cost in sample: {' < '.join(order(m.in_sample, cost))}; held out: "
        f"{' < '.join(order(m.held_out, cost))} (lowest first)."
    )
    out.append(f"- ROA area of the tuned laws, largest first: {' > '.join(order(m.roa, lambda v: -v[0]))}.")
    out.append(
        f"- Benchmark score of the tuned laws, highest first: {' > '.join(order(m.bench, lambda v: -v['overall']))}."
    )
    return out + [""]


def markdown(m: Measured) -> str:
    parts = [_intro, _parameters, _table2, _costs, _roa, _bench, _reading]
    return "\n".join(line for part in parts for line in part(m))
