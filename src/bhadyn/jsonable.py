"""The one JSON encoder of the package: plain JSON values from results (the bottom layer).

>>> import numpy as np
>>> json_ready({"x": np.float64(1.5), "n": np.int64(3), "bad": float("nan"), "v": (1, np.inf)})
{'x': 1.5, 'n': 3, 'bad': None, 'v': [1, None]}
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from enum import Enum
from pathlib import PurePath
from typing import Any

import numpy as np

__all__ = ["json_ready"]


def json_ready(obj: Any) -> Any:
    """``obj`` as plain JSON values: mappings become dicts, sequences and arrays lists, NumPy
    scalars Python numbers, enums their value, paths strings, and NaN or infinities None."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, int):
        return obj
    if isinstance(obj, Mapping):
        return {k: json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_ready(obj.tolist())
    if isinstance(obj, np.generic):
        return json_ready(obj.item())
    if isinstance(obj, Enum):
        return json_ready(obj.value)
    if isinstance(obj, PurePath):
        return str(obj)
    return obj
