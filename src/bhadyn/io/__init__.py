"""Reading and writing results and measured data.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.io.results import (
    load_result,
    save_result,
    to_dataset,
)
from bhadyn.io.trajectory_csv import read_trajectory_csv

__all__ = [
    "load_result",
    "read_trajectory_csv",
    "save_result",
    "to_dataset",
]
