"""Tuned against tuned: each controller with its paper/default parameters and with the parameters
tuned by ``dipc tune`` (committed under ``docs/tuned/``), side by side.

Measures, all recomputed from runs on every call (nothing measured is stored):

* Table 2's protocol (``docs/reproduction.md``): the paper's initial state, the reproduction's
  :class:`dipc.reproduce.studies.Config` (run ``t_sim``, table horizon ``t_table``, ``dt``), NMAE
  and NRMSE of x0, phi1, phi2 (eq. 26-27) with IAE and the range beside them, and whether the run
  completed;
* the tuning cost over the tuning scenario set (in sample) and over a held-out set drawn with
  another scenario seed (out of sample), with the number of failed runs;
* the region-of-attraction area in the ``(phi1, phi2)`` plane (:func:`dipc.sweeps.roa_grid`) and
  the scored robustness benchmark (:func:`dipc.sweeps.benchmark.benchmark`).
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
from ..sim import simulate
from ..tables import SIGNALS, STATE_INDEX, paper_x0
from .compare_md import LABELS, Measured, markdown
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


def load_controller(path: str | Path) -> tuple[ControllerBase, dict[str, Any]]:
    """The controller of a ``best.toml`` (its ``[controller]`` table, ``[model]`` if any) and the file's
    header comment lines (the tuning record)."""
    path = Path(path)
    text = path.read_text()
    data = tomllib.loads(text)
    ctrl = dict(data.get("controller", {}))
    name = ctrl.pop("name", None)
    if name is None:
        raise ValueError(f"path: {path} has no [controller] name")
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
            ax.plot(r.t, y, label=f"{LABELS[name]} {which}", **style)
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


def benchmark_scores_of(controllers: dict[str, ControllerBase], quick: bool = False) -> dict[str, dict]:
    """The scored robustness benchmark (:func:`dipc.sweeps.benchmark.benchmark`, as ``dipc benchmark``;
    ``quick``: its short version): per controller ``{"overall": score, "criteria": {name: {"score", ...}}}``."""
    from ..sweeps.benchmark import benchmark

    return benchmark(controllers, quick=quick).summary()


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
            raise ValueError(f"tuned_dir: {path} is missing (the best.toml of 'dipc tune --controller {name}')")
        tuned[name], info = load_controller(path)
        if tuned[name].name != name:
            raise ValueError(f"tuned_dir: {path} holds a {tuned[name].name!r} controller, not {name!r}")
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
    bench = benchmark_scores_of(every, quick=quick)
    out_dir.mkdir(parents=True, exist_ok=True)
    response_figure(t2, out_dir / "tuned-vs-tuned.png")
    path = out_dir / "tuned-vs-tuned.md"
    m = Measured(
        table2=t2,
        in_sample=ins,
        held_out=outs,
        roa=roa,
        bench=bench,
        tuned=tuned,
        records=records,
        cfg=cfg,
        cost=cost,
        scenarios=n,
        t_final=t_final,
        held_out_seed=HELD_OUT_SEED,
        roa_n=roa_grid_n,
        command=command,
    )
    write_text(path, markdown(m))
    return path
