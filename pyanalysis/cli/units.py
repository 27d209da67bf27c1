"""``python -m pyanalysis units``: a physical bed in the model's parameters.

Prints the ``caseParameters`` entries of a bed given in SI units (amplitude,
frequency, box, viscosity, granular temperature), so that a case runs it in
the units of the paper (g = omega = 1) or, with ``--si``, in SI units with the
same groups.  Provides :func:`add_parser` for :mod:`pyanalysis.cli`.
"""

from __future__ import annotations

import argparse
import logging
import math

from pyanalysis.jsonout import dumps
from pyanalysis.units import STANDARD_GRAVITY, to_dimensionless

__all__ = ["add_parser"]

logger = logging.getLogger(__name__)


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register the ``units`` command."""
    p = subparsers.add_parser(
        "units", help="a bed in SI units as caseParameters entries (Gamma, L, H, R, T)",
        description="Map a physical vibrated bed onto the model's dimensionless groups.")
    drive = p.add_mutually_exclusive_group(required=True)
    drive.add_argument("--frequency", type=float, help="drive frequency in Hz")
    drive.add_argument("--omega", type=float, help="drive angular frequency in rad/s")
    p.add_argument("--amplitude", type=float, required=True, help="plate amplitude A in m")
    p.add_argument("--width", type=float, required=True, help="box width in m")
    p.add_argument("--height", type=float, required=True, help="box height in m")
    p.add_argument("--nu", type=float, required=True, help="kinematic viscosity in m^2/s")
    p.add_argument("--temperature", type=float, required=True,
                   help="granular temperature (velocity variance) in m^2/s^2")
    p.add_argument("--g", type=float, default=STANDARD_GRAVITY,
                   help=f"gravity in m/s^2 (default {STANDARD_GRAVITY})")
    p.add_argument("--si", action="store_true",
                   help="also give g and omega, so that the case runs in SI units")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")
    p.set_defaults(func=_cmd_units)


def _cmd_units(args: argparse.Namespace) -> int:
    groups = to_dimensionless(amplitude=args.amplitude, box_width=args.width,
                              box_height=args.height, nu=args.nu,
                              granular_temperature=args.temperature, omega=args.omega,
                              frequency=args.frequency, g=args.g)
    entries = {"Gamma": groups.gamma, "R": groups.R, "T": groups.T, "L": groups.L, "H": groups.H}
    if args.si:
        omega = args.omega if args.omega is not None else 2 * math.pi * args.frequency
        entries |= {"g": args.g, "omega": omega}
    if args.json:
        print(dumps(entries))
    else:
        for name, value in entries.items():
            print(f"{name:<12}{value:.12g};")
    return 0
