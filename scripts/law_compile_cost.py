"""What a new law costs before its first run: the compile in a fresh cache, then the cache's reload.

    .venv/bin/python scripts/law_compile_cost.py [--law examples/user_lqr.py:lqr]

Runs three fresh processes on one empty cache directory (``DIPC_CACHE_DIR``): the first compiles the
engine for the law (a single run and a batch), the second and third find it in the cache.  Each
prints the wall time of its first ``dipc.simulate`` and first ``dipc.simulate_batch``
(docs/custom-controllers.md, "What it costs").
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

CHILD = """
import json, sys, time
import numpy as np
import dipc
from dipc.sim import simulate_batch
from dipc.controllers import make_controller
ctrl = make_controller(sys.argv[1])
t0 = time.perf_counter()
dipc.simulate(ctrl, dipc.PAPER_X0, t_final=0.01, backend="compiled")
t1 = time.perf_counter()
simulate_batch(ctrl, dipc.PAPER_X0, n_runs=4, t_final=0.01)
t2 = time.perf_counter()
print(json.dumps({"simulate_s": t1 - t0, "simulate_batch_s": t2 - t1}))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--law", default="examples/user_lqr.py:lqr", help="the law (module:attr or file.py:attr)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "DIPC_CACHE_DIR": cache}
        for label in ("fresh cache (compiles)", "second process (cache)", "third process (cache)"):
            out = subprocess.run([sys.executable, "-c", CHILD, args.law], env=env, capture_output=True, text=True)
            if out.returncode != 0:
                sys.exit(out.stderr)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            print(
                f"{label:<26} first simulate {r['simulate_s']:7.2f} s   first simulate_batch {r['simulate_batch_s']:7.2f} s"
            )


if __name__ == "__main__":
    main()
