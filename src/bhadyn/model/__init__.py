"""The model: validated configuration, units, the mesh and the reference data (the lowest room).

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.model.config import (
    BUILTIN_MODELS,
    DEFAULT_MODEL,
    GRAVITY,
    MATERIALS,
    BHAModel,
    Bow,
    Eccentricity,
    Material,
    ModelError,
    Section,
    apply_overrides,
    default_model,
    dump_toml,
    load_model,
    model_from_dict,
    parse_override,
    raw_model,
)
from bhadyn.model.mesh import (
    DOF_PER_NODE,
    TX,
    TY,
    TZ,
    UX,
    UY,
    UZ,
    Mesh,
    build_mesh,
    nearest_node,
)
from bhadyn.model.reference import (
    REFERENCE_SOURCES,
    STUDY_ROTARY_SPEED_RATIO,
    TARGET_DIR,
    ReferencePoint,
    reference_table,
)
from bhadyn.model.units import (
    UnitError,
    to_si,
)

__all__ = [
    "REFERENCE_SOURCES",
    "STUDY_ROTARY_SPEED_RATIO",
    "BHAModel",
    "BUILTIN_MODELS",
    "Bow",
    "DEFAULT_MODEL",
    "DOF_PER_NODE",
    "Eccentricity",
    "GRAVITY",
    "MATERIALS",
    "Material",
    "Mesh",
    "ModelError",
    "ReferencePoint",
    "Section",
    "TARGET_DIR",
    "TX",
    "TY",
    "TZ",
    "UX",
    "UY",
    "UZ",
    "UnitError",
    "apply_overrides",
    "build_mesh",
    "default_model",
    "dump_toml",
    "load_model",
    "model_from_dict",
    "nearest_node",
    "parse_override",
    "raw_model",
    "reference_table",
    "to_si",
]
