"""What a parameter study is: a base model, fixed changes and axes of dotted-path values,
read from a study file (TOML) or one of the built-in studies.

A :class:`Study` is a base model (a TOML file, or the built-in laboratory rig), fixed changes
(``set``) and axes (``{dotted.path: [values]}``) whose full grid gives the cases
(:func:`bhadyn.studies.plan.plan_cases`). The four studies of docs/model.md, reference
studies ship as TOML files in ``bhadyn/data/studies/`` (``positions``, ``rpm``, ``wob``,
``friction``). Values are SI unless they carry units, except ``operation.rpm`` (r/min).

>>> builtin_study("rpm").n_cases
4
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = [
    "BUILTIN_STUDIES",
    "SHORT_OVERRIDES",
    "STUDY_DIR",
    "Study",
    "StudyError",
    "builtin_study",
    "load_study",
    "read_study_file",
    "study_from_dict",
]

#: The studies of docs/model.md, reference studies, shipped as ``bhadyn/data/studies/<name>.toml``.
BUILTIN_STUDIES = ("positions", "rpm", "wob", "friction")

#: Folder of the built-in study files.
STUDY_DIR = Path(__file__).parents[1] / "data" / "studies"

#: The short form (``--short``, ``short = true``): a coarse mesh, few revolutions and a loose
#: error tolerance, so that CI runs every study in seconds. The numbers are rough (ranges
#: within tens of per cent of the full form for the base case) but the states and trends are
#: the same. Times in s; the tolerance as a share of the clearance per step.
SHORT_OVERRIDES: dict[str, Any] = {
    "numerics.elements": 30,
    "solver.revolutions": 3,
    "window.transient_revolutions": 1,
    "operation.ramp_time": 0.2,
    "solver.dt": 0.002,
    "solver.error_tolerance": 1e-4,
    "solver.output_interval": 0.004,
}

#: Keys allowed in a study file's ``[study]`` table.
_STUDY_KEYS = {"name", "title", "base", "set", "axes", "short", "position"}


class StudyError(ValueError):
    """An invalid study definition, or a study that cannot be executed as asked."""


@dataclass(frozen=True)
class Study:
    """A grid of dotted-path values over a base model.

    Attributes
    ----------
    name : short name; the figure files are ``<name>_*.png``
    title : what the study varies, for figure titles
    base : model TOML file; None is the built-in laboratory rig
    set : fixed changes, ``{dotted.path: value}``
    axes : swept values, ``((dotted.path, (v0, v1, ...)), ...)``; the cases are the full grid,
        the first axis varying slowest. No axes: one case, whose panels are its measuring
        positions (the position study)
    short : apply :data:`SHORT_OVERRIDES`
    position : measuring position (m from the bit) shown in the figures of a grid study; the
        case's nearest measuring position is used. It must lie on the string (0 to its
        length), which :func:`bhadyn.studies.plan.plan_cases` checks against each case
    """

    name: str
    title: str = ""
    base: Path | None = None
    set: Mapping[str, Any] = field(default_factory=dict)
    axes: tuple[tuple[str, tuple[Any, ...]], ...] = ()
    short: bool = False
    position: float = 1.0

    @property
    def axis_paths(self) -> tuple[str, ...]:
        """The swept dotted paths, in order."""
        return tuple(path for path, _ in self.axes)

    @property
    def n_cases(self) -> int:
        """Number of cases of the grid."""
        return math.prod(len(values) for _, values in self.axes)


def _flatten(table: Mapping[str, Any], prefix: str = "", *, stop_at_list: bool) -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}``; quoted dotted keys pass through unchanged."""
    out: dict[str, Any] = {}
    for key, value in table.items():
        path = f"{prefix}{key}"
        if isinstance(value, Mapping) and (stop_at_list or value):
            out.update(_flatten(value, path + ".", stop_at_list=stop_at_list))
        else:
            out[path] = value
    return out


def study_from_dict(
    data: Mapping[str, Any], *, name: str = "study", root: Path | None = None
) -> Study:
    """Build a :class:`Study` from a study file's mapping (the ``[study]`` table).

    Parameters
    ----------
    data : the parsed TOML, with a ``study`` table (or the table itself)
    name : name if the table gives none (a file's stem)
    root : folder against which a relative ``base`` path is resolved
    """
    table = data.get("study", data)
    if not isinstance(table, Mapping):
        raise StudyError("a study file needs a [study] table")
    unknown = set(table) - _STUDY_KEYS
    if unknown:
        raise StudyError(
            f"study: unknown key(s) {', '.join(sorted(unknown))}; allowed: "
            f"{', '.join(sorted(_STUDY_KEYS))}"
        )
    sets = table.get("set", {})
    axes_table = table.get("axes", {})
    if not isinstance(sets, Mapping) or not isinstance(axes_table, Mapping):
        raise StudyError("study.set and study.axes must be tables of dotted.path = value")
    axes = []
    for path, values in _flatten(axes_table, stop_at_list=True).items():
        if not isinstance(values, list) or not values:
            raise StudyError(
                f"study.axes.{path}: {values!r} — an axis is a non-empty list of values"
            )
        if len({repr(v) for v in values}) != len(values):
            raise StudyError(f"study.axes.{path}: {values!r} — values repeat")
        axes.append((path, tuple(values)))
    base = table.get("base")
    if base is not None:
        if not isinstance(base, str) or not base:
            raise StudyError(f"study.base: {base!r} — a path to a model TOML file")
        base_path = Path(base)
        if not base_path.is_absolute() and root is not None:
            base_path = root / base_path
        base = base_path
    short = table.get("short", False)
    if not isinstance(short, bool):
        raise StudyError(f"study.short: {short!r} — true or false")
    position = table.get("position", 1.0)
    if not isinstance(position, (int, float)) or isinstance(position, bool) or position < 0:
        raise StudyError(f"study.position: {position!r} — metres from the bit, a number ≥ 0")
    study_name = table.get("name", name)
    if not isinstance(study_name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", study_name):
        raise StudyError(f"study.name: {study_name!r} — letters, digits, '_', '.', '-'")
    return Study(
        name=study_name,
        title=str(table.get("title", study_name)),
        base=base,
        set=_flatten(sets, stop_at_list=False),
        axes=tuple(axes),
        short=short,
        position=float(position),
    )


def read_study_file(path: Path) -> Study:
    """The study of a study TOML file (its stem names it unless ``study.name`` does)."""
    if not path.exists():
        raise StudyError(f"{path}: study file not found")
    if path.is_dir():
        raise StudyError(f"{path}: a folder; allowed: a study TOML file")
    try:
        data = tomllib.loads(path.read_bytes().decode("utf-8"))
    except UnicodeDecodeError:
        raise StudyError(
            f"{path}: not a text file (binary content); expected a study TOML"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{path}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise StudyError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    if not isinstance(data.get("study"), Mapping):
        found = f"top-level keys: {', '.join(sorted(data))}" if data else "the file is empty"
        raise StudyError(
            f"{path}: no [study] table ({found}); expected a study TOML with a [study] table "
            f"of {', '.join(sorted(_STUDY_KEYS))}, and its grid in [study.axes] "
            '(for example "operation.rpm" = [100, 300])'
        )
    return study_from_dict(data, name=path.stem, root=path.parent)


def builtin_study(name: str) -> Study:
    """One of :data:`BUILTIN_STUDIES` (docs/model.md, reference studies).

    >>> builtin_study("rpm").axes
    (('operation.rpm', (100, 300, 500, 700)),)
    """
    if name not in BUILTIN_STUDIES:
        raise StudyError(f"unknown study {name!r}; built-in: {', '.join(BUILTIN_STUDIES)}, all")
    return read_study_file(STUDY_DIR / f"{name}.toml")


def load_study(source: str | Path) -> list[Study]:
    """Studies named by ``source``: a built-in name, ``all`` (the four), or a study TOML file."""
    text = str(source)
    if text == "all":
        return [builtin_study(n) for n in BUILTIN_STUDIES]
    if text in BUILTIN_STUDIES:
        return [builtin_study(text)]
    path = Path(source)
    if path.suffix.lower() != ".toml" and not path.exists():
        raise StudyError(
            f"unknown study {text!r}; built-in: {', '.join(BUILTIN_STUDIES)}, all; "
            "or a study TOML file"
        )
    return [read_study_file(path)]
