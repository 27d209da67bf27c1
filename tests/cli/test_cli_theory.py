"""The command line: ``python -m pyanalysis theory ...`` run as a user runs it, and
the same ``main`` called in this process (no interpreter start per test)."""

import json
import subprocess
import sys
from types import SimpleNamespace

import pytest

from pyanalysis.cli import main


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "pyanalysis", "theory", *args],
                          capture_output=True, text=True, cwd=cwd, timeout=300)


@pytest.fixture
def theory(capsys):
    """``main(["theory", ...])``: its exit status (argparse's too) and its output."""
    def call(*args):
        try:
            status = main(["theory", *args])
        except SystemExit as exc:
            status = exc.code
        out = capsys.readouterr()
        return SimpleNamespace(returncode=status, stdout=out.out, stderr=out.err)
    return call


def test_bounce_json():
    out = run("bounce", "--gamma", "1.1", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert abs(data["t1"] - 2.88225) <= 0.5e-5
    assert data["tau0"] == pytest.approx(data["t1"] - data["t0"])


def test_onset_json_over_modes(theory):
    out = theory("onset", "--L", "10", "--R", "10", "--T", "10", "--M", "2", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["m"] == 1 and abs(data["gamma_c"] - 1.12) <= 0.005
    assert [mode["m"] for mode in data["modes"]] == [1, 2]


def test_sigma_table(theory):
    out = theory("sigma", "--gamma", "1.2", "--q-max", "0.8", "--n", "5", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["q"] == pytest.approx([0.0, 0.2, 0.4, 0.6, 0.8])
    assert data["sigma_eff"][0] < 0.0 < data["sigma_eff"][2]


@pytest.mark.parametrize("args, name", [
    (["bounce", "--gamma", "1.0"], "gamma"),
    (["bounce", "--gamma", "3.3"], "gamma"),
    (["bounce", "--gamma", "nan"], "gamma"),
    (["onset", "--R", "0"], "R"),
    (["onset", "--T", "-2"], "T"),
    (["onset", "--L", "nan"], "L"),
    (["onset", "--m", "0"], "m"),
    (["onset", "--m", "1.5"], "--m"),
    (["onset", "--method", "exact"], "--method"),
    (["sigma", "--gamma", "1.2", "--q-min", "-0.5"], "q-min"),
    (["sigma", "--gamma", "1.2", "--n", "0"], "n"),
])
def test_bad_input_is_one_line_exit_2(theory, args, name):
    out = theory(*args)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert "Traceback" not in out.stderr and name in lines[0]
    assert out.stdout == ""


@pytest.mark.heavy
def test_all_writes_outputs(tmp_path):
    out = run("all", "--out", str(tmp_path / "theory"), "--methods", "averaged")
    assert out.returncode == 0, out.stderr
    for name in ("fig1.png", "stability_map.png", "theory.json"):
        assert (tmp_path / "theory" / name).stat().st_size > 0
    report = json.loads((tmp_path / "theory" / "theory.json").read_text())
    assert report["onset"]["averaged"]["gamma_c"] == pytest.approx(1.1185, abs=1e-4)
    assert report["onset"]["floquet"]["gamma_c"] > report["onset"]["averaged"]["gamma_c"]
    assert report["sigma_eff_zero"]["closed_form"] == pytest.approx(
        report["sigma_eff_zero"]["computed_gamma=1.2"], rel=1e-12)
