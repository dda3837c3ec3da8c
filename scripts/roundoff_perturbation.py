"""How far the round-off perturbation of CI's second pass moves bhadyn's results.

Runs the same computations twice, in two fresh processes: as installed, and with
``BHADYN_PERTURB_ROUNDOFF=1 OPENBLAS_NUM_THREADS=1`` (the elements assembled in reverse order
and nudged by 4 ulp, BLAS on one thread: what another processor does to the last bits). It
prints the largest relative change of each result, and exits 1 if a discrete outcome (contact
set, touchdown node, motion state) differs, or if nothing moved at all (a perturbation that
changes no bit tests nothing).

    python scripts/roundoff_perturbation.py            # about 20 s
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from typing import Any

import numpy as np


def compute() -> dict[str, Any]:
    """The results compared: statics, modes and a short run of the default model."""
    from bhadyn import load_model, simulate, solve_modes, solve_static
    from bhadyn.analysis.summary import summarize

    model = load_model(None)
    static = solve_static(model)
    modes = solve_modes(model, wall=False)
    short = {"solver.duration": 3.0, "window.transient_revolutions": 1}
    run = summarize(simulate(load_model(None, short)))
    ranges, states = [], []
    for pos in run["positions"]:
        for w in (pos, pos["whole_run"]):  # the steady window, the whole run from rest
            ranges += [w["x_range_mm"] * 1e-3, w["y_range_mm"] * 1e-3]
            states.append(str(w["state"]))
    return {
        "static displacement (m)": np.concatenate([static.x, static.y]).tolist(),
        "static side force (N/m)": np.asarray(static.side_force).tolist(),
        "modal frequencies (Hz)": [m.frequency_hz for m in modes.modes],
        "run ranges (m)": ranges,
        "discrete: contact set": np.asarray(static.in_contact).astype(int).tolist(),
        "discrete: motion states": states,
    }


def main() -> int:
    if len(sys.argv) > 1 and sys.argv[1] == "--compute":
        print(json.dumps(compute()))
        return 0
    results = []
    for perturbed in (False, True):
        env = dict(os.environ)
        env.pop("BHADYN_PERTURB_ROUNDOFF", None)
        if perturbed:
            env.update(BHADYN_PERTURB_ROUNDOFF="1", OPENBLAS_NUM_THREADS="1")
        out = subprocess.run(
            [sys.executable, __file__, "--compute"], env=env, check=True,
            capture_output=True, text=True,
        ).stdout
        results.append(json.loads(out.strip().splitlines()[-1]))
    base, pert = results
    moved = False
    ok = True
    print("round-off perturbation (reverse assembly, 4 ulp, OPENBLAS_NUM_THREADS=1):")
    for key in base:
        a, b = base[key], pert[key]
        if key.startswith("discrete"):
            same = a == b
            ok &= same
            print(f"  {key:28s} {'identical' if same else 'DIFFERENT'}")
            continue
        va, vb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        scale = max(float(np.max(np.abs(va))), 1e-300)
        change = float(np.max(np.abs(va - vb))) / scale
        moved |= change > 0.0
        print(f"  {key:28s} largest change {change:.1e} of its largest value")
    if not moved:
        print("the perturbation moved no result: it tests nothing")
        return 1
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
