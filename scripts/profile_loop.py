"""Where the compiled loop's time goes, instruction by instruction: a sampling profile of
``dipc.engine.run_one`` under Linux ``perf`` (docs/performance.md, "Realism ... and speed").

``perf record -e cpu-clock`` (a software clock, so it works in a VM without hardware counters)
samples the instruction pointer while the bench's DB-SMC run (paper's initial state, 10 s at
1 kHz) repeats for a few seconds, ``ideal`` or with every effect of the ``compiled-realistic``
row (``row``).  The child process writes the machine code of ``run_one`` for that signature; the
samples are then sorted into that code, the other compiled code (numba's runtime among it: an
atomic reference count taken in the loop shows up there), libm and the rest, and the hottest
instructions of ``run_one`` are printed with their disassembly (``objdump``).  A sample lands on
the instruction that waits to retire, so a long-latency instruction and the one after it collect
the samples of the work stalled behind it.

Run: ``PYTHONPATH=src python scripts/profile_loop.py [ideal|row] [seconds] [top]`` (needs ``perf``
and ``objdump``).
"""

from __future__ import annotations

import collections
import ctypes
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

N, DT = 10_000, 1e-3
CASES = ("ideal", "row")


def child(case: str, seconds: float, out: str) -> None:
    """Run the case for ``seconds`` after writing ``run_one``'s code and its address to ``out``."""
    import numba
    import numpy as np

    import dipc
    from dipc import engine
    from dipc.bench import REALISTIC_FRICTION, realistic
    from dipc.tables import paper_x0

    p = dipc.DIPCParams().replace(**REALISTIC_FRICTION) if case == "row" else dipc.DIPCParams()
    real = realistic() if case == "row" else None
    ctrl, x0, zeros = dipc.DBSMC(), paper_x0(), np.zeros(N)

    def run():
        engine.simulate_one(ctrl, x0, p, N, DT, 1, zeros, None, None, real, 1)

    run()
    # the one signature this process compiled or loaded: its realism argument rp (the fifth) is None for the ideal run
    run_one = engine.engine_of(ctrl).single.run_one
    (cres,) = (c for c in run_one.overloads.values() if (real is None) == (c.signature.args[4] == numba.none))
    addr = cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name)
    end = next(hi for lo, hi in _exec_maps() if lo <= addr < hi)  # the code up to the end of its mapping
    with open(out + ".bin", "wb") as fh:
        fh.write(ctypes.string_at(addr, end - addr))
    with open(out + ".json", "w") as fh:
        json.dump({"addr": addr, "size": end - addr}, fh)
    t = time.perf_counter()
    while time.perf_counter() - t < seconds:
        run()


def _exec_maps() -> list[tuple[int, int]]:
    spans = []
    with open("/proc/self/maps") as fh:
        for line in fh:
            f = line.split()
            if "x" in f[1]:
                lo, hi = (int(v, 16) for v in f[0].split("-"))
                spans.append((lo, hi))
    return spans


def main(argv: list[str]) -> int:
    case = argv[0] if argv else "row"
    seconds = float(argv[1]) if len(argv) > 1 else 5.0
    top = int(argv[2]) if len(argv) > 2 else 30
    if case not in CASES:
        print(f"profile_loop: case must be one of {', '.join(CASES)}, got {case!r}", file=sys.stderr)
        return 2
    for tool in ("perf", "objdump"):
        if shutil.which(tool) is None:
            print(f"profile_loop: needs {tool} on PATH", file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory() as tmp:
        data, out = os.path.join(tmp, "perf.data"), os.path.join(tmp, "code")
        cmd = [sys.executable, __file__, "--child", case, str(seconds), out]
        subprocess.run(["perf", "record", "-q", "-e", "cpu-clock", "-F", "20000", "-o", data, "--", *cmd], check=True)
        with open(out + ".json") as fh:
            meta = json.load(fh)
        script = subprocess.run(["perf", "script", "-i", data, "-F", "ip,dso"], capture_output=True, text=True)
        dis = subprocess.run(
            ["objdump", "-D", "-b", "binary", "-m", "i386:x86-64", f"--adjust-vma={meta['addr']:#x}", out + ".bin"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    report(script.stdout, dis, meta, case, top)
    return 0


def report(samples: str, dis: str, meta: dict, case: str, top: int) -> None:
    """Print the samples' shares by where they fell and the hottest instructions of ``run_one``."""
    lo, hi = meta["addr"], meta["addr"] + meta["size"]
    where: collections.Counter[str] = collections.Counter()
    at: collections.Counter[int] = collections.Counter()
    for line in samples.splitlines():
        f = line.split(None, 1)
        if not f:
            continue
        ip, dso = int(f[0], 16), (f[1] if len(f) > 1 else "")
        if lo <= ip < hi:
            where["run_one"] += 1
            at[ip] += 1
        elif "JIT" in dso or "perf-" in dso or "unknown" in dso:
            where["other compiled code (numba's runtime among it)"] += 1
        else:
            where[os.path.basename(dso.strip("()")) or "?"] += 1
    loop = where["run_one"] + where["other compiled code (numba's runtime among it)"] + where.get("libm.so.6", 0)
    print(f"{case}: {sum(where.values())} samples; shares of run_one + other compiled code + libm ({loop}):")
    for name in ("run_one", "other compiled code (numba's runtime among it)", "libm.so.6"):
        print(f"  {name}: {100 * where.get(name, 0) / max(loop, 1):.1f} %")
    code = {}
    for line in dis.splitlines():
        m = re.match(r"\s*([0-9a-f]+):\s+(?:[0-9a-f]{2} )+\s*(.*)", line)
        if m:
            code[int(m.group(1), 16)] = m.group(2).strip()
    print(f"the {top} hottest instructions of run_one (offset, share of run_one's samples):")
    for ip, n in at.most_common(top):
        print(f"  {ip - lo:#7x} {100 * n / max(where['run_one'], 1):5.1f} %  {code.get(ip, '?')}")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        child(sys.argv[2], float(sys.argv[3]), sys.argv[4])
    else:
        raise SystemExit(main(sys.argv[1:]))
