"""``bhadyn scale``: similarity between a laboratory model and a field prototype, as text or
JSON (ratios are dimensionless, values SI)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from bhadyn.cli.common import JsonOpt, console, load_or_exit, print_json

__all__ = ["FIELD_MODEL", "scale"]

FIELD_MODEL = "field-prototype"
"""The built-in field prototype that ``--field`` defaults to."""


def scale(
    lab: Annotated[
        Path | None, typer.Option("--lab", help="Laboratory model (default: rig).")
    ] = None,
    field: Annotated[
        Path | None, typer.Option("--field", help="Field prototype model TOML.")
    ] = None,
    as_json: JsonOpt = False,
) -> None:
    """Similarity between a laboratory model and a field prototype: ratios, the field column
    of the published study table (Li et al. 2020), and the dimensionless groups kept or
    distorted."""
    from bhadyn.studies import render_text, similarity_report

    lab_model = load_or_exit(lab, [])
    field_model = load_or_exit(field if field is not None else FIELD_MODEL, [])
    report = similarity_report(lab_model, field_model)
    if as_json:
        print_json(report.to_dict())
    else:
        sys.stdout.write(render_text(report, width=console.width) + "\n")
