"""``python -m pyanalysis snapshot CASE --out PNG``: a case's fields as ParaView shows them.

Opens the case through its ``<case>.foam`` with VTK's OpenFOAM reader (the
reader of ParaView and pyvista) and renders one field at one written time,
with the velocity as arrows (:func:`pyanalysis.reports.snapshot.render_snapshot`).
Provides :func:`add_parser` for :mod:`pyanalysis.cli`.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

__all__ = ["add_parser"]

logger = logging.getLogger(__name__)


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``snapshot`` command."""
    p = subparsers.add_parser(
        "snapshot", help="render a case's field and velocity through VTK's OpenFOAM reader",
        description="Render one field of a case at a written time (the latest by default), "
                    "read as ParaView reads it, with the velocity as arrows.")
    p.add_argument("case", type=Path, metavar="CASE", help="a case folder with written times")
    p.add_argument("--out", type=Path, required=True, help="the PNG to write")
    p.add_argument("--field", default="rho", help="the cell field to colour by (default rho)")
    p.add_argument("--time", type=float, help="the written time nearest to this (default: latest)")
    p.set_defaults(func=_cmd_snapshot)


def _cmd_snapshot(args: argparse.Namespace) -> int:
    from pyanalysis.reports.snapshot import render_snapshot

    print(render_snapshot(args.case, args.out, field=args.field, time=args.time))
    return 0
