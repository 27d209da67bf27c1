"""What an installed package needs: its version, its dependencies' bounds, its
template, and the errors that say where the template and the project are looked for."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import pyanalysis
from pyanalysis.foam.environment import TEMPLATE_DIR

ROOT = Path(__file__).resolve().parents[1]


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _lock() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "requirements.lock").read_text().splitlines():
        if "==" in line and not line.startswith("#"):
            name, version = line.split("==")
            pins[re.sub(r"[-_.]+", "-", name).lower()] = version
    return pins


def test_dependencies_have_lower_bounds_and_the_lock_pins_each_of_them() -> None:
    project = _pyproject()["project"]
    requirements = project["dependencies"] + [
        r for extra in project["optional-dependencies"].values() for r in extra]
    pins = _lock()
    for requirement in requirements:
        match = re.fullmatch(r"([A-Za-z0-9_.-]+)>=([0-9.]+)", requirement)
        assert match, f"{requirement}: a lower bound only (exact versions: requirements.lock)"
        name, bound = match.groups()
        pinned = pins[re.sub(r"[-_.]+", "-", name).lower()]
        assert tuple(map(int, pinned.split(".")[:2])) >= tuple(map(int, bound.split(".")[:2])), (
            requirement, pinned)


def test_version_is_one_and_the_command_prints_it() -> None:
    out = subprocess.run([sys.executable, "-m", "pyanalysis", "--version"], capture_output=True,
                         text=True, check=True).stdout
    assert out.strip() == f"pyanalysis {pyanalysis.__version__}"
    assert re.search(rf"^version: {re.escape(pyanalysis.__version__)}$",
                     (ROOT / "CITATION.cff").read_text(), flags=re.M)


def test_licence_and_citation_are_there() -> None:
    assert "GNU GENERAL PUBLIC LICENSE" in (ROOT / "LICENSE").read_text()
    assert _pyproject()["project"]["license"] == "GPL-3.0-or-later"
    citation = (ROOT / "CITATION.cff").read_text()
    assert "doi: 10.1103/PhysRevLett.75.2328" in citation and "license: GPL-3.0-or-later" in citation


def test_the_package_template_is_the_checkout_template() -> None:
    assert TEMPLATE_DIR == (ROOT / "cases" / "template").resolve()
    data = _pyproject()["tool"]["setuptools"]["package-data"]["pyanalysis.foam"]
    packaged = {f for pattern in data
                for f in (ROOT / "pyanalysis" / "foam").glob(pattern) if f.is_file()}
    tracked = subprocess.run(["git", "ls-files", "cases/template"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout.split()
    assert {str(f.relative_to(ROOT / "pyanalysis" / "foam" / "template")) for f in packaged} == {
        str(Path(f).relative_to("cases/template")) for f in tracked}


def _run(code: str, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=os.environ | {"PYTHONPATH": str(ROOT)} | env)


@pytest.mark.parametrize(("variable", "code"), [
    ("VB_TEMPLATE_DIR", "import pyanalysis as pa; pa.make_case('{tmp}/case')"),
    ("VB_PROJECT_DIR", "from pyanalysis.foam.environment import foam_environment; "
                       "foam_environment()"),
])
def test_a_missing_template_or_project_is_an_error_that_names_the_variable(
        tmp_path: Path, variable: str, code: str) -> None:
    missing = tmp_path / "nowhere"
    result = _run(code.format(tmp=tmp_path), **{variable: str(missing)})
    assert result.returncode != 0
    last = result.stderr.strip().splitlines()[-1]
    assert last.startswith("pyanalysis.errors.SetupError:"), last
    assert variable in last and str(missing) in last


def test_the_template_variable_chooses_the_template(tmp_path: Path) -> None:
    template = tmp_path / "mine"
    shutil.copytree(ROOT / "cases" / "template", template)
    result = _run(f"import pyanalysis as pa; pa.make_case('{tmp_path}/case', nx=8)",
                  VB_TEMPLATE_DIR=str(template))
    assert result.returncode == 0, result.stderr
    assert f"Made by pyanalysis from {template}" in (tmp_path / "case" / "caseParameters").read_text()


@pytest.mark.slow
def test_a_built_wheel_makes_cases_from_another_folder(tmp_path: Path) -> None:
    """The wheel (as ``pip install .`` builds it) carries the template, and an
    installed package makes a case with it away from the checkout.  Slow: pip
    fetches the build backend (setuptools) into its isolated build."""
    wheels, target, elsewhere = tmp_path / "wheels", tmp_path / "site", tmp_path / "elsewhere"
    elsewhere.mkdir()
    # From a copy of the tracked files (links kept): setuptools writes its
    # egg-info and build/python into the source tree
    source = tmp_path / "source"
    tracked = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    for name in tracked:
        (source / name).parent.mkdir(parents=True, exist_ok=True)
        if (ROOT / name).is_symlink():
            (source / name).symlink_to(os.readlink(ROOT / name))
        elif (ROOT / name).is_file():
            shutil.copy2(ROOT / name, source / name)
    pip = [sys.executable, "-m", "pip", "-q"]
    subprocess.run([*pip, "wheel", "--no-deps", "-w", str(wheels), str(source)], check=True,
                   cwd=tmp_path, timeout=600)
    (wheel,) = wheels.glob("pyanalysis-*.whl")
    subprocess.run([*pip, "install", "--no-deps", "--target", str(target), str(wheel)], check=True,
                   timeout=300)
    code = ("import pyanalysis as pa; c = pa.make_case('case', nx=8); print(pa.__file__); "
            "print(open(c / 'caseParameters').readline())")
    env = {k: v for k, v in os.environ.items() if not k.startswith("VB_")}
    result = subprocess.run([sys.executable, "-c", code], cwd=elsewhere, capture_output=True,
                            text=True, env=env | {"PYTHONPATH": str(target)}, timeout=120)
    assert result.returncode == 0, result.stderr
    module, made = result.stdout.splitlines()[:2]
    assert module.startswith(str(target))
    assert f"Made by pyanalysis from {target}/pyanalysis/foam/template" in made
    assert (elsewhere / "case" / "case.foam").is_file()
    assert os.access(elsewhere / "case" / "Allrun", os.X_OK)
