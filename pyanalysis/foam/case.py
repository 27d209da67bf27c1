"""Make a vibrated-bed case from the template, and read or change its parameters.

A case is a copy of ``cases/template`` whose ``caseParameters`` holds the
scene; every other dictionary includes that file.  Entries are read through
PyFoam's dictionary parser and set in place, value by value, so that the
template's comment on every entry stays in the made case; every value goes
through :class:`pyanalysis.foam.parameters.CaseParameters` first, so a bad
value fails before anything is written.
"""

from __future__ import annotations

import functools
import logging
import os
import re
import shutil
import threading
from collections.abc import Iterable, Mapping
from numbers import Integral, Real
from pathlib import Path
from typing import Any

from PyFoam.Basics.DataStructures import BoolProxy
from PyFoam.RunDictionary.ParsedParameterFile import ParsedParameterFile, PyFoamParserError

from pyanalysis.errors import ParameterError
from pyanalysis.foam.environment import TEMPLATE_DIR, require_template
from pyanalysis.foam.parameters import LATER_ENTRIES, CaseParameters

__all__ = [
    "PARAMETER_FILE",
    "check_case_path",
    "read_parameters",
    "template_parameters",
    "write_parameters",
    "format_entry",
    "set_entries",
    "make_case",
]

logger = logging.getLogger(__name__)

PARAMETER_FILE = "caseParameters"
#: Entries that only a 3D box reads (system/box/threeD).
THREE_D_ONLY = {"W", "ny"}


def check_case_path(path: str | Path, name: str = "case") -> Path:
    """``path`` as a Path, refused if OpenFOAM's run scripts could not run a case there.

    Raises
    ------
    ParameterError
        For what is not a path, an empty path or one with white space, which
        RunFunctions and the dictionaries' ``#include "$FOAM_CASE/..."``
        split into words.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ParameterError(name, path, "a folder path (str or Path)")
    text = str(path)
    if not text:
        raise ParameterError(name, text, "a folder path", "an empty path")
    if any(c.isspace() for c in text):
        raise ParameterError(name, text, "a path without white space",
                             "OpenFOAM's run scripts split a case path at spaces")
    return Path(path)


# PyFoam's parser (ply) is not safe to build in two threads at once; a
# 2-worker sweep once read a whole file as empty ("Syntax error at token NONE").
_PARSER = threading.Lock()


def _parameter_file(case: Path) -> ParsedParameterFile:
    with _PARSER:
        return ParsedParameterFile(str(case / PARAMETER_FILE), noHeader=True,
                                   preserveComments=False)


def read_parameters(case: str | Path) -> CaseParameters:
    """The checked parameters of a case, from its ``caseParameters``.

    Raises
    ------
    ParameterError
        For a missing file, a missing or unknown entry, or a value out of
        range, naming the entry and the file.
    """
    path = Path(case) / PARAMETER_FILE
    if not path.is_file():
        raise ParameterError("case", str(case), f"a case folder with its {PARAMETER_FILE}",
                             f"{path} is missing")
    try:
        content = _parameter_file(Path(case)).content
    except PyFoamParserError as exc:
        raise ParameterError("case", str(case), f"a {PARAMETER_FILE} that parses",
                             f"{path}: {exc}") from None
    # PyFoam reads an OpenFOAM switch back as a BoolProxy.
    entries = {name: bool(v) if isinstance(v, BoolProxy) else v for name, v in content.items()}
    if entries.get("box") == "twoD" and not THREE_D_ONLY <= entries.keys():
        # A 2D scene may leave out what only a 3D box reads: the template's stand in.
        template = template_parameters().entries()
        entries = {name: template[name] for name in THREE_D_ONLY} | entries
    entries = LATER_ENTRIES | entries
    try:
        return CaseParameters.from_entries(entries)
    except ParameterError as exc:
        reason = "; ".join(r for r in (exc.reason, f"in {path}") if r)
        raise ParameterError(exc.name, exc.value, exc.allowed, reason) from None


@functools.cache
def template_parameters() -> CaseParameters:
    """The parameters of ``cases/template``, the defaults of every made case."""
    return read_parameters(require_template())


def write_parameters(case: str | Path, **changes: Any) -> CaseParameters:
    """Change entries of a case's ``caseParameters``, after checking the result as a whole.

    Returns
    -------
    CaseParameters
        The case's parameters after the change.
    """
    case = Path(case)
    params = read_parameters(case).replace(**changes)
    _write_entries(case, params, changes)
    return params


def format_entry(value: Any) -> str:
    """A value as caseParameters spells it: ``true``/``false``, the shortest exact number, a word."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, Integral):
        return str(int(value))
    if isinstance(value, Real):
        return repr(float(value))
    return str(value)


def set_entries(text: str, values: Mapping[str, Any]) -> str:
    """``text`` of a flat dictionary with the values of some entries replaced.

    Only the value between an entry's keyword and its ``;`` changes: the
    comments beside and between the entries stay.  An entry that ``text``
    does not hold is appended at the end.
    """
    for name, value in values.items():
        spelled = format_entry(value)
        blocks = [m.span() for m in re.finditer(r"/\*.*?\*/", text, flags=re.S)]
        pattern = re.compile(rf"^([ \t]*{re.escape(name)}[ \t]+)[^;/\n]*?([ \t]*;)", re.M)
        match = next((m for m in pattern.finditer(text)
                      if not any(a <= m.start() < b for a, b in blocks)), None)
        if match:
            text = f"{text[:match.start()]}{match.group(1)}{spelled}{match.group(2)}{text[match.end():]}"
        else:
            text = text.rstrip("\n") + f"\n{name:<11} {spelled};\n"
    return text


def _write_entries(case: Path, params: CaseParameters, names: Iterable[str]) -> None:
    """Write the entries ``names`` of the checked ``params`` into the case's file."""
    path = case / PARAMETER_FILE
    path.write_text(set_entries(path.read_text(), {name: getattr(params, name) for name in names}))


def make_case(dest: str | Path, template: str | Path = TEMPLATE_DIR,
              **params: Any) -> Path:
    """Copy the template to ``dest`` and set the given parameters.

    Parameters
    ----------
    dest : path
        The new case folder; it must not exist yet.
    template : path
        The case to copy: by default the package's template (``cases/template``
        in a checkout), or ``$VB_TEMPLATE_DIR`` if set.
    **params
        Entries of ``caseParameters`` to change, e.g. ``Gamma=0.9, nx=32``.

    Returns
    -------
    Path
        The case folder.

    Raises
    ------
    ParameterError
        Before anything is written, if a parameter or their combination is out
        of range (the template's values fill in what is not given), or if
        ``dest`` is not a path, is under a file, or is a path that OpenFOAM
        cannot run a case in.
    SetupError
        If the template is not there, naming the path and ``VB_TEMPLATE_DIR``.
    FileExistsError
        If ``dest`` exists.
    """
    dest, template = check_case_path(dest), require_template(template)
    checked = read_parameters(template).replace(**params)
    if dest.exists():
        raise FileExistsError(f"case {dest} exists already")
    under = next((p for p in dest.absolute().parents if p.exists()), None)
    if under is not None and not under.is_dir():
        raise ParameterError("case", str(dest), "a path under a folder", f"{under} is a file")

    shutil.copytree(template, dest, ignore=shutil.ignore_patterns(
        "test", "log.*", "postProcessing", "processor*", "polyMesh", "[1-9]*", "0", "*.foam"))
    _write_entries(dest, checked, params)
    path = dest / PARAMETER_FILE
    changed = ", ".join(params) or "nothing"
    path.write_text(f"// Made by pyanalysis from {template} (changed: {changed})\n"
                    + path.read_text())
    # ParaView and pyvista open a case through an empty <case>.foam
    (dest / f"{dest.name}.foam").touch()
    logger.info("made case %s (%s)", dest, ", ".join(f"{k}={v}" for k, v in params.items()))
    return dest
