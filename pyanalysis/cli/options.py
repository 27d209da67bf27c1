"""Arguments shared by the command groups: output folders, figure files, where cases run.

argparse reports a value that these refuse as one line, with exit status 2.
The options of :func:`add_executor_options` choose the executor of a
campaign's cases (:func:`executor_from`): this machine, or one Slurm job per
case with the site's settings (:mod:`pyanalysis.foam.slurm`).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from pyanalysis.errors import ParameterError

__all__ = ["EXECUTORS", "folder", "png_file", "add_executor_options", "executor_from",
           "cancel_folders"]

#: Where a campaign's cases can run.
EXECUTORS = ("local", "slurm")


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


def add_executor_options(parser: argparse.ArgumentParser) -> None:
    """Register ``--executor`` and the Slurm options, and ``--cancel``."""
    from pyanalysis.foam.slurm import LAUNCHERS, SITE_FILE

    group = parser.add_argument_group("where the cases run")
    group.add_argument("--executor", choices=EXECUTORS, default="local",
                       help="local processes (default), or one Slurm batch job per case")
    group.add_argument("--partition", default=None, help="Slurm partition (sbatch --partition)")
    group.add_argument("--time", default=None, metavar="LIMIT",
                       help="Slurm time limit of each case's job (sbatch --time, e.g. 2:00:00)")
    group.add_argument("--sbatch-arg", action="append", default=[], dest="sbatch_args",
                       metavar="OPTION",
                       help="a further sbatch option, e.g. --sbatch-arg=--account=NAME "
                            "(repeatable)")
    group.add_argument("--mpi-launcher", choices=LAUNCHERS, default=None,
                       help="what starts a case's --np ranks in its job (default mpirun)")
    group.add_argument("--site", type=Path, default=None, metavar="FILE",
                       help=f"the site's Slurm settings, TOML (default {SITE_FILE} if it "
                            "exists)")
    group.add_argument("--cancel", action="store_true",
                       help="cancel the jobs (or stop the runs) that a killed driver of this "
                            "campaign left going, then exit; a later run resumes the cases")


def executor_from(args: argparse.Namespace) -> Any:
    """The :class:`~pyanalysis.foam.executors.Executor` that the options ask for.

    Raises
    ------
    ParameterError
        For a Slurm option without ``--executor slurm``, or bad Slurm settings.
    """
    from pyanalysis.foam.executors import LocalExecutor
    from pyanalysis.foam.slurm import SlurmExecutor, site_settings

    slurm_only = {"--partition": args.partition, "--time": args.time,
                  "--sbatch-arg": args.sbatch_args, "--mpi-launcher": args.mpi_launcher,
                  "--site": args.site}
    if args.executor == "local":
        for option, value in slurm_only.items():
            if value:
                raise ParameterError(option, value, "with --executor slurm only")
        return LocalExecutor()
    return SlurmExecutor(site_settings(args.site, partition=args.partition, time=args.time,
                                       sbatch_args=args.sbatch_args,
                                       mpi_launcher=args.mpi_launcher))


def cancel_folders(folders: Iterable[Path], executor: Any) -> int:
    """``--cancel``: stop what killed drivers left in these campaign folders; exit status 0."""
    from pyanalysis.campaign.run import cancel_campaign
    from pyanalysis.foam.slurm import JOB_FILE

    for out in folders:
        if not Path(out).is_dir():
            print(f"{out}: no campaign folder", file=sys.stderr)
            continue
        # Else the jobs would run on while this says that nothing was left
        if not executor.queued and any(Path(out).glob(f"*/{JOB_FILE}")):
            raise ParameterError("--executor", "local", "slurm",
                                 f"{out} holds the Slurm jobs of a killed driver")
        stopped = cancel_campaign(out, executor)
        print(f"{out}: stopped {len(stopped)} case(s)"
              + (": " + ", ".join(stopped) if stopped else ""))
    return 0
