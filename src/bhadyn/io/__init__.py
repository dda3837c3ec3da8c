"""Reading and writing results and measured data, and writing files safely.

Other rooms import this room through this module; its own modules import each other
directly."""

from __future__ import annotations

from bhadyn.io.files import (
    FIGURE_SUFFIXES,
    LOCK_FILE,
    TEMP_PREFIX,
    FolderBusyError,
    OutputPathError,
    atomic_path,
    check_figure_path,
    check_output_dir,
    folder_lock,
    is_internal,
    save_figure,
    write_bytes,
    write_text,
)
from bhadyn.io.results import (
    ResultFileError,
    load_result,
    position_is_stored,
    save_record,
    save_result,
    stored_nodes,
    stream_layout,
    to_dataset,
)
from bhadyn.io.trajectory_csv import ORBIT_LIMIT, orbit_problem, read_trajectory_csv
from bhadyn.io.verify import result_problem

__all__ = [
    "FIGURE_SUFFIXES",
    "LOCK_FILE",
    "ORBIT_LIMIT",
    "TEMP_PREFIX",
    "FolderBusyError",
    "OutputPathError",
    "ResultFileError",
    "atomic_path",
    "check_figure_path",
    "check_output_dir",
    "folder_lock",
    "is_internal",
    "load_result",
    "orbit_problem",
    "position_is_stored",
    "read_trajectory_csv",
    "result_problem",
    "save_figure",
    "save_record",
    "save_result",
    "stored_nodes",
    "stream_layout",
    "to_dataset",
    "write_bytes",
    "write_text",
]
