"""Speed of the transient solver (issue 9): before and after, side by side, in one process.

1. Side by side: the NumPy reference step with full Newton at fixed steps
   (``solver.kernel=numpy``, ``solver.newton=full``, ``solver.error_tolerance=off``: the
   solver as it was), the compiled step with modified Newton at fixed steps, and the defaults
   (compiled, modified Newton, error-controlled steps), on the default run (``bhadyn run``'s
   model and duration, solver only), the laboratory rig at 300 r/min (100 elements, contact
   at every node, 2 s), and the same at a fixed dt = 1e-4 s (0.5 s); wall s, simulated s per
   wall s, steps, Newton iterations per step, factorisations.
2. Cost per step against the mesh, 50–800 elements (compiled, fixed steps): the fitted
   exponent of cost ∝ n^p and the fixed part a of cost = a + b n, as a share of a step at 100
   elements.
3. ``--processes``: the whole ``bhadyn run`` process (import, solve, files, figures) and
   ``bhadyn study all --workers 2``, timed as subprocesses.
4. ``--profile``: cProfile of a short default run.

Each timed run is preceded by a short warm-up in the same process (numba's cache loaded).
Usage::

    python benchmarks/bench_transient.py                 # 1 and 2, Markdown on stdout
    python benchmarks/bench_transient.py --best-of 5 --no-scaling  # 1, best of 5 runs each
    python benchmarks/bench_transient.py --processes --profile

Results are recorded in benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import platform
import pstats
import sys
import time

import numba
import numpy as np
import scipy

from bhadyn.model import load_model
from bhadyn.solve import simulate

ELEMENTS = (50, 100, 200, 400, 800)
FIXED = "solver.error_tolerance=off"
#: The solver as it was: the NumPy reference step, full Newton, fixed steps.
BEFORE = ["solver.kernel=numpy", "solver.newton=full", FIXED]
#: The compiled step with modified Newton at fixed steps (the cost of a step).
COMPILED = ["solver.kernel=compiled", "solver.newton=modified", FIXED]
#: The defaults: compiled step, modified Newton, error-controlled steps.
AFTER: list[str] = []
VARIANTS = (
    ("NumPy, full Newton, fixed steps", BEFORE),
    ("compiled, modified Newton, fixed steps", COMPILED),
    ("default: compiled, modified Newton, error control", AFTER),
)
CASES = (
    ("default run", None, [], None),
    ("lab rig, 300 r/min", "lab-rig", ["operation.rpm=300"], 2.0),
    (
        "lab rig, 300 r/min, fixed dt 1e-4 s",
        "lab-rig",
        ["operation.rpm=300", "solver.dt=1e-4", FIXED],
        0.5,
    ),
)


def timed_run(
    source: str | None, overrides: list[str], duration: float | None, best_of: int = 1
) -> dict:
    model = load_model(source, overrides)
    simulate(model, duration=0.01)  # warm-up: numba's cache, first allocations
    wall = float("inf")
    for _ in range(max(best_of, 1)):
        start = time.perf_counter()
        sol = simulate(model, duration=duration)
        wall = min(wall, time.perf_counter() - start)
    st = sol.stats
    return {
        "status": sol.status.name,
        "n_node": int(sol.s.size),
        "wall_s": wall,
        "simulated_s": float(st["simulated_time_s"]),
        "steps": int(st["steps"]),
        "rejected": int(st["rejected_steps"]),
        "newton": int(st["newton_iterations"]),
        "factorisations": int(st["factorisations"]),
    }


def side_by_side(best_of: int = 1) -> str:
    out = (
        f"**Before and after** (solver only, one process, one thread, best of {best_of})\n\n"
        "| case | step | wall s | simulated s / wall s | steps | Newton/step "
        "| factorisations | speed-up |\n|---|---|---|---|---|---|---|---|\n"
    )
    for name, source, over, duration in CASES:
        variants = VARIANTS if FIXED not in over else VARIANTS[:2]
        runs = [
            (label, timed_run(source, [*over, *sets], duration, best_of))
            for label, sets in variants
        ]
        before = runs[0][1]
        for label, r in runs:
            gain = before["wall_s"] / r["wall_s"]
            out += (
                f"| {name} | {label} | {r['wall_s']:.2f} | {r['simulated_s'] / r['wall_s']:.2f} "
                f"| {r['steps']} | {r['newton'] / r['steps']:.2f} | {r['factorisations']} "
                f"| {gain:.1f}× |\n"
            )
    return out


def scaling(duration: float, repeat: int) -> str:
    rows = []
    for n in ELEMENTS:
        over = ["operation.rpm=300", f"numerics.elements={n}", *COMPILED]
        best = min(
            (timed_run("lab-rig", over, duration) for _ in range(repeat)),
            key=lambda r: r["wall_s"],
        )
        best["elements"] = n
        rows.append(best)
    n_elem = np.array([r["elements"] for r in rows], dtype=float)
    per_step = np.array([r["wall_s"] / r["steps"] for r in rows])
    per_newton = np.array([r["wall_s"] / r["newton"] for r in rows])
    p_step = np.polyfit(np.log(n_elem), np.log(per_step), 1)[0]
    p_newton = np.polyfit(np.log(n_elem), np.log(per_newton), 1)[0]
    p_tail = np.polyfit(np.log(n_elem[-3:]), np.log(per_step[-3:]), 1)[0]
    b, a = np.polyfit(n_elem, per_step, 1)
    fixed_share = a / (a + 100 * b)
    out = (
        f"**Cost against the mesh** ({duration:g} s simulated each, best of {repeat})\n\n"
        "| elements | nodes | steps | rejected | Newton/step | wall s | ms / step "
        "| ms / Newton it. |\n|---|---|---|---|---|---|---|---|\n"
    )
    for r, c, cn in zip(rows, per_step, per_newton, strict=True):
        out += (
            f"| {r['elements']} | {r['n_node']} | {r['steps']} | {r['rejected']} | "
            f"{r['newton'] / r['steps']:.2f} | {r['wall_s']:.2f} | {1e3 * c:.3f} | "
            f"{1e3 * cn:.3f} |\n"
        )
    out += (
        f"\nFitted growth exponent (cost per step ∝ n_elem^p): p = {p_step:.2f} over "
        f"{ELEMENTS[0]}–{ELEMENTS[-1]} elements, {p_tail:.2f} over {ELEMENTS[1]}–{ELEMENTS[-1]}; "
        f"per Newton iteration p = {p_newton:.2f}. Linear fit cost = a + b n: "
        f"a = {1e6 * a:.1f} µs, b = {1e6 * b:.3f} µs per element; the fixed part is "
        f"{100 * fixed_share:.0f} % of a step at 100 elements.\n"
    )
    return out


def processes(repeats: int = 5) -> str:
    """Whole CLI processes as subprocesses: ``bhadyn run`` with its output worker (the
    default) and with ``BHADYN_SERIAL_OUTPUT=1`` (files written after the solve), alternated,
    median of ``repeats``; ``bhadyn study all --workers 2`` once."""
    import statistics
    import subprocess
    import tempfile

    run = ["bhadyn", "run", "--out", "{tmp}/run", "--quiet"]
    study = ["bhadyn", "study", "all", "--workers", "2", "--out", "{tmp}/all", "--quiet"]
    serial = {**os.environ, "BHADYN_SERIAL_OUTPUT": "1"}
    cases = (
        ("bhadyn run (default: output worker)", run, None, repeats),
        ("bhadyn run, BHADYN_SERIAL_OUTPUT=1", run, serial, repeats),
        ("bhadyn study all --workers 2", study, None, 1),
    )
    walls: dict[str, list[float]] = {label: [] for label, *_ in cases}
    codes: dict[str, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeats):
            for label, cmd, env, n in cases:
                if i >= n:
                    continue
                start = time.perf_counter()
                done = subprocess.run(
                    [c.format(tmp=tmp) for c in cmd], capture_output=True, text=True, env=env
                )
                walls[label].append(time.perf_counter() - start)
                codes[label] = done.returncode
    out = "**Whole processes**\n\n| command | wall s (median) | all runs | exit |\n"
    out += "|---|---|---|---|\n"
    for label, values in walls.items():
        runs = ", ".join(f"{v:.2f}" for v in values)
        out += f"| `{label}` | {statistics.median(values):.2f} | {runs} | {codes[label]} |\n"
    return out


def profile(duration: float, top: int) -> str:
    model = load_model(None, [])
    prof = cProfile.Profile()
    prof.enable()
    simulate(model, duration=duration)
    prof.disable()
    buf = io.StringIO()
    stats = pstats.Stats(prof, stream=buf).sort_stats("tottime")
    stats.print_stats(top)
    text = buf.getvalue()
    # keep the table part of pstats' report
    start = text.find("   ncalls")
    return (
        f"**Profile** (default model, {duration:g} s simulated, top {top} by own time)\n\n"
        "```\n" + text[start:].rstrip() + "\n```\n"
    )


def machine() -> str:
    return (
        f"Python {platform.python_version()}, NumPy {np.__version__}, SciPy {scipy.__version__}, "
        f"numba {numba.__version__}, "
        f"{os.cpu_count()} CPUs ({platform.processor() or platform.machine()})"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scaling-duration", type=float, default=1.0, help="s per mesh")
    parser.add_argument("--repeat", type=int, default=1, help="runs per mesh (best kept)")
    parser.add_argument("--no-default", action="store_true", help="skip the side-by-side table")
    parser.add_argument(
        "--best-of", type=int, default=1, help="side by side: runs per case (best kept)"
    )
    parser.add_argument("--processes", action="store_true", help="time whole CLI processes")
    parser.add_argument("--no-scaling", action="store_true", help="skip the mesh scaling")
    parser.add_argument("--profile", action="store_true", help="cProfile a short run")
    parser.add_argument("--profile-duration", type=float, default=1.0)
    parser.add_argument("--top", type=int, default=15)
    args = parser.parse_args(argv)

    print(machine() + "\n")
    if not args.no_default:
        print(side_by_side(args.best_of))
    if not args.no_scaling:
        print(scaling(args.scaling_duration, args.repeat))
    if args.processes:
        print(processes())
    if args.profile:
        print(profile(args.profile_duration, args.top))
    return 0


if __name__ == "__main__":
    sys.exit(main())
