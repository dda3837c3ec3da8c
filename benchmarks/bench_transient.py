"""Speed of the transient solver (issue 3, "Speed").

1. The default run: the calibrated laboratory rig (100 elements, base case), ``simulate(model,
   duration=10.0)``; reports wall time, simulated seconds per wall second, steps, rejected
   steps, Newton iterations per step and factorisations (the target: under 60 s of wall time).
2. Cost per step against the mesh: 50, 100, 200, 400 elements, ``--scaling-duration`` s each
   (best of ``--repeat``), with the exponent p of a least-squares fit cost ∝ n_elem^p.
3. ``--profile``: cProfile of a short default run, top functions by own time.

Usage::

    python benchmarks/bench_transient.py              # all three, Markdown on stdout
    python benchmarks/bench_transient.py --no-default --profile

The wall times include the static solve that starts each run. Results are recorded in
benchmarks/README.md.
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

import numpy as np
import scipy

from bhadyn.model import load_model
from bhadyn.solve import simulate

ELEMENTS = (50, 100, 200, 400)


def timed_run(overrides: list[str], duration: float) -> dict:
    model = load_model(None, overrides)
    start = time.perf_counter()
    sol = simulate(model, duration=duration)
    wall = time.perf_counter() - start
    st = sol.stats
    return {
        "status": sol.status.name,
        "n_node": int(sol.s.size),
        "wall_s": wall,
        "simulated_s": st["simulated_time_s"],
        "steps": st["steps"],
        "rejected": st["rejected_steps"],
        "newton": st["newton_iterations"],
        "factorisations": st["factorisations"],
    }


def default_run(duration: float) -> str:
    r = timed_run([], duration)
    return (
        f"**Default run** (lab rig, 100 elements, `simulate(model, duration={duration:g})`, "
        "status " + r["status"] + ")\n\n"
        "| wall s | simulated s / wall s | steps | rejected | Newton it. | Newton/step "
        "| factorisations |\n|---|---|---|---|---|---|---|\n"
        f"| {r['wall_s']:.2f} | {r['simulated_s'] / r['wall_s']:.3f} | {r['steps']} | "
        f"{r['rejected']} | {r['newton']} | {r['newton'] / r['steps']:.2f} | "
        f"{r['factorisations']} |\n"
    )


def scaling(duration: float, repeat: int) -> str:
    rows = []
    for n in ELEMENTS:
        best = min(
            (timed_run([f"numerics.elements={n}"], duration) for _ in range(repeat)),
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
        f"per Newton iteration p = {p_newton:.2f}.\n"
    )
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
        f"{os.cpu_count()} CPUs ({platform.processor() or platform.machine()})"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=10.0, help="default run, s")
    parser.add_argument("--scaling-duration", type=float, default=1.0, help="s per mesh")
    parser.add_argument("--repeat", type=int, default=1, help="runs per mesh (best kept)")
    parser.add_argument("--no-default", action="store_true", help="skip the default run")
    parser.add_argument("--no-scaling", action="store_true", help="skip the mesh scaling")
    parser.add_argument("--profile", action="store_true", help="cProfile a short run")
    parser.add_argument("--profile-duration", type=float, default=1.0)
    parser.add_argument("--top", type=int, default=15)
    args = parser.parse_args(argv)

    print(machine() + "\n")
    if not args.no_default:
        print(default_run(args.duration))
    if not args.no_scaling:
        print(scaling(args.scaling_duration, args.repeat))
    if args.profile:
        print(profile(args.profile_duration, args.top))
    return 0


if __name__ == "__main__":
    sys.exit(main())
