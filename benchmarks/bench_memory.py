"""Peak resident memory of ``bhadyn run`` against the simulated time.

Runs ``bhadyn run --duration T --out DIR --quiet`` as a subprocess for each T and prints,
per run, the wall time, the peak resident set size and the size of ``result.nc``. The peak
is the largest resident set of the command and of the output worker it forks (the
``ru_maxrss`` that ``wait4`` reports for the process and the children it waited for, as
``/usr/bin/time -v`` does), in MB (2**20 bytes).

    python benchmarks/bench_memory.py                       # T = 9.5 (the default), 30, 60, 120 s
    python benchmarks/bench_memory.py --durations 300 3600
    python benchmarks/bench_memory.py --src /tmp/base/src   # another source tree (PYTHONPATH)

``--src`` runs the command from another checkout's ``src`` folder with the same interpreter,
e.g. the commit before a change (``git archive HEAD~1 src | tar -x -C /tmp/base``), so that
before and after are measured on the same machine in one sitting.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The command line, run by the interpreter of this script.
BHADYN = [sys.executable, "-c", "from bhadyn.cli import app; app()"]


def measure(duration: float | None, src: str | None) -> tuple[float, float, float, float]:
    """(simulated s, wall s, peak resident MB, result.nc MB) of one ``bhadyn run`` of
    ``duration`` s (None: the model's own duration)."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    if src is not None:
        env["PYTHONPATH"] = src
    with tempfile.TemporaryDirectory(prefix="bench-memory-") as tmp:
        out = Path(tmp) / "run"
        args = [*BHADYN, "run", "--out", str(out), "--quiet"]
        if duration is not None:
            args += ["--duration", f"{duration:g}"]
        start = time.perf_counter()
        proc = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            raise SystemExit(f"bhadyn run --duration {duration} exited {proc.returncode}")
        size = (out / "result.nc").stat().st_size / 2**20
        simulated = float(json.loads((out / "summary.json").read_text())["time_reached_s"])
    return simulated, wall, usage.ru_maxrss / 1024, size  # ru_maxrss: kB on Linux


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--durations",
        type=float,
        nargs="+",
        default=[0.0, 30.0, 60.0, 120.0],
        help="simulated times, s (0: the model's own, 9.5 s for the default model)",
    )
    parser.add_argument("--src", default=None, help="source tree to run (PYTHONPATH)")
    args = parser.parse_args()
    print("| simulated s | wall s | peak RSS MB | result.nc MB | MB per simulated s |")
    print("|---|---|---|---|---|")
    base: tuple[float, float] | None = None  # the first run: the growth is counted from it
    for t in args.durations:
        simulated, wall, peak, size = measure(t or None, args.src)
        slope = ""
        if base is not None and simulated > base[0]:
            slope = f"{(peak - base[1]) / (simulated - base[0]):.3f}"
        if base is None:
            base = (simulated, peak)
        print(f"| {simulated:g} | {wall:.1f} | {peak:.0f} | {size:.1f} | {slope} |", flush=True)


if __name__ == "__main__":
    main()
