"""The model: validated configuration, units, the mesh and the reference data (the lowest
room).

Other rooms import this room through this module; its own modules import each other
directly. Layers inside the room, bottom up: units, quantities, catalogue, components,
sections, imperfections, config (the whole model), loading (files, built-ins, overrides), mesh,
derived, reference."""

from __future__ import annotations

from bhadyn.model.config import (
    DEFAULT_ELEMENTS,
    DEFAULT_ERROR_TOLERANCE,
    BHAModel,
    Boundary,
    Damping,
    Fluid,
    Numerics,
    Operation,
    Solver,
    Wellbore,
    Window,
)
from bhadyn.model.derived import (
    derived_numbers,
)
from bhadyn.model.imperfections import (
    Bow,
    Eccentricity,
    bow_chord_offset_max,
    bow_curvature,
    bow_offset,
    chord_fit_problems,
    eccentricity_profile,
    magnitude_note,
)
from bhadyn.model.loading import (
    BUILTIN_MODELS,
    DEFAULT_MODEL,
    MODEL_DIR,
    ModelError,
    apply_overrides,
    builtin_model_dict,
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
from bhadyn.model.quantities import (
    GRAVITY,
)
from bhadyn.model.reference import (
    REFERENCE_SOURCES,
    STUDY_ROTARY_SPEED_RATIO,
    TARGET_DIR,
    ReferencePoint,
    reference_for,
    reference_table,
)
from bhadyn.model.sections import (
    BHA,
    MATERIALS,
    Material,
    Section,
    component_table,
    tube_area,
    tube_second_moment,
)
from bhadyn.model.units import (
    UnitError,
    to_si,
)

__all__ = [
    "BHA",
    "BHAModel",
    "BUILTIN_MODELS",
    "Boundary",
    "Bow",
    "DEFAULT_ELEMENTS",
    "DEFAULT_ERROR_TOLERANCE",
    "DEFAULT_MODEL",
    "DOF_PER_NODE",
    "Damping",
    "Eccentricity",
    "Fluid",
    "GRAVITY",
    "MATERIALS",
    "MODEL_DIR",
    "Material",
    "Mesh",
    "ModelError",
    "Numerics",
    "Operation",
    "REFERENCE_SOURCES",
    "ReferencePoint",
    "STUDY_ROTARY_SPEED_RATIO",
    "Section",
    "Solver",
    "TARGET_DIR",
    "TX",
    "TY",
    "TZ",
    "UX",
    "UY",
    "UZ",
    "UnitError",
    "Wellbore",
    "Window",
    "apply_overrides",
    "bow_chord_offset_max",
    "bow_curvature",
    "bow_offset",
    "build_mesh",
    "builtin_model_dict",
    "chord_fit_problems",
    "component_table",
    "default_model",
    "derived_numbers",
    "dump_toml",
    "eccentricity_profile",
    "load_model",
    "magnitude_note",
    "model_from_dict",
    "nearest_node",
    "parse_override",
    "raw_model",
    "reference_for",
    "reference_table",
    "to_si",
    "tube_area",
    "tube_second_moment",
]
