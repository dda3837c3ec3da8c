"""Regenerate the golden master of the default run: tests/golden/default_run.json.

    python scripts/golden_master.py

It runs `bhadyn run` with no arguments (the default model, li2020-model), in Python, and
stores the numbers that tests/test_golden.py pins: X and Y ranges, mean position and state at
each measuring position, in the steady window and over the whole run.

Regenerate only when a change is *meant* to change the default run's answers (new physics, a
recalibrated default model, a corrected bug) and say so in the commit message, with the old
and the new numbers. A refactoring, a speed-up or a new output must leave it untouched.
"""

from __future__ import annotations

import json
from pathlib import Path

import bhadyn
from bhadyn.analysis.summary import summarize

GOLDEN = Path(__file__).resolve().parents[1] / "tests" / "golden" / "default_run.json"
KEYS = ("x_range_mm", "y_range_mm", "x_mean_mm", "y_mean_mm", "state")


def golden_numbers() -> dict:
    model = bhadyn.default_model()
    summary = summarize(bhadyn.simulate(model))
    positions = []
    for p in summary["positions"]:
        row = {"s_m": p["s_m"], **{k: p.get(k) for k in KEYS}}
        whole = p.get("whole_run") or {}
        row["whole_run"] = {k: whole.get(k) for k in KEYS if k in whole}
        positions.append(row)
    return {"model": model.name, "status": summary["status"], "positions": positions}


if __name__ == "__main__":
    GOLDEN.write_text(json.dumps(golden_numbers(), indent=2) + "\n")
    print(f"wrote {GOLDEN}")
