"""Write docs/predictions.md: each calibrated model's fit residuals beside its predictions.

    python scripts/predictions_page.py [DOCS]      # DOCS defaults to docs/

Reads, for each of li2020-model and li2020-rig,
- DOCS/calibration/<model>/calibration.json (written by `bhadyn calibrate`), and
- DOCS/studies/<model>/<study>/summary.csv (written by
  `bhadyn study all --model <model> --out DOCS/studies/<model>`),
and prints the tables and the trend checks of the published study's findings (the
displacement at 1.0 m grows with rotary speed and with friction, changes little with WOB, and
never whirls round the full clearance) as computed from those files.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

MODELS = ("li2020-model", "li2020-rig")
CLEARANCE_MM = 1.5


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _f(v: str | None) -> float | None:
    try:
        return float(v) if v not in (None, "") else None
    except ValueError:
        return None


def _fmt(v: float | None, spec: str = ".3f") -> str:
    return "—" if v is None else format(v, spec)


def _at(rows: list[dict[str, str]], s: float) -> list[dict[str, str]]:
    return [r for r in rows if abs(float(r["s_m"]) - s) < 1e-9]


def _trend(values: list[float | None], axis: list[float]) -> str:
    pairs = [(a, v) for a, v in zip(axis, values, strict=True) if v is not None]
    if len(pairs) < 2:
        return "—"
    steps = zip(pairs, pairs[1:], strict=False)
    falls = [f"{a:g} to {b:g}" for (a, u), (b, v) in steps if v <= u]
    if not falls:
        return "grows monotonically"
    where = f"it falls from {', '.join(falls)}"
    if pairs[-1][1] > pairs[0][1]:
        return f"grows end to end, but not monotonically ({where})"
    return f"does not grow end to end ({where})"


#: What a reader must know about how a model's calibration was chosen (docs/calibration.md).
CAVEATS = {
    "li2020-rig": (
        "Of two minima of the rig's fit with similar residuals, this is the one whose rpm "
        "prediction grows with speed as the paper's words say; the other predicts X at 1.0 m "
        "falling with speed (docs/calibration.md, 'How the fits were found'). The choice used "
        "that qualitative finding, none of the blind numbers."
    ),
}


def model_section(docs: Path, name: str) -> list[str]:
    out = [f"## `{name}`", ""]
    cal = json.loads((docs / "calibration" / name / "calibration.json").read_text())
    out += [
        f"Calibrated by `bhadyn calibrate {name}` (`scripts/calibrate_builtins.sh`); "
        f"files in `docs/calibration/{name}/`.",
        "",
        *([CAVEATS[name], ""] if name in CAVEATS else []),
        "| parameter | value | standard error |",
        "|---|---|---|",
    ]
    for p in cal["parameters"]:
        unit = "rad" if p["path"].endswith("phase") else "mm"
        scale = 1.0 if unit == "rad" else 1e3
        sd = p.get("std_error")
        out.append(
            f"| `{p['path']}` | {p['value'] * scale:.4g} {unit} | "
            f"{'—' if sd is None else f'{sd * scale:.2g} {unit}'} |"
        )
    errs = cal["mean_abs_relative_error"]
    out += [
        "",
        "Fit residuals (X and Y peak-to-peak in mm; the fitted window is the steady one):",
        "",
        "| s m | X target | X steady | X whole run | Y target | Y steady | Y whole run | "
        "state (steady) | state named |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in cal["rows"]:
        out.append(
            f"| {r['position_m']:g} | {r['x_target_mm']:.2f} | {_fmt(r['x_steady_mm'])} | "
            f"{_fmt(r['x_whole_run_mm'])} | {r['y_target_mm']:.2f} | {_fmt(r['y_steady_mm'])} | "
            f"{_fmt(r['y_whole_run_mm'])} | {r['state_steady']} | {r['state_target'] or '—'} |"
        )
    out += [
        "",
        "Mean |relative error| over X and Y: "
        + ", ".join(f"{w.replace('_', ' ')} window {100 * v:.1f} %" for w, v in errs.items())
        + ".",
        "",
    ]
    studies = docs / "studies" / name
    checks = []
    for study, path, label in (
        ("rpm", "operation.rpm", "rotary speed (r/min)"),
        ("wob", "operation.wob", "WOB (N)"),
        ("friction", "wellbore.friction", "friction coefficient (at 300 r/min)"),
    ):
        csv_path = studies / study / "summary.csv"
        if not csv_path.is_file():
            out += [f"(no `{csv_path}` yet)", ""]
            continue
        rows = _at(_rows(csv_path), 1.0)
        out += [
            f"Predicted {study} study at 1.0 m from the bit ({label}):",
            "",
            f"| {label} | X steady | Y steady | X whole run | Y whole run | state |",
            "|---|---|---|---|---|---|",
        ]
        xs = []
        for r in rows:
            x = _f(r.get("x_range_mm"))
            xs.append(x)
            out.append(
                f"| {float(r[path]):g} | {_fmt(x)} | {_fmt(_f(r.get('y_range_mm')))} | "
                f"{_fmt(_f(r.get('x_range_whole_mm')))} | "
                f"{_fmt(_f(r.get('y_range_whole_mm')))} | {r.get('state') or '—'} |"
            )
        out.append("")
        if study == "wob":
            vals = [x for x in xs if x is not None]
            change = (max(vals) - min(vals)) / min(vals) if vals else float("nan")
            verdict = "< 10 %" if change < 0.1 else "not < 10 %"
            checks.append(f"WOB 0–0.69 N changes X at 1.0 m by {100 * change:.1f} % ({verdict})")
        else:
            axis = [float(r[path]) for r in rows]
            checks.append(f"X at 1.0 m {_trend(xs, axis)} with {label.split(' (')[0]}")
        if study == "rpm":
            top = max((x for x in xs if x is not None), default=float("nan"))
            full = 2 * CLEARANCE_MM
            checks.append(
                f"largest X at 1.0 m over 100–700 r/min: {top:.2f} mm "
                f"({'below' if top < 0.9 * full else 'at'} the full clearance {full:.1f} mm: "
                f"{'no' if top < 0.9 * full else 'a'} whirl round the clearance; the rig "
                f"stayed below 2 mm: {'so does the model' if top < 2.0 else 'the model does not'})"
            )
            whole = [_f(r.get("x_range_whole_mm")) for r in rows]
            top_whole = max((x for x in whole if x is not None), default=float("nan"))
            checks.append(
                f"largest X at 1.0 m over the whole run from rest (start-up included): "
                f"{top_whole:.2f} mm ({'below' if top_whole < 2.0 else 'not below'} 2 mm)"
            )
    if checks:
        out += ["Against the study's reported findings (computed from the files above):", ""]
        out += [f"- {c}" for c in checks]
        out.append("")
    out += [
        f"Trajectory grids: `docs/studies/{name}/<study>/<study>_trajectories.png`.",
        "",
    ]
    return out


def main(docs: Path) -> str:
    lines = [
        "# Calibrated models: fit residuals and blind predictions",
        "",
        "Each built-in rig model was calibrated on one position table of Li et al. (2020) "
        "(`docs/model.md`) and then run, with no further tuning, through the four studies "
        "of the paper. This page is generated by `python scripts/predictions_page.py` from "
        "the committed files. The paper reports the rpm, WOB and friction studies only in "
        "words (the displacement grows with rotary speed and friction, barely changes with "
        "WOB, and stays below 2 mm at 1.0 m at every speed): their numbers are a blind test.",
        "",
    ]
    for name in MODELS:
        if (docs / "calibration" / name / "calibration.json").is_file():
            lines += model_section(docs, name)
    return "\n".join(lines)


if __name__ == "__main__":
    docs = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / "docs"
    (docs / "predictions.md").write_text(main(docs))
    print(f"wrote {docs / 'predictions.md'}")
