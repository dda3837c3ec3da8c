"""The similarity report as a plain-text table, for people (``bhadyn scale``).

Lengths are shown in m or mm, moduli in GPa, WOB in N (lab) and kN (field), speeds in r/min,
as each row's unit says. Given a width (terminal columns), a table wider than it is shown one
row at a time, a field a line, and long lines are wrapped at words.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

from bhadyn.studies.similarity.report import SimilarityReport

__all__ = ["render_text"]


def _fmt(x: float) -> str:
    if x == 0.0:
        return "0"
    return f"{x:.4g}"


def _fmt_values(values: Sequence[float], scale: float = 1.0) -> str:
    return ", ".join(_fmt(v / scale) for v in values)


def _columns(
    rows: Sequence[Sequence[str]], width: int | None, indent: str = "  ", header: bool = True
) -> list[str]:
    """``rows`` as aligned columns; where that is wider than ``width``, each row as a block:
    its first cell, then the others named by the header row (``header``), wrapped."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [
        indent + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
        for r in rows
    ]
    if width is None or max(len(line) for line in lines) <= width:
        return lines
    names = rows[0] if header else [""] * len(rows[0])
    out: list[str] = []
    for r in rows[1:] if header else rows:
        out += _wrapped(r[0], width, indent)
        cells = [f"{n}: {c}" if n else c for n, c in zip(names[1:], r[1:], strict=True)]
        out += _wrapped("; ".join(cells), width, indent + "    ", "  ")
    return out


def _wrapped(text: str, width: int | None, indent: str, more: str = "    ") -> list[str]:
    """``text`` after ``indent``, wrapped at words to ``width`` (None: one line), its later
    lines indented by ``more`` beyond."""
    if width is None:
        return [indent + text]
    return textwrap.wrap(
        text,
        width=max(width, len(indent) + 20),
        initial_indent=indent,
        subsequent_indent=indent + more,
        break_long_words=False,
        break_on_hyphens=False,
    )


def render_text(report: SimilarityReport, width: int | None = None) -> str:
    """The report as a plain-text table (for ``bhadyn scale``), in lines of at most ``width``
    characters (terminal columns; None: tables on one line a row, however wide)."""
    m, p, r = report.lab, report.field, report.ratios
    lines = _wrapped(f"Similarity: {m.name} (model, lab) -> {p.name} (prototype, field)", width, "")
    lines.append("")

    lines.append("Scales")
    rows = [["quantity", "lab", "field", "field/lab"]]
    for label, a, b, scale, unit in (
        ("string length L", m.length, p.length, 1.0, "m"),
        ("collar OD d", m.outer_diameter, p.outer_diameter, 1e-3, "mm"),
        ("hole diameter D", m.hole_diameter, p.hole_diameter, 1e-3, "mm"),
        ("radial clearance c", m.clearance, p.clearance, 1e-3, "mm"),
        ("Young's modulus E", m.youngs_modulus, p.youngs_modulus, 1e9, "GPa"),
        ("density ρ", m.density, p.density, 1.0, "kg/m³"),
        ("lateral weight w", m.lateral_weight, p.lateral_weight, 1.0, "N/m"),
        ("bending stiffness EI", m.bending_stiffness, p.bending_stiffness, 1.0, "N·m²"),
        ("ω₁ bare beam", m.first_bending_frequency, p.first_bending_frequency, 1.0, "rad/s"),
        ("rotary speed", m.rpm, p.rpm, 1.0, "r/min"),
    ):
        ratio = _fmt(b / a) if a else "-"
        rows.append([label, f"{_fmt(a / scale)} {unit}", f"{_fmt(b / scale)} {unit}", ratio])
    lines += _columns(rows, width)

    lines += ["", "Study ratios (docs/similarity.md)"]
    rows = [
        ["length ratio λ_d = d_p/d_m (collar OD)", _fmt(r.length_ratio_diameter)],
        ["length ratio λ_L = L_p/L_m (string)", _fmt(r.length_ratio_string)],
        ["WOB ratio c_W = λ_d² E_p/E_m", _fmt(r.wob_ratio)],
        ["  with λ_L", _fmt(r.wob_ratio_string)],
        ["  keeping WOB L²/EI", _fmt(r.wob_ratio_buckling)],
        ["friction ratio", _fmt(r.friction_ratio)],
        ["rotary-speed ratio, quoted by the study", _fmt(r.rotary_speed_ratio_quoted)],
        ["  (1/λ_d)(E_p ρ_m)/(E_m ρ_p), no square root", _fmt(r.rotary_speed_ratio_reconstructed)],
        ["  (1/λ_d)√(E_p ρ_m/(E_m ρ_p)), from l, E, ρ", _fmt(r.rotary_speed_ratio_wave)],
        ["  keeping Ω/ω₁ (dimensional analysis)", _fmt(r.rotary_speed_ratio_bending)],
        ["  keeping Ω² c/g (Froude)", _fmt(r.rotary_speed_ratio_froude)],
    ]
    lines += _columns(rows, width, header=False)

    lines += ["", "Dimensionless groups"]
    rows = [["group", "definition", "lab", "field", "field/lab", "verdict"]]
    for g in report.groups:
        label = g.key if g.category == "physical" else f"{g.key} (numerical)"
        ratio = "-" if g.ratio is None else _fmt(g.ratio)
        rows.append([label, g.symbol, _fmt(g.lab), _fmt(g.field), ratio, g.statement])
    lines += _columns(rows, width)

    lines += ["", "Field equivalents (docs/model.md, reference studies)"]
    rows = [["study", "model values", "field (study's rules)", "field (dimensional)", "rule"]]
    for row in report.table:
        if row.unit == "N":
            lab_txt = f"{_fmt_values(row.lab)} N"
            fld_txt = f"{_fmt_values(row.field, 1e3)} kN"
        else:
            unit = "" if row.unit == "-" else f" {row.unit}"
            lab_txt = f"{_fmt_values(row.lab)}{unit}"
            fld_txt = f"{_fmt_values(row.field)}{unit}"
        dim_txt = "same"
        if row.field_dimensional is not None:
            dim_txt = f"{', '.join(f'{v:.3g}' for v in row.field_dimensional)} {row.unit}"
        rows.append([row.label, lab_txt, fld_txt, dim_txt, row.rule])
    lines += _columns(rows, width)

    lines += ["", f"Rotary-speed rules (lab at {_fmt(m.rpm)} r/min)"]
    rows = [["rule", "Ω_p/Ω_m", "field r/min", "Ω/ω₁ field/lab", "Ω²c/g field/lab"]]
    for s in report.speed_rules:
        rows.append(
            [
                s.name,
                _fmt(s.ratio),
                _fmt(s.field_rpm),
                _fmt(s.elastic_ratio),
                _fmt(s.centrifugal_ratio),
            ]
        )
    lines += _columns(rows, width)

    if report.notes:
        lines += ["", "Notes"]
        for n in report.notes:
            lines += _wrapped(f"- {n}", width, "  ", "  ")
    return "\n".join(lines) + "\n"
