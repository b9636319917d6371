"""Tuned against tuned: each controller with its paper/default parameters and with the parameters
tuned by ``dipc tune`` (committed under ``docs/tuned/``), side by side.

Measures, all recomputed from runs on every call (nothing measured is stored):

* Table 2's protocol (``docs/reproduction.md``): the paper's initial state, the reproduction's
  :class:`dipc.reproduce.studies.Config` (run ``t_sim``, table horizon ``t_table``, ``dt``), NMAE
  and NRMSE of x0, phi1, phi2 (eq. 26-27) with IAE and the range beside them, and whether the run
  completed;
* the tuning cost over the tuning scenario set (in sample) and over a held-out set drawn with
  another scenario seed (out of sample), with the number of failed runs.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.metrics import force_metrics, iae, nmae, nrmse, truncate
from ..controllers import ControllerBase, make_controller
from ..params import DIPCParams
from ..reproduce.studies import Config
from ..reproduce.table2 import METHODS, PAPER_TABLE2
from ..simulate import simulate
from ..tables import SIGNALS, STATE_INDEX, paper_x0
from .costs import Cost
from .files import write_text
from .problem import Problem, evaluate
from .scenarios import make_scenarios
from .space import TUNABLE, make_space

__all__ = ["load_controller", "write_comparison", "table2_measures", "HELD_OUT_SEED"]

#: Scenario seed of the held-out set (the tuning runs use scenario seed 0).
HELD_OUT_SEED = 1
#: Points per axis of the ROA grid.
ROA_GRID = 41
_LABELS = {"dbsmc": "DB-SMC", "lqr": "LQR", "smc": "SMC"}


def load_controller(path: str | Path) -> tuple[ControllerBase, dict[str, Any]]:
    """The controller of a ``best.toml`` (its ``[controller]`` table, ``[model]`` if any) and the file's
    header comment lines (the tuning record)."""
    path = Path(path)
    text = path.read_text()
    data = tomllib.loads(text)
    ctrl = dict(data.get("controller", {}))
    name = ctrl.pop("name", None)
    if name is None:
        raise ValueError(f"--compare: {path} has no [controller] name")
    model = DIPCParams.from_mapping({**data.get("plant", {}), **data.get("model", {})}, source=str(path))
    settings = {k: (",".join(str(x) for x in v) if isinstance(v, list) else str(v)) for k, v in ctrl.items()}
    header = [line[2:] for line in text.splitlines() if line.startswith("# ")]
    return make_controller(name, settings, model), {"header": header}


def table2_measures(controller: ControllerBase, cfg: Config) -> dict[str, Any]:
    """Table 2's measures of one controller: ``{signal: {nmae, nrmse, iae, range}}`` and the status."""
    res = simulate(controller, paper_x0(), t_final=cfg.t_sim, dt=cfg.dt)
    r = truncate(res, cfg.t_table)
    out: dict[str, Any] = {"status": res.status if (res.t_fail is None or res.t_fail <= cfg.t_table) else "ok"}
    for s in SIGNALS:
        y = r.x[:, STATE_INDEX[s]]
        out[s] = {"nmae": nmae(y), "nrmse": nrmse(y), "iae": iae(r.t, y), "range": float(np.ptp(y))}
    out["peak_u"] = float(np.max(np.abs(r.u)))
    out["chattering"] = float(force_metrics(r.t, r.u)["chattering"])
    out["result"] = r
    return out


def response_figure(t2: dict[str, dict[str, Any]], path: Path) -> None:
    """x0, phi1, phi2 and u of every run of Table 2's protocol (default dashed, tuned solid)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import atomic_write

    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    colors = {"dbsmc": "tab:blue", "lqr": "tab:orange", "smc": "tab:green"}
    for key, m in t2.items():
        name, which = key.split("/")
        r = m["result"]
        style = {"color": colors[name], "ls": "-" if which == "tuned" else "--", "lw": 1.2}
        for ax, y in zip(axes, [r.x[:, STATE_INDEX[s]] for s in SIGNALS] + [r.u]):
            ax.plot(r.t, y, label=f"{_LABELS[name]} {which}", **style)
    for ax, label in zip(axes, ("x0 [m]", "phi1 [rad]", "phi2 [rad]", "u [N]")):
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(ncol=3, fontsize=8)
    axes[-1].set_xlabel("time t [s]")
    axes[0].set_title("Paper initial state: default (dashed) and tuned (solid) parameters")
    fig.tight_layout()
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=100), mode="wb")
    plt.close(fig)


def _cost_row(controllers: dict[str, ControllerBase], cost: Cost, scenario_seed: int, n: int, t_final: float):
    """Mean cost and failed runs of each controller over one scenario set (one batch call per law)."""
    sc = make_scenarios(n, scenario_seed, t_final=t_final)
    out = {}
    for key, c in controllers.items():
        space = make_space(c)
        ev = evaluate(Problem(space, cost, sc), [space.start()])
        out[key] = (float(ev.cost[0]), int(ev.failed[0]), bool(ev.rejected[0]))
    return out


def roa_areas(controllers: dict[str, ControllerBase], shape: int) -> dict[str, tuple[float, float, float]]:
    """Region of attraction in the ``(phi1, phi2)`` plane (:func:`dipc.sweeps.roa_grid`, its default
    ranges, horizon and success criterion) on a ``shape x shape`` grid: ``(area [rad^2], Wilson 95 %
    low, high)`` per controller."""
    from ..sweeps import DEFAULT_RANGES, roa_grid

    res = roa_grid(controllers, axes=("phi1", "phi2"), shape=(shape, shape))
    box = np.prod([DEFAULT_RANGES[a][1] - DEFAULT_RANGES[a][0] for a in ("phi1", "phi2")])
    return {
        n: (float(res.fraction[i] * box), *(float(v * box) for v in res.interval(i))) for i, n in enumerate(res.names)
    }


def _f(v: float, spec: str = "%.4g") -> str:
    return spec % v if np.isfinite(v) else "—"


def write_comparison(
    tuned_dir: str | Path,
    out_dir: str | Path,
    *,
    command: str,
    scenarios: int = 50,
    t_final: float = 10.0,
    quick: bool = False,
    roa_grid_n: int = ROA_GRID,
) -> Path:
    """``tuned-vs-tuned.md`` in ``out_dir`` from ``tuned_dir/{dbsmc,lqr,smc}.toml``: scenario sets of
    ``scenarios`` runs of ``t_final`` s (the tuning's defaults), Table 2 as the reproduction runs it
    (``quick``: its short version, for tests), the ROA on a ``roa_grid_n`` square grid."""
    tuned_dir, out_dir = Path(tuned_dir), Path(out_dir)
    tuned: dict[str, ControllerBase] = {}
    records: dict[str, list[str]] = {}
    for name in TUNABLE:
        path = tuned_dir / f"{name}.toml"
        if not path.is_file():
            raise ValueError(f"--compare: {path} is missing (the best.toml of 'dipc tune --controller {name}')")
        tuned[name], info = load_controller(path)
        if tuned[name].name != name:
            raise ValueError(f"--compare: {path} holds a {tuned[name].name!r} controller, not {name!r}")
        records[name] = info["header"]
    default = {name: make_controller(name) for name in TUNABLE}
    cfg = Config.make(quick=quick)
    cost = Cost()
    n = scenarios
    every = {
        f"{name}/{which}": c for name in TUNABLE for which, c in (("default", default[name]), ("tuned", tuned[name]))
    }
    t2 = {k: table2_measures(c, cfg) for k, c in every.items()}
    ins = _cost_row(every, cost, 0, n, t_final)
    outs = _cost_row(every, cost, HELD_OUT_SEED, n, t_final)
    roa = roa_areas(every, roa_grid_n)
    out_dir.mkdir(parents=True, exist_ok=True)
    response_figure(t2, out_dir / "tuned-vs-tuned.png")
    path = out_dir / "tuned-vs-tuned.md"
    write_text(path, _markdown(t2, ins, outs, roa, roa_grid_n, tuned, records, cfg, cost, n, t_final, command))
    return path


def _reading(ins, outs, roa) -> list[str]:
    """Sentences generated from the numbers (nothing typed in)."""

    def order(d, i=0):
        return " < ".join(_LABELS[n] for n in sorted(TUNABLE, key=lambda n: d[f"{n}/tuned"][i]))

    out = []
    for n in TUNABLE:
        a, b = ins[f"{n}/default"][0], ins[f"{n}/tuned"][0]
        c, d = outs[f"{n}/default"][0], outs[f"{n}/tuned"][0]
        ra, rb = roa[f"{n}/default"][0], roa[f"{n}/tuned"][0]
        out.append(
            f"- {_LABELS[n]}: tuning changes the in-sample cost by a factor {b / a:.3g} and the held-out cost by "
            f"{d / c:.3g}; the ROA area goes from {ra:.3f} to {rb:.3f} rad^2 ({'larger' if rb > ra else 'smaller'})."
        )
    out.append(f"- Tuned against tuned, cost in sample: {order(ins)}; held out: {order(outs)} (lowest first).")
    out.append(f"- ROA area of the tuned laws, largest first: {' > '.join(reversed(order(roa).split(' < ')))}.")
    return out


def _markdown(
    t2, ins, outs, roa, roa_n, tuned, records, cfg: Config, cost: Cost, n: int, t_final: float, command: str
) -> str:
    keys = list(t2)
    lines = [
        "# Tuned against tuned: DB-SMC, LQR and SMC, default and tuned\n",
        f"Regenerate: `{command}` (1-2 minutes on 2 cores; no tuning: the tuned parameters are read from "
        "`docs/tuned/*.toml`).  Every number below is computed by that command.\n",
        "Each controller appears twice: with the paper's (DB-SMC) or dipc's default (LQR: Bryson's rule; "
        "SMC: docs/controllers.md) parameters, and with the parameters `dipc tune` found for the same cost, "
        "the same scenario set and the same budget (docs/tuning.md).  What changes between the two rows of a "
        "law is due to the tuning; what still differs between the tuned rows is due to the method.\n",
        "## How the tuned parameters were found\n",
    ]
    for name in TUNABLE:
        lines.append(f"* `docs/tuned/{name}.toml`: " + " ".join(records[name]))
    lines += ["", "## The parameters\n"]
    lines += [
        "Default and tuned values; `at bound`: the tuned value lies within 1 % (of the searched range, on its "
        "scale) of a bound of the default search space (docs/tuning.md), i.e. the optimum may lie beyond it.\n",
        "| controller | parameter | default | tuned | bounds | at bound |",
        "|---|---|---|---|---|---|",
    ]
    for name in TUNABLE:
        space = make_space(make_controller(name))
        d, t = space.start(), make_space(tuned[name]).start()
        for p in space.params:
            z = p.to_unit(min(max(t[p.name], p.low), p.high))
            edge = "low" if z <= 0.01 else "high" if z >= 0.99 else ""
            lines.append(f"| {name} | {p.name} | {d[p.name]:.4g} | {t[p.name]:.4g} | {p.low:g} - {p.high:g} | {edge} |")
    lines += [
        "",
        "## Table 2's metrics (paper initial state)\n",
        f"Protocol of docs/reproduction.md: run of {cfg.t_sim:g} s, metrics over the first {cfg.t_table:g} s, "
        f"dt = {cfg.dt:g} s, reference 0, NMAE/NRMSE normalised by each signal's range (eq. 26-27).  The "
        "paper's own Table 2 values are in the last rows.  Lower is better for every column but the range; "
        "docs/reproduction.md explains why NMAE/NRMSE reward a larger swing, so IAE is printed beside them.  "
        "Chattering: total variation of u per second (docs/metrics.md); the tuning cost does not weight it.\n",
    ]
    head = ["controller", "status", "peak abs(u) [N]", "chattering [N/s]"] + [
        f"{s} {m}" for s in SIGNALS for m in ("NMAE", "NRMSE", "IAE")
    ]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for k in keys:
        m = t2[k]
        cells = [k, m["status"], _f(m["peak_u"], "%.2f"), _f(m["chattering"], "%.4g")]
        cells += [_f(m[s][q], "%.4f") for s in SIGNALS for q in ("nmae", "nrmse", "iae")]
        lines.append("| " + " | ".join(cells) + " |")
    for method, label in METHODS.items():
        cells = [f"paper, {label}", "", "", ""]
        for s in SIGNALS:
            a, b = PAPER_TABLE2[(s, method)]
            cells += [f"{a:.4f}", f"{b:.4f}", ""]
        lines.append("| " + " | ".join(cells) + " |")
    w = ", ".join(f"{k} = {v:g}" for k, v in cost.weights().items())
    lines += [
        "",
        "![responses](tuned-vs-tuned.png)\n",
        "## The tuning cost over the scenario set, in sample and held out\n",
        f"Cost `{cost.name}` ({w}; docs/tuning.md), mean over {n} scenarios of {t_final:g} s.  In sample: the "
        f"tuning set (scenario seed 0).  Held out: a set drawn the same way with scenario seed {HELD_OUT_SEED}, "
        "never seen by the tuner.  `failed`: runs of the set in which a pendulum fell or the state diverged.\n",
        "| controller | cost, in sample | failed | cost, held out | failed |",
        "|---|---|---|---|---|",
    ]
    for k in keys:
        a, b = ins[k], outs[k]
        lines.append(f"| {k} | {_f(a[0])} | {a[1]} | {_f(b[0])} | {b[1]} |")
    from ..sweeps import DEFAULT_RANGES, DEFAULT_SWEEP_T_FINAL

    (a0, a1), (b0, b1) = DEFAULT_RANGES["phi1"], DEFAULT_RANGES["phi2"]
    lines += [
        "",
        "## Region of attraction\n",
        f"`dipc.sweeps.roa_grid` (as `dipc roa`): initial `(phi1, phi2)` on a {roa_n} x {roa_n} grid over "
        f"[{a0:g}, {a1:g}] x [{b0:g}, {b1:g}] rad, the cart and velocities at 0, nominal plant, {DEFAULT_SWEEP_T_FINAL:g} s, "
        "the sweeps' default success criterion (`dipc.sweeps.Success`: no fall, and upright at rest within its "
        "bands at the end).  Area = fraction of successful grid "
        "points x the box's area; the interval is the 95 % Wilson interval of the fraction, scaled.\n",
        "| controller | ROA area [rad^2] | 95 % interval |",
        "|---|---|---|",
    ]
    for k in keys:
        a, lo, hi = roa[k]
        lines.append(f"| {k} | {a:.4f} | {lo:.4f} - {hi:.4f} |")
    lines += ["", "## Reading\n", *_reading(ins, outs, roa), ""]
    lines += [
        "",
        "## What is not here yet\n",
        "The benchmark score comes from the sweeps library's scored benchmark (issue 11), not on main when "
        "this report was written; the scenario-set cost above is the same kind of measure on our own set.\n",
    ]
    return "\n".join(lines) + "\n"
