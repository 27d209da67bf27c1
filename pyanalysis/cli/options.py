"""Argument types shared by the command groups: output folders and figure files.

argparse reports a value that these refuse as one line, with exit status 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["folder", "png_file"]


def folder(text: str) -> Path:
    """An output folder: a path that names one (``Path("")`` would be the working folder)."""
    if not text:
        raise argparse.ArgumentTypeError("an empty path: name a folder")
    return Path(text)


def png_file(text: str) -> Path:
    """A figure to write: a path ending in ``.png`` that is not a folder."""
    path = folder(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"'{text}' is a folder: name a .png file")
    if path.suffix.lower() != ".png":
        raise argparse.ArgumentTypeError(f"'{text}' does not end in .png")
    return path
