"""Strict JSON, and atomic files and output folders, for everything the package writes.

Strict JSON has no NaN or Infinity: a value that could not be computed or
measured is written as ``null``.  Files are replaced atomically, so that a
killed run never leaves half a table behind, and get the permissions that
the umask gives a new file (the temporary file they start as has 0600).
Figures go the same way (:func:`save_figure`).  A write that fails (a full
disk, a read-only folder) raises :class:`~pyanalysis.errors.WriteFailed`
naming the file, and leaves the file that was there, never a 0-byte one.
"""

from __future__ import annotations

import io
import json
import logging
import math
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from pyanalysis.errors import ParameterError, WriteFailed

__all__ = ["dumps", "write", "write_text", "write_bytes", "save_figure", "output_folder",
           "set_aside", "unused_name"]

logger = logging.getLogger(__name__)


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def dumps(obj: Any) -> str:
    """``obj`` as indented strict JSON, non-finite numbers as ``null``."""
    return json.dumps(_jsonable(obj), indent=2, allow_nan=False)


def _umask() -> int:
    # Read, not set: setting it would race with the threads that make files.
    try:
        status = Path("/proc/self/status").read_text()
        return int(re.search(r"^Umask:\s*(\d+)", status, re.M).group(1), 8)  # type: ignore[union-attr]
    except (OSError, AttributeError):
        mask = os.umask(0o022)
        os.umask(mask)
        return mask


def _replace(path: Path, fill: Callable[[int], None]) -> None:
    """Make ``path`` through a temporary file that ``fill(fd)`` writes, then a rename."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    except OSError as exc:
        raise WriteFailed.from_os_error(path, exc) from None
    try:
        os.fchmod(fd, 0o666 & ~_umask())
        fill(fd)
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise WriteFailed.from_os_error(path, exc) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename.

    Raises
    ------
    WriteFailed
        If it cannot be written; the file that was there is left as it was.
    """
    def fill(fd: int) -> None:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)

    _replace(Path(path), fill)


def write_bytes(path: str | Path, data: bytes) -> None:
    """:func:`write_text` for bytes."""
    def fill(fd: int) -> None:
        with os.fdopen(fd, "wb") as f:
            f.write(data)

    _replace(Path(path), fill)


def save_figure(fig: Any, path: str | Path, **kwargs: Any) -> Path:
    """Save a matplotlib figure to ``path`` whole, or not at all (:func:`write_text`'s way).

    ``kwargs`` go to ``fig.savefig``; the format follows the suffix.
    """
    path = Path(path)
    buffer = io.BytesIO()
    fig.savefig(buffer, format=path.suffix.lstrip(".") or "png", **kwargs)
    write_bytes(path, buffer.getvalue())
    return path


def unused_name(path: Path, word: str) -> Path:
    """``<name>.<word>-<n>`` beside ``path``, with the first ``n`` not taken."""
    n = 1
    while (aside := path.with_name(f"{path.name}.{word}-{n}")).exists():
        n += 1
    return aside


def set_aside(path: str | Path, why: str) -> Path:
    """Rename a file that cannot be read to ``<name>.unreadable-<n>`` beside it, and say so.

    Returns
    -------
    Path
        Where it went.
    """
    path = Path(path)
    aside = unused_name(path, "unreadable")
    os.replace(path, aside)
    logger.warning("%s cannot be read (%s): set aside as %s", path, why, aside.name)
    return aside


def write(path: str | Path, obj: Any) -> None:
    """Write ``obj`` as JSON to ``path`` through a temporary file and a rename."""
    write_text(path, dumps(obj) + "\n")


def output_folder(path: str | Path, name: str = "out") -> Path:
    """Make ``path`` (and its parents) a folder to write into, or say why it cannot be.

    Raises
    ------
    ParameterError
        Naming ``name``, for an empty path, a file, a path under a file, or a
        folder that cannot be made or written.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ParameterError(name, path, "a folder", "not a path")
    text = str(path)
    folder = Path(path)
    if not text:
        raise ParameterError(name, text, "a folder", "an empty path")
    if folder.exists() and not folder.is_dir():
        raise ParameterError(name, text, "a folder", "it is a file")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as exc:
        raise ParameterError(name, text, "a folder that can be made and written",
                             exc.strerror or str(exc)) from None
    return folder
