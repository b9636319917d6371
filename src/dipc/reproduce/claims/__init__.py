"""The claims check: every quantitative or comparative claim of the paper's abstract and sections
4-6, the value our runs give, and a verdict computed from it (never typed in).

The verdict rules are in :mod:`.rules` (and ``docs/reproduction.md``); each family of claims has
its module: :mod:`.nominal` (section 4 and the design claims of section 3), :mod:`.mass` (5.1),
:mod:`.ic` (5.2), :mod:`.disturbance` (5.3), :mod:`.table` (section 6) and :mod:`.abstract`.
"""

from __future__ import annotations

from ...analysis.linear import closed_loop
from ...params import DIPCParams
from ..formatting import csv_text, md_table
from ..studies import Config, Run, find, make_controller
from .abstract import add_abstract
from .disturbance import add_dist
from .ic import add_ic
from .mass import add_mass
from .nominal import add_nominal
from .rules import CLAIM_COLUMNS, FAILS, HOLDS, UNCHECKABLE, VERDICTS, Claim, about, approx, around, within
from .table import add_table2

__all__ = [
    "Claim",
    "HOLDS",
    "FAILS",
    "UNCHECKABLE",
    "VERDICTS",
    "build_claims",
    "claims_csv",
    "claims_md",
    "CLAIM_COLUMNS",
    "about",
    "within",
    "around",
    "approx",
]


def build_claims(runs: list[Run], cfg: Config) -> list[Claim]:
    """All claims with measured values and verdicts, in a fixed order."""
    out: list[Claim] = []
    add = out.append
    nom = {c: find(runs, "nominal", c, "nominal") for c in ("dbsmc", "dbsmc-sign", "lqr", "smc")}
    db = nom["dbsmc"]
    cl = {c: closed_loop(make_controller(c), DIPCParams()) for c in ("dbsmc", "lqr", "smc")}
    add_nominal(add, nom, cl, cfg.t_sim)
    mass = [r for r in runs if r.study == "mass" and r.controller == "dbsmc"]
    if mass:
        add_mass(add, mass, cfg)
    ic = [r for r in runs if r.study == "ic" and r.controller == "dbsmc"]
    if ic:
        add_ic(add, ic, cfg, db)
    dist = [r for r in runs if r.study == "disturbance"]
    if dist:
        add_dist(add, dist, cfg, db)
    add_table2(add, runs, cfg)
    add_abstract(add, nom, cl, runs, cfg)
    return out


def claims_csv(claims: list[Claim]) -> str:
    return csv_text(CLAIM_COLUMNS, [c.row() for c in claims])


def claims_md(claims: list[Claim]) -> str:
    counts = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    head = (
        "# Claims check\n\nEvery quantitative or comparative claim of the abstract and sections 4-6 "
        "(and the two design claims of section 3 they rest on), the value our runs give, and the verdict "
        "under the tolerance rules of docs/reproduction.md.  "
        + ", ".join(f"{counts[v]} {v}" for v in VERDICTS)
        + ".\n\n"
    )
    return head + md_table(
        ["id", "section", "claim", "measured", "verdict", "reason"],
        [[c.id, c.section, c.claim, c.measured, f"**{c.verdict}**", c.reason] for c in claims],
    )
