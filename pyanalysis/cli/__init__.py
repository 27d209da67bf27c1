"""The single command-line entry point, ``python -m pyanalysis``.

Commands come in groups (``theory``, ``scene``, ``study``, ``sweep``,
``units``, ``snapshot``).  Each group is a module of this package listed in
:data:`COMMAND_GROUPS` that provides ``add_parser(subparsers)``; it registers
its subcommands and gives each a ``func(args) -> int`` default.  The group
modules only translate arguments into calls of the package.  Any of the
package's errors (:mod:`pyanalysis.errors`) ends the program here, the one
place that catches them, with one line on stderr and the error's exit status
(2 for a bad parameter), never a traceback; so does a full or read-only disk
met by a writer outside :mod:`pyanalysis.jsonout` (a
:class:`~pyanalysis.errors.WriteFailed`, exit status 1).
"""

from __future__ import annotations

import argparse
import errno
import importlib
import logging
import sys
from collections.abc import Sequence
from typing import NoReturn

from pyanalysis import __version__
from pyanalysis.errors import Interrupted, PyanalysisError, WriteFailed

__all__ = ["COMMAND_GROUPS", "build_parser", "main"]

logger = logging.getLogger(__name__)

#: Modules that contribute a command group; append a module path to add one.
COMMAND_GROUPS: list[str] = [
    "pyanalysis.cli.theory",
    "pyanalysis.cli.scene",
    "pyanalysis.cli.study",
    "pyanalysis.cli.sweep",
    "pyanalysis.cli.units",
    "pyanalysis.cli.snapshot",
]


#: The errors of a disk that takes no more: full, over its quota, read-only.
_DISK_ERRORS = (errno.ENOSPC, errno.EDQUOT, errno.EROFS)


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose usage errors are a single line (status 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The full parser: global options plus every group in :data:`COMMAND_GROUPS`."""
    parser = _Parser(prog="pyanalysis",
                     description="Granular convection (Hayakawa, Yue & Hong 1995): "
                                 "theory, cases and analysis.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="more log output (-v info, -vv debug)")
    subparsers = parser.add_subparsers(dest="group", metavar="GROUP", required=True)
    for name in COMMAND_GROUPS:
        importlib.import_module(name).add_parser(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Parse ``argv`` (default ``sys.argv[1:]``), run the command, return its exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    level = (logging.WARNING, logging.INFO, logging.DEBUG)[min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        return int(args.func(args))
    except PyanalysisError as exc:
        print(f"pyanalysis: error: {exc}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt:
        # Ctrl-C in a command without a handler of its own (those with one raise Interrupted)
        print("pyanalysis: error: interrupted (SIGINT)", file=sys.stderr)
        return Interrupted.exit_status
    except OSError as exc:
        if exc.errno not in _DISK_ERRORS:
            raise
        # A writer that does not go through pyanalysis.jsonout: still one line
        error = WriteFailed.from_os_error(exc.filename or "a file", exc)
        print(f"pyanalysis: error: {error}", file=sys.stderr)
        return error.exit_status
