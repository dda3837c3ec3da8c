"""Error-controlled steps (issue 9): what each tolerance costs and how far it moves the answers.

1. The default run (``bhadyn run``'s model and duration) at fixed 1 ms steps
   (``solver.error_tolerance=off``) and under error control at a range of tolerances: steps,
   rejected steps, factorisations, solver wall s, and the largest relative change of the
   summary's numbers against the fixed steps (X and Y ranges, steady and whole-run, and the
   mean position with a floor of 0.1 mm, at every measuring position; states compared too).
   The default tolerance is the largest that keeps that change within 0.5 %.
2. Accuracy where the rotation is fast: the default model at 300, 500 and 700 r/min at fixed
   1 ms steps, at fixed 0.25 ms steps and under the default error control, against a
   reference at fixed 0.125 ms steps: the largest relative error of the X and Y ranges over
   the measuring positions, and the steps.

Usage::

    python benchmarks/bench_error_control.py            # both tables, Markdown on stdout

Results are recorded in benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from bhadyn.analysis import summarize
from bhadyn.model import DEFAULT_ERROR_TOLERANCE, load_model
from bhadyn.solve import simulate

TOLERANCES = (1e-5, 2e-5, DEFAULT_ERROR_TOLERANCE, 4e-5, 5e-5, 1e-4)
RPMS = (300, 500, 700)
OFF = "solver.error_tolerance=off"


def run(overrides: list[str]) -> tuple[dict[str, Any], dict[str, Any], float]:
    """The summary, the stats and the solver's wall s of the default model with ``overrides``."""
    model = load_model(None, overrides)
    simulate(model, duration=0.01)  # warm-up: numba's cache
    start = time.perf_counter()
    sol = simulate(model)
    wall = time.perf_counter() - start
    return summarize(sol), dict(sol.stats), wall


def change(summary: dict[str, Any], ref: dict[str, Any]) -> tuple[float, str, bool]:
    """The largest relative change of ``summary``'s numbers against ``ref``, what it is, and
    whether every state is the same."""
    worst, what, same = 0.0, "", True
    for now, was in zip(summary["positions"], ref["positions"], strict=True):
        same &= now["state"] == was["state"]
        pairs = [
            (f"{key} at {now['s_m']:g} m", now[key], was[key], abs(was[key]))
            for key in ("x_range_mm", "y_range_mm")
        ]
        pairs += [
            (f"whole-run {key} at {now['s_m']:g} m", now["whole_run"][key],
             was["whole_run"][key], abs(was["whole_run"][key]))
            for key in ("x_range_mm", "y_range_mm")
        ]
        pairs += [
            (f"{key} at {now['s_m']:g} m", now[key], was[key], max(abs(was[key]), 0.1))
            for key in ("x_mean_mm", "y_mean_mm")
        ]
        for name, a, b, scale in pairs:
            if abs(a - b) / scale > worst:
                worst, what = abs(a - b) / scale, name
    return worst, what, same


def tolerances() -> str:
    ref, st, wall = run([OFF])
    out = (
        "**Error control on the default run** (against fixed 1 ms steps)\n\n"
        "| error tolerance | steps | rejected | factorisations | solver wall s "
        "| largest change | where | states |\n|---|---|---|---|---|---|---|---|\n"
        f"| off (fixed 1 ms) | {st['steps']} | {st['rejected_steps']} | "
        f"{st['factorisations']} | {wall:.2f} | — | — | — |\n"
    )
    for tol in TOLERANCES:
        summary, st, wall = run([f"solver.error_tolerance={tol}"])
        worst, what, same = change(summary, ref)
        mark = " (default)" if tol == DEFAULT_ERROR_TOLERANCE else ""
        out += (
            f"| {tol:g}{mark} | {st['steps']} | {st['rejected_steps']} | "
            f"{st['factorisations']} | {wall:.2f} | {100 * worst:.2f} % | {what} | "
            f"{'same' if same else 'changed'} |\n"
        )
    return out


def range_error(summary: dict[str, Any], ref: dict[str, Any]) -> float:
    return max(
        abs(now[key] / was[key] - 1)
        for now, was in zip(summary["positions"], ref["positions"], strict=True)
        for key in ("x_range_mm", "y_range_mm")
    )


def fast_rotation() -> str:
    out = (
        "**Accuracy at higher speeds** (default model; error of the X and Y ranges against "
        "fixed 0.125 ms steps, largest over the measuring positions)\n\n"
        "| r/min | steps | fixed 1 ms | fixed 0.25 ms | error control (default) |\n"
        "|---|---|---|---|---|\n"
    )
    for rpm in RPMS:
        speed = f"operation.rpm={rpm}"
        ref, *_ = run([speed, OFF, "solver.dt=1.25e-4"])
        cells, steps = [], []
        for sets in ([OFF], [OFF, "solver.dt=2.5e-4"], []):
            summary, st, _ = run([speed, *sets])
            cells.append(f"{100 * range_error(summary, ref):.2f} %")
            steps.append(str(st["steps"]))
        out += f"| {rpm} | {' / '.join(steps)} | {' | '.join(cells)} |\n"
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--no-speeds", action="store_true", help="skip the rotary-speed table")
    args = parser.parse_args(argv)
    print(tolerances())
    if not args.no_speeds:
        print(fast_rotation())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
