"""Convergence and sensitivity tables of the base case (issue 3, "How it is verified").

Runs the laboratory rig at the base case of the published studies (100 r/min, WOB 0, μ 0.2)
for the start-up
ramp plus ``--revolutions`` turns, discards the first half of the record, and prints Markdown
tables of the peak-to-peak x and y ranges (mm) at 1.0 m and 0.3 m from the bit for

1. the time step ``solver.dt`` = 2e-3, 1e-3, 5e-4 s at fixed steps
   (``solver.error_tolerance = "off"``; 100 elements);
2. the error tolerance ``solver.error_tolerance`` = 1e-4, 3e-5 (the default), 1e-5;
3. the mesh ``numerics.elements`` = 50, 100, 200;
4. the friction regularisation ``wellbore.friction_velocity`` = 4e-3, 1e-3, 2.5e-4 and
   6.25e-5 m/s;
5. the contact stiffness ``wellbore.contact_stiffness`` = 1e4, 5e4, 2.5e5 and 1.25e6 N/m².

Every other setting is the default model's (error-controlled steps from dt 1e-3 s). The
output interval is 2 ms for all runs, so that the sampling of the peaks is the same whatever
the step. Each row also gives the x range at 1.0 m over the last quarter of the record only
(equal to the half-record value when the motion is stationary; smaller while a start-up
transient is still decaying), the change of x_range at 1.0 m against the previous row, the
run's steps, rejected steps, Newton iterations per step and wall time.

The default of 30 revolutions is chosen because the start-up transient of the rig decays
slowly (Rayleigh α = 0.5 1/s alone gives a time constant of 4 s, about 7 revolutions at
100 r/min): with 10 revolutions the half-record range still holds ~3 % of transient, which
shows up as a spurious sensitivity to the friction regularisation (that also damps it).

Usage::

    python scripts/convergence_table.py                 # 30 revolutions, 2 worker processes
    python scripts/convergence_table.py --revolutions 3 --jobs 1

The output is the body of the tables in docs/transient_verification.md.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from bhadyn.model import load_model
from bhadyn.solve import simulate

POSITIONS = (1.0, 0.3)
OUTPUT_INTERVAL = 2e-3  # s

FIXED = "solver.error_tolerance=off"
#: (title, key, values, overrides every row of the table shares)
STUDIES: list[tuple[str, str, list[str], tuple[str, ...]]] = [
    ("time step, fixed steps", "solver.dt", ["2e-3", "1e-3", "5e-4"], (FIXED,)),
    ("error tolerance", "solver.error_tolerance", ["1e-4", "3e-5", "1e-5"], ()),
    ("mesh", "numerics.elements", ["50", "100", "200"], ()),
    (
        "friction regularisation",
        "wellbore.friction_velocity",
        ["4e-3", "1e-3", "2.5e-4", "6.25e-5"],
        (),
    ),
    ("contact stiffness", "wellbore.contact_stiffness", ["1e4", "5e4", "2.5e5", "1.25e6"], ()),
]


def run_case(overrides: tuple[str, ...], revolutions: float) -> dict:
    """One base-case run; ranges in mm at POSITIONS."""
    model = load_model(None, list(overrides))  # the default, calibrated rig
    duration = model.operation.ramp_time + revolutions * 60.0 / model.operation.rpm
    start = time.perf_counter()
    sol = simulate(model, duration=duration, output_interval=OUTPUT_INTERVAL)
    wall = time.perf_counter() - start
    row = {
        "overrides": overrides,
        "status": sol.status.name,
        "steps": sol.stats["steps"],
        "rejected": sol.stats["rejected_steps"],
        "newton_per_step": sol.stats["newton_iterations"] / max(sol.stats["steps"], 1),
        "wall_s": wall,
        "simulated_s": sol.stats["simulated_time_s"],
    }
    for s in POSITIONS:
        t, x, y = sol.trajectory(s)
        keep = t >= duration / 2
        row[f"x{s}"] = 1e3 * float(np.ptp(x[keep]))
        row[f"y{s}"] = 1e3 * float(np.ptp(y[keep]))
        if s == 1.0:
            late = t >= 0.75 * duration
            row["x1.0_late"] = 1e3 * float(np.ptp(x[late]))
    return row


def table(
    title: str, key: str, values: list[str], shared: tuple[str, ...], rows: dict
) -> str:
    head = (
        f"**{title}** (`{key}`)\n\n"
        f"| {key} | x 1.0 m | y 1.0 m | x 0.3 m | y 0.3 m | x 1.0 m, last ¼ | Δx 1.0 m | steps "
        "| rejected | Newton/step | wall s |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    lines = []
    previous = None
    for v in values:
        r = rows[_overrides(key, v, shared)]
        dx = "" if previous is None else f"{r['x1.0'] - previous:+.4f}"
        previous = r["x1.0"]
        status = "" if r["status"] == "SUCCESS" else f" ({r['status']})"
        lines.append(
            f"| {v}{status} | {r['x1.0']:.4f} | {r['y1.0']:.4f} | {r['x0.3']:.4f} | "
            f"{r['y0.3']:.4f} | {r['x1.0_late']:.4f} | {dx} | {r['steps']} | {r['rejected']} | "
            f"{r['newton_per_step']:.2f} | {r['wall_s']:.1f} |"
        )
    return head + "\n".join(lines) + "\n"


def _overrides(key: str, value: str, shared: tuple[str, ...]) -> tuple[str, ...]:
    """The overrides of one row; the defaults (dt 1e-3, tolerance 3e-5, 100 elements, v_reg
    1e-3, Kc 5e4) share one run."""
    defaults = {
        "solver.dt": "1e-3",
        "solver.error_tolerance": "3e-5",
        "numerics.elements": "100",
        "wellbore.friction_velocity": "1e-3",
        "wellbore.contact_stiffness": "5e4",
    }
    own = () if defaults[key] == value else (f"{key}={value}",)
    return (*shared, *own)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--revolutions", type=float, default=30.0, help="turns after the ramp")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes")
    args = parser.parse_args(argv)

    cases: list[tuple[str, ...]] = []
    for _, key, values, shared in STUDIES:
        for v in values:
            o = _overrides(key, v, shared)
            if o not in cases:
                cases.append(o)
    start = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run_case, cases, [args.revolutions] * len(cases)))
    rows = dict(zip(cases, results, strict=True))
    total = time.perf_counter() - start

    print(
        f"Base case (lab rig, 100 r/min, WOB 0, μ 0.2): ramp 0.5 s + {args.revolutions:g} "
        "revolutions, peak-to-peak ranges in mm after discarding the first half of the record; "
        f"output every {OUTPUT_INTERVAL * 1e3:g} ms. Defaults: error-controlled steps "
        "(tolerance 3e-5) from dt 1e-3 s, 100 elements, "
        "friction_velocity 1e-3 m/s, contact_stiffness 5e4 N/m². Δx: change of the 1.0 m x range "
        "against the row above.\n"
    )
    for title, key, values, shared in STUDIES:
        print(table(title, key, values, shared, rows))
    print(
        f"{len(cases)} runs in {total:.0f} s wall with {args.jobs} worker(s); "
        f"Python {platform.python_version()}, NumPy {np.__version__}, {os.cpu_count()} CPUs."
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
