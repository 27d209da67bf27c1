"""Small edits of a made case that only verification runs need."""

from __future__ import annotations

import re
from pathlib import Path


def switch_off_gravity(case: Path) -> None:
    """Set g = 0 in the solver's dictionary (caseParameters' g also sets the units)."""
    path = case / "constant" / "granularProperties"
    text, count = re.subn(r"^g\s+\$g;", "g           0;", path.read_text(), flags=re.M)
    assert count == 1, "the template's granularProperties no longer has 'g $g;'"
    path.write_text(text)


def replace_in(path: Path, old: str, new: str) -> None:
    """Change one setting of a dictionary, failing if it is not there."""
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new))


def continue_run(case: Path, periods: float) -> None:
    """Run a finished case on to ``periods``, from its last written time, as
    a resumed sweep does (the solver starts from the latest time)."""
    import subprocess

    from pyanalysis.foam.environment import environ_with_foam

    replace_in(case / "caseParameters", _entry(case, "periods"), f"periods     {periods:g};")
    (case / "log.vibratedBedFoam").rename(case / "log.vibratedBedFoam.first")
    subprocess.run(["vibratedBedFoam"], cwd=case, env=environ_with_foam(), check=True,
                   capture_output=True)


def _entry(case: Path, name: str) -> str:
    match = re.search(rf"^{name}\s+[^;]*;", (case / "caseParameters").read_text(), flags=re.M)
    assert match, f"no {name} in {case / 'caseParameters'}"
    return match.group(0)
