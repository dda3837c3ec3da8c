"""Reading and writing results and measured data.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.io.results import (
    load_result,
    save_result,
    to_dataset,
)

__all__ = [
    "load_result",
    "save_result",
    "to_dataset",
]
