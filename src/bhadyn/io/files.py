"""Safe files: atomic writes, the lock on an output folder, and checks of output paths.

Every file the package writes goes through :func:`atomic_path` (or the text and bytes helpers
built on it): the content goes to a temporary file in the same folder, which is renamed over
the target only once it is complete. A reader, a second process or a crash therefore sees the
old file or the new one, never a part. A folder that a job writes into is held with
:func:`folder_lock` (an OS lock on ``.bhadyn.lock`` in it, released when the process ends,
however it ends), so that a second job into the same folder refuses instead of mixing files.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

__all__ = [
    "FIGURE_SUFFIXES",
    "LOCK_FILE",
    "FolderBusyError",
    "OutputPathError",
    "atomic_path",
    "check_figure_path",
    "check_output_dir",
    "folder_lock",
    "is_internal",
    "save_figure",
    "write_bytes",
    "write_text",
]

#: The lock file of an output folder (:func:`folder_lock`).
LOCK_FILE = ".bhadyn.lock"
#: Prefix of the temporary files of :func:`atomic_path` (left only by a killed process).
TEMP_PREFIX = ".bhadyn-tmp-"
#: Figure formats by file suffix (what matplotlib writes).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".svgz", ".eps", ".ps", ".jpg", ".jpeg", ".tif",
                   ".tiff", ".webp")


#: Suffixes of the files the package writes: an output folder named so is a mistake.
FILE_SUFFIXES = (".nc", ".json", ".toml", ".csv", ".txt", ".html", ".md", *FIGURE_SUFFIXES)


class OutputPathError(ValueError):
    """An output path that cannot be written: the message names it and what is allowed."""


class FolderBusyError(RuntimeError):
    """The output folder is held by another job (:func:`folder_lock`)."""


def is_internal(path: Path) -> bool:
    """Whether ``path`` is the lock or a temporary file of this module, not an output."""
    return path.name == LOCK_FILE or path.name.startswith(TEMP_PREFIX)


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """A temporary path in ``target``'s folder to write to; renamed onto ``target`` when the
    block ends without an exception, removed otherwise. Makes the folder if needed.

    >>> import tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> with atomic_path(folder / "a.txt") as tmp:
    ...     _ = tmp.write_text("done")
    >>> (folder / "a.txt").read_text(), sorted(p.name for p in folder.iterdir())
    ('done', ['a.txt'])
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=target.suffix, dir=target.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, target)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(target: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``target`` atomically; returns the path."""
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(target)


def write_bytes(target: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``target`` atomically; returns the path."""
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)
    return Path(target)


def save_figure(fig: Any, target: str | Path, dpi: int = 130) -> Path:
    """Save a matplotlib figure atomically at ``dpi`` dots per inch, in the format its
    suffix names (:data:`FIGURE_SUFFIXES`); returns the path. A PNG is compressed at zlib
    level 1: 15-25 ms faster per run figure than the default 6, and no larger for these
    plots (flat colours and lines)."""
    target = Path(target)
    fmt = target.suffix.lstrip(".").lower() or "png"
    extra: dict[str, Any] = {"pil_kwargs": {"compress_level": 1}} if fmt == "png" else {}
    with atomic_path(target) as tmp:
        fig.savefig(tmp, dpi=dpi, format=fmt, **extra)
    return target


@contextlib.contextmanager
def folder_lock(directory: str | Path) -> Iterator[Path]:
    """Hold the output folder ``directory`` (made if needed) for the block.

    Raises
    ------
    FolderBusyError
        When another process (or another block of this one) holds it.
    """
    from filelock import FileLock, Timeout

    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    lock = FileLock(directory / LOCK_FILE, timeout=0, thread_local=False)
    try:
        lock.acquire()
    except Timeout:
        raise FolderBusyError(
            f"{directory}: another bhadyn job is writing into this folder (it holds "
            f"{directory / LOCK_FILE}); wait for it to end, or choose another folder"
        ) from None
    try:
        yield directory
    finally:
        lock.release()


def check_output_dir(path: str | Path, option: str = "--out") -> None:
    """Refuse an output folder that cannot be made or written, before any work.

    Raises
    ------
    OutputPathError
        Naming ``option``, the path and why: an existing file, a file in the way above it,
        or no permission to write.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputPathError(f"{option} {path}: a file, not a folder; allowed: a folder path")
    if not path.exists() and path.suffix.lower() in FILE_SUFFIXES:
        raise OutputPathError(
            f"{option} {path}: names a folder, and {path.name!r} looks like a file name; "
            "allowed: a folder path (the files inside it are named by the command)"
        )
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        raise OutputPathError(
            f"{option} {path}: {probe} is a file, so the folder cannot be made there; "
            "allowed: a folder path"
        )
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputPathError(f"{option} {path}: no permission to write in {probe}")


def check_figure_path(path: str | Path, option: str = "--plot") -> None:
    """Refuse a figure path with an unknown format, a folder, or a folder that cannot be
    written, before any work.

    Raises
    ------
    OutputPathError
        Naming ``option``, the path and the allowed formats or the reason.
    """
    path = Path(path)
    allowed = ", ".join(s.lstrip(".") for s in FIGURE_SUFFIXES)
    if path.is_dir():
        raise OutputPathError(f"{option} {path}: a folder; allowed: a file ending in {allowed}")
    if path.suffix.lower() not in FIGURE_SUFFIXES:
        raise OutputPathError(
            f"{option} {path}: unknown figure format {path.suffix or '(no suffix)'!r}; "
            f"allowed: {allowed}"
        )
    try:
        check_output_dir(path.parent, option)
    except OutputPathError as exc:
        raise OutputPathError(
            f"{option} {path}: its folder cannot be written ({str(exc).split(': ', 1)[1]})"
        ) from None
