"""A campaign folder's records: its results table and a manifest beside each case.

``results.json`` holds one row per settled case (its status, what it varies,
its measures or why it failed) and what the campaign was asked to do;
``results.csv`` holds the rows' scalar columns for spreadsheets.  Both are
rewritten atomically after every case.  ``<case>.json`` beside each case
folder records how it was made (every parameter, the seed, the solver build,
the project's revision, the command line), so that a folder cannot be taken
for another campaign's case.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import shutil
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pyanalysis import jsonout
from pyanalysis.campaign.plan import CaseSpec
from pyanalysis.campaign.provenance import revision, solver_build
from pyanalysis.errors import ParameterError
from pyanalysis.foam.parameters import LATER_ENTRIES, CaseParameters

__all__ = [
    "RESULTS",
    "RESULTS_CSV",
    "STATUSES",
    "read_results",
    "row_problem",
    "write_results",
    "manifest_path",
    "write_manifest",
    "check_manifest",
]

logger = logging.getLogger(__name__)

#: The results table of a campaign folder, and its scalar columns.
RESULTS = "results.json"
RESULTS_CSV = "results.csv"
#: A settled case's status.
STATUSES = ("done", "failed")


def plain(obj: Any) -> Any:
    """``obj`` as the JSON values it is written as (NaN as None, tuples as lists)."""
    return json.loads(jsonout.dumps(obj))


def read_results(out: str | Path, keep_copy: bool = False) -> dict[str, Any]:
    """The results table of a campaign folder (empty if none yet).

    A row that is not a settled case's (not an object, no status, done
    without measures: a table edited by hand) is left out with a warning that
    names it, so that its case runs again; ``keep_copy`` keeps the file as it
    was beside it first (``results.json.unreadable-N``), for a caller that
    will rewrite it.

    Raises
    ------
    ParameterError
        If the table is not whole JSON (a file cut short by hand): deleting
        it rebuilds it from the case folders.
    """
    if Path(out).exists() and not Path(out).is_dir():
        raise ParameterError("out", str(out), "a campaign folder", "it is a file")
    path = Path(out) / RESULTS
    if not path.is_file():
        return {"cases": {}}
    try:
        table = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError("results", str(path), "a whole results table",
                             f"it is not valid JSON ({exc}); "
                             "delete it to rebuild it from the case folders") from None
    if not isinstance(table, dict) or not isinstance(table.get("cases"), dict):
        raise ParameterError("results", str(path), "a results table with its 'cases'",
                             "delete it to rebuild it from the case folders")
    bad = {name: why for name, row in table["cases"].items()
           if (why := row_problem(row)) is not None}
    if bad:
        if keep_copy:
            shutil.copy2(path, aside := jsonout.unused_name(path, "unreadable"))
            logger.warning("%s: a copy as it was is kept as %s", path, aside.name)
        for name, why in bad.items():
            # Not settled, then: a rerun resumes the case from its files
            logger.warning("%s: the row of case %s is not a result (%s): it is run again",
                           path, name, why)
            del table["cases"][name]
    return table


def row_problem(row: Any) -> str | None:
    """Why a results table's row is not one that a campaign wrote, or None if it is."""
    if not isinstance(row, dict):
        return f"a JSON {type(row).__name__}, not an object"
    status = row.get("status")
    if status not in STATUSES:
        return f"status {status!r}, not one of {', '.join(STATUSES)}"
    if status == "done" and not isinstance(row.get("measures"), dict):
        return "done without its measures"
    return None


def write_results(out: Path, table: dict[str, Any]) -> None:
    """The table as JSON, and its scalar columns as CSV; both replaced atomically."""
    jsonout.write(out / RESULTS, table)
    rows = []
    for name, row in table["cases"].items():
        flat = {"case": name, "status": row.get("status"), "reason": row.get("reason", "")}
        flat |= dict(row.get("point", {}))
        flat |= {k: v for k, v in (row.get("measures") or {}).items()
                 if isinstance(v, (int, float, str, bool)) or v is None}
        rows.append(flat)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(dict.fromkeys(k for r in rows for k in r)))
    writer.writeheader()
    writer.writerows(plain(rows))
    jsonout.write_text(out / RESULTS_CSV, buffer.getvalue())


def manifest_path(out: Path, name: str) -> Path:
    """The manifest of case ``name`` in campaign folder ``out``."""
    return out / f"{name}.json"


def write_manifest(out: Path, spec: CaseSpec, params: CaseParameters,
                   command: Sequence[str]) -> None:
    """Record how the case of ``spec`` was made, beside its folder."""
    jsonout.write(manifest_path(out, spec.name), {
        "case": spec.name,
        "point": spec.point,
        "set": spec.params,
        "parameters": params.entries(),
        "seed": spec.seed.as_dict() if spec.seed else None,
        "solver": solver_build(),
        "revision": revision(),
        "command": list(command),
        "made": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    })


def check_manifest(out: Path, spec: CaseSpec) -> None:
    """Refuse a case folder that was made with other parameters or another seed."""
    path = manifest_path(out, spec.name)
    try:
        old = json.loads(path.read_text()) if path.is_file() else {}
    except (json.JSONDecodeError, UnicodeDecodeError):
        old = {}
    seed = spec.seed.as_dict() if spec.seed else None
    made = old.get("set")
    if isinstance(made, dict):
        # Made before an entry existed: as if with the value that it had then
        made = {name: value for name, value in LATER_ENTRIES.items()
                if name in spec.params and name not in made} | made
    if made != plain(spec.params) or old.get("seed") != plain(seed):
        raise ParameterError("out", str(out), "a new folder, or the same campaign's",
                             f"{out / spec.name} was made with other parameters or seed")
