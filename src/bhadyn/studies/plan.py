"""The cases of a study: each a resolved, validated model with a readable id and the digest
that makes a run resumable.

Order in which a case's model is built (later wins)::

    base model -> study.set -> short-form overrides (if short) -> user overrides -> axis values

A case is a pure function of its resolved model: :func:`model_digest`, the SHA-256 of
:func:`bhadyn.model.dump_toml`, identifies the run (equal digests, equal runs).

>>> case_ids(["operation.rpm", "wellbore.friction"], [(300, 0.1), (300, 0.2)])
['rpm-300_friction-0.1', 'rpm-300_friction-0.2']
"""

from __future__ import annotations

import hashlib
import itertools
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bhadyn.model import (
    BHAModel,
    ModelError,
    apply_overrides,
    dump_toml,
    model_from_dict,
    parse_override,
    raw_model,
)
from bhadyn.plot import value_label
from bhadyn.studies.definition import SHORT_OVERRIDES, Study, StudyError

__all__ = [
    "Case",
    "case_ids",
    "model_digest",
    "override_pairs",
    "plan_cases",
    "resolved_value",
]

#: Slack (m) of the check that a study's position lies on the string: the length is a sum
#: of section lengths, so round-off of a few ulps must not refuse a position at the top.
POSITION_SLACK = 1e-9


@dataclass(frozen=True)
class Case:
    """One run of a study: its id, swept values (as written), resolved model and its digest."""

    id: str
    values: tuple[tuple[str, Any], ...]
    model: BHAModel
    digest: str

    @property
    def toml(self) -> str:
        """The resolved model as TOML text (what a worker receives)."""
        return dump_toml(self.model)


def model_digest(model: BHAModel) -> str:
    """SHA-256 (hex) of the fully resolved model: equal digests, equal runs."""
    return hashlib.sha256(dump_toml(model).encode()).hexdigest()


def case_ids(paths: Sequence[str], combos: Sequence[tuple[Any, ...]]) -> list[str]:
    """Readable, filesystem-safe, unique ids such as ``rpm-300`` or ``rpm-300_friction-0.1``
    for the value combinations ``combos`` of the axes ``paths`` (``base`` without axes)."""
    if not paths:
        return ["base"]
    lasts = [p.rsplit(".", 1)[-1] for p in paths]
    names = [
        last if lasts.count(last) == 1 else path.replace(".", "-")
        for last, path in zip(lasts, paths, strict=True)
    ]
    ids = []
    for combo in combos:
        raw = "_".join(f"{n}-{value_label(v)}" for n, v in zip(names, combo, strict=True))
        ids.append(re.sub(r"[^A-Za-z0-9._+-]+", "_", raw).strip("_") or "case")
    seen: dict[str, int] = {}
    unique = []
    for cid in ids:
        n = seen.get(cid, 0)
        seen[cid] = n + 1
        unique.append(cid if n == 0 else f"{cid}~{n}")
    return unique


def override_pairs(overrides: Mapping[str, Any] | Iterable[str] | None) -> dict[str, Any]:
    """Overrides as ``{dotted.path: value}``, from a mapping or ``["path=value", ...]``."""
    if not overrides:
        return {}
    if isinstance(overrides, Mapping):
        return dict(overrides)
    return dict(parse_override(o) for o in overrides)


def plan_cases(
    study: Study,
    *,
    model: str | Path | Mapping[str, Any] | BHAModel | None = None,
    overrides: Mapping[str, Any] | Iterable[str] | None = None,
    short: bool | None = None,
) -> list[Case]:
    """The cases of ``study`` with their resolved, validated models.

    Parameters
    ----------
    model : base model replacing ``study.base`` (a TOML file, mapping or model)
    overrides : user changes, ``{path: value}`` or ``["path=value"]``, applied after the
        study's ``set`` and the short form, before the axis values
    short : force the short form on (True) or off (False); None keeps ``study.short``

    Raises
    ------
    ModelError
        If a case's model is invalid; the message names the case.
    StudyError
        If the study's ``position`` (m from the bit) is off a case's string (beyond 0 to its
        length, with :data:`POSITION_SLACK`).
    """
    source = model if model is not None else study.base
    raw = raw_model(source)
    raw = apply_overrides(raw, dict(study.set))
    if study.short if short is None else short:
        raw = apply_overrides(raw, SHORT_OVERRIDES)
    raw = apply_overrides(raw, override_pairs(overrides))
    paths = study.axis_paths
    combos = list(itertools.product(*(values for _, values in study.axes)))
    cases = []
    for cid, combo in zip(case_ids(paths, combos), combos, strict=True):
        values = tuple(zip(paths, combo, strict=True))
        try:
            resolved = model_from_dict(apply_overrides(raw, dict(values)))
        except ModelError as exc:
            problems = [(f"{study.name}/{cid}: {p}" if p else p, v, m) for p, v, m in exc.problems]
            raise ModelError(problems) from None
        if study.axes and not (
            -POSITION_SLACK <= study.position <= resolved.length + POSITION_SLACK
        ):
            raise StudyError(
                f"{study.name}: study.position = {study.position:g} m is off the string of "
                f"case {cid}; allowed: 0 to {resolved.length:g} m (the string's length), m "
                "from the bit"
            )
        cases.append(Case(cid, values, resolved, model_digest(resolved)))
    return cases


def resolved_value(model: BHAModel, path: str, fallback: Any) -> Any:
    """The model's value at a dotted path (SI, as resolved: ``"300 rpm"`` is 300.0), else
    ``fallback`` where the model has no such path."""
    node: Any = model.model_dump(mode="python")
    for key in path.split("."):
        if isinstance(node, Mapping) and key in node:
            node = node[key]
        elif isinstance(node, (list, tuple)) and key.lstrip("-").isdigit():
            node = node[int(key)]
        else:
            return fallback
    return node
