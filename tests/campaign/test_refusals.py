"""Bad or hostile input to the campaign layer ends as one line and exit 2, nothing written.

Each case here was found by probing the command line; before this layer
each one crashed, grew without bound, or was silently changed.  None needs
the solver: every refusal comes before anything runs.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pyanalysis.analysis.growth import fit_growth
from pyanalysis.analysis.onset_search import OnsetSearch
from pyanalysis.campaign import MAX_CASES, MAX_CELLS, case_settings, plan_cases, read_results
from pyanalysis.campaign.onset import growth_exponent
from pyanalysis.campaign.plan import parse_values, run_length
from pyanalysis.campaign.sweep import run_sweep
from pyanalysis.cli import main
from pyanalysis.errors import ParameterError
from pyanalysis.foam import check_parameters
from pyanalysis.jsonout import write


def refused(argv: list[str], capsys: pytest.CaptureFixture[str], *words: str,
            status: int = 2) -> str:
    """Run the command line; it must exit ``status`` (2) with one line naming ``words``."""
    assert main(argv) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert "Traceback" not in err
    for word in words:
        assert word in err, err
    return err


SWEEP = ["sweep", "--gamma", "1", "--mesh", "8x8", "--periods", "2"]


# --- Size limits, before anything is allocated or written -----------------------

def test_a_huge_range_is_refused_before_it_is_made(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    # Before: 1e8 values, 17 GB of memory, nothing printed.
    refused(["sweep", "--gamma", "0.9:1.0:1e-9", "--out", str(tmp_path / "o")], capsys,
            "Gamma", f"at most {MAX_CASES} values")
    with pytest.raises(ParameterError, match="at most"):
        parse_values("Gamma", "0:1e308:1e-308")
    assert not (tmp_path / "o").exists()


def test_a_huge_mesh_is_refused_before_seeding(tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    # Before: 74.5 GiB allocated while seeding, then a half-made case.
    refused(["sweep", "--gamma", "1", "--mesh", "100000x100000", "--out", str(tmp_path / "o")],
            capsys, "nx", "32-bit labels")
    refused(["sweep", "--gamma", "1", "--mesh", "10000x10000", "--out", str(tmp_path / "o")],
            capsys, "cells", f"at most max_cells = {MAX_CELLS}")
    assert not (tmp_path / "o").exists()


def test_the_limits_can_be_raised_on_purpose() -> None:
    assert len(plan_cases({"Gamma": [0.5 + 0.001 * i for i in range(1200)]},
                          max_cases=2000)) == 1200
    with pytest.raises(ParameterError, match="max_cases"):
        plan_cases({"Gamma": [0.5 + 0.001 * i for i in range(1200)]})
    assert plan_cases({"Gamma": [1.0]}, {"nx": 4096, "nz": 4096},
                      max_cells=4096**2)[0].params["nx"] == 4096


def test_an_onset_search_of_too_many_first_points_is_refused(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # Before: about 146 case folders made before any run.
    refused(["onset", "--initial", "100000", "--mesh", "8x8", "--periods", "2",
             "--out", str(tmp_path / "o")], capsys, "initial", "max_cases")
    assert not (tmp_path / "o").exists()


# --- Values the solver would trap on, or OpenFOAM could not read -------------------

@pytest.mark.parametrize(("extra", "named"), [
    (["--gamma", "1e300"], "Gamma"),            # before: SIGFPE in the solver
    (["--gamma", "1e308"], "Gamma"),            # before: unreadable for OpenFOAM
    (["--gamma", "1", "--set", "R=1e308"], "R"),
])
def test_a_value_beyond_the_scales_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                              extra: list[str], named: str) -> None:
    refused(["sweep", "--mesh", "8x8", "--periods", "2", *extra, "--out", str(tmp_path / "o")],
            capsys, f"{named} = ", "out of range")
    assert not (tmp_path / "o").exists()


# --- Options that were dropped without a word ----------------------------------

@pytest.mark.parametrize(("extra", "named"), [
    (["--set", "Gamma=1.1"], "Gamma"),
    (["--set", "nx=4"], "nx"),
    (["--set", "sideWalls=slip", "--sides", "noSlip"], "sideWalls"),
    (["--set", "periods=4"], "periods"),
    (["--vary", "Gamma=1,2"], "Gamma"),
])
def test_an_option_set_twice_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                        extra: list[str], named: str) -> None:
    refused(SWEEP + extra + ["--out", str(tmp_path / "o")], capsys, named)
    assert not (tmp_path / "o").exists()


def test_set_side_walls_alone_is_used_not_dropped() -> None:
    # Before: the default --sides noSlip replaced it.
    from pyanalysis.cli import build_parser
    from pyanalysis.cli.sweep import _settings, _sides

    args = build_parser().parse_args(SWEEP + ["--set", "sideWalls=slip", "--out", "x"])
    fixed = _settings(args)
    assert _sides(args, fixed) == ["slip"] and "sideWalls" not in fixed


@pytest.mark.parametrize(("option", "value", "named"), [
    ("--gamma", "", "Gamma"),       # before: the template's Gamma ran
    ("--sides", ",", "--sides"),    # before: an empty sweep, exit 0
])
def test_an_empty_list_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                  option: str, value: str, named: str) -> None:
    argv = ["sweep", "--mesh", "8x8", "--periods", "2", option, value, "--out",
            str(tmp_path / "o")]
    refused(argv, capsys, named, "one value or more")
    assert not (tmp_path / "o").exists()


def test_a_short_run_gets_a_spin_up_inside_it() -> None:
    # Before: --periods 1 was refused over averageFrom, which the user never set.
    assert run_length(1) == {"periods": 1, "writeEvery": 1, "averageFrom": 0.5}
    assert run_length(40) == {"periods": 40, "writeEvery": 5, "averageFrom": 15}
    assert run_length(0.5)["writeEvery"] == 0.5
    check_parameters(case_settings(periods=1))


def test_a_sweep_of_a_3d_box_is_refused_up_front(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    # Before: every case ran, then failed to measure with a traceback.
    refused(SWEEP + ["--set", "box=threeD", "--set", "ny=2", "--out", str(tmp_path / "o")],
            capsys, "box", "twoD")


# --- Output folders --------------------------------------------------------------

def test_output_folders_that_cannot_be_used(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    for out, reason in ((a_file, "it is a file"), (a_file / "below", "Not a directory"),
                        (Path("/sys/kernel"), "Permission denied"),
                        (tmp_path / "a b", "white space")):
        refused(SWEEP + ["--out", str(out)], capsys, "out", reason)
    refused(["theory", "all", "--out", str(a_file / "below")], capsys, "--out", "Not a directory")
    assert not (tmp_path / "a b").exists()


def test_an_empty_out_is_not_the_working_folder(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as status:
        main(SWEEP + ["--out", ""])
    assert status.value.code == 2
    assert "an empty path" in capsys.readouterr().err


def test_more_ranks_than_cores_are_refused_first(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    from pyanalysis.foam import solver_available

    if not solver_available():
        pytest.skip("the check follows the check that the solver is built")
    cores = len(os.sched_getaffinity(0))
    refused(SWEEP + ["--np", str(cores + 1), "--out", str(tmp_path / "o")], capsys,
            "processes", f"at most {cores}")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("command", [SWEEP, ["onset", "--range", "1:1.2"],
                                     ["study", "run", "--scenes", "bouncing"]],
                         ids=["sweep", "onset", "study"])
def test_more_workers_than_cores_are_refused_first(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str],
                                                   command: list[str]) -> None:
    """Before: study run --workers 99 started 38 solvers at once on 2 cores."""
    cores = len(os.sched_getaffinity(0))
    refused(command + ["--workers", str(cores + 1), "--out", str(tmp_path / "o")], capsys,
            "workers", f"at most {cores}")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(("call", "name"), [
    (lambda: case_settings(mesh="16x16"), "mesh"),
    (lambda: case_settings(mesh=(8, 8, 8)), "mesh"),
    (lambda: case_settings(mesh=(8, 8.5)), "nz"),
    (lambda: run_sweep({"Gamma": 1.0}, "unused"), "Gamma"),
    (lambda: run_sweep({"Gamma": [1.0]}, "unused", seed="rho"), "seed"),
    (lambda: plan_cases({"Gamma": [1.0]}, seed="rho"), "seed"),
], ids=["mesh a string", "mesh of three", "nz not an integer", "values a number", "seed a word",
        "plan seed a word"])
def test_python_calls_of_the_wrong_type_are_named(call: Any, name: str) -> None:
    """Before: mesh="16x16" gave nx='1', nz='6'; (8, 8, 8) dropped a value; a number of
    values raised "object of type 'float' has no len()"; seed="rho" AttributeError."""
    with pytest.raises(ParameterError) as error:
        call()
    assert error.value.name == name


def test_a_batch_queue_takes_more_workers_than_cores() -> None:
    from pyanalysis.foam.executors import LocalExecutor
    from pyanalysis.foam.slurm import SlurmExecutor

    cores = len(os.sched_getaffinity(0))
    SlurmExecutor().check_workers(cores + 1)
    LocalExecutor().check_workers(cores)
    with pytest.raises(ParameterError, match="workers"):
        LocalExecutor().check_workers(cores + 1)


@pytest.mark.parametrize(("command", "option", "value"), [
    (SWEEP, "--partition", "compute"),
    (SWEEP, "--time", "1:00:00"),
    (SWEEP, "--sbatch-arg=--account=x", None),
    (["onset", "--range", "1:1.2"], "--mpi-launcher", "srun"),
    (["study", "run"], "--site", "slurm.toml"),
])
def test_slurm_options_need_the_slurm_executor(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                               command: list[str], option: str,
                                               value: str | None) -> None:
    given = [option] if value is None else [option, value]
    refused(command + given + ["--out", str(tmp_path / "o")], capsys,
            option.split("=")[0], "with --executor slurm only")
    assert not (tmp_path / "o").exists()


def test_a_bad_site_file_is_refused_with_its_key_named(tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    site = tmp_path / "slurm.toml"
    site.write_text('sbatch_args = ["--ntasks=8"]\n')
    refused(SWEEP + ["--executor", "slurm", "--site", str(site), "--out", str(tmp_path / "o")],
            capsys, "--ntasks=8", "--np sets it")
    assert not (tmp_path / "o").exists()


def test_files_get_the_umask_not_0600(tmp_path: Path) -> None:
    write(tmp_path / "t.json", {"a": 1})
    mask = os.umask(0)
    os.umask(mask)
    assert (tmp_path / "t.json").stat().st_mode & 0o777 == 0o666 & ~mask


def test_a_truncated_table_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "results.json").write_text('{"cases": {"Gamma1": {"status": "do')
    with pytest.raises(ParameterError, match="delete it to rebuild"):
        read_results(tmp_path)
    refused(["report", str(tmp_path)], capsys, "results", "not valid JSON")


# --- Non-results are not results ---------------------------------------------------

def test_two_periods_give_no_exponent() -> None:
    # Before: +0.08 from two periods, without an error bar, was reported.
    fit = fit_growth(2 * math.pi * np.arange(1, 3), np.array([1e-3, 1.7e-3]), skip=3)
    assert math.isnan(fit.exponent) and math.isnan(fit.stderr)
    assert math.isnan(growth_exponent({"status": "done", "measures": {
        "growth_exponent": 0.08, "growth_stderr": None}}))


def test_an_onset_search_concludes_nothing_from_no_result() -> None:
    search = OnsetSearch(0.8, 1.6, 0.01, initial=3)
    for g in search.propose():
        search.record(g, math.nan if g == 1.2 else 0.08)
    result = search.result()
    assert not result.found and search.failed
    assert "non-negative" not in result.message and "1.2" in result.message


# --- The theory's command line --------------------------------------------------------

def theory(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "pyanalysis", "theory", *args],
                          capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize(("args", "named"), [
    # Before: "stays negative (at most nan)", exit 0
    (["onset", "--method", "floquet", "--R", "1e-9"], "NaN"),
    # Before: NaN printed, exit 0
    (["sigma", "--gamma", "1.2", "--q-max", "1e200", "--n", "3"], "q-max"),
    # Before: a traceback from matplotlib
    (["map", "-o", "x.txt"], "does not end in .png"),
])
def test_theory_refuses_what_it_cannot_compute_or_write(tmp_path: Path, args: list[str],
                                                        named: str) -> None:
    out = subprocess.run([sys.executable, "-m", "pyanalysis", "theory", *args],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    assert out.stderr.count("\n") == 1 and named in out.stderr
    assert out.stdout == "" and list(tmp_path.iterdir()) == []


def test_theory_map_into_a_folder_is_refused(tmp_path: Path) -> None:
    # Before: it wrote <folder>.png beside the folder.
    out = theory("map", "-o", str(tmp_path))
    assert out.returncode == 2 and "is a folder" in out.stderr
    assert not tmp_path.with_suffix(".png").exists()


def test_an_onset_below_the_first_scan_point_is_a_bound() -> None:
    # Before: "gamma_c = 1.000001" reported as a crossing.
    data = json.loads(theory("onset", "--L", "1e9", "--json").stdout)
    assert data["kind"] == "bound" and "gamma_c <= 1.000001" in data["message"]


def test_units_of_an_overflowing_drive_are_refused(capsys: pytest.CaptureFixture[str]) -> None:
    # Before: ZeroDivisionError
    refused(["units", "--frequency", "1e308", "--amplitude", "0.002", "--width", "0.006",
             "--height", "0.006", "--nu", "5e-3", "--temperature", "0.0018"], capsys,
            "frequency")


# --- Issue 20: the theory's overflows and unbounded work, refused in one line ----------

@pytest.mark.parametrize(("args", "named"), [
    # Before: OverflowError tracebacks
    (["onset", "--R", "1e160"], "R = 1e+160"),
    (["onset", "--L", "1e-300"], "L = 1e-300"),
    (["fig1", "--R", "1e160", "-o", "f.png"], "R = 1e+160"),
    (["sigma", "--gamma", "1.2", "--L", "1e-300"], "L = 1e-300"),
    # Before: 14.9 GiB tried; more than 120 s without a bound
    (["sigma", "--gamma", "1.2", "--n", "2000000000"], "n <= 100000"),
    (["onset", "--M", "1000"], "M <= 100"),
    # Before: an empty map drawn
    (["map", "--methods", ",", "-o", "m.png"], "methods"),
    (["all", "--methods", ",", "--out", "o"], "methods"),
])
def test_theory_refuses_overflows_and_unbounded_work(tmp_path: Path, args: list[str], named: str,
                                                     capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    refused(["theory", *args], capsys, named)
    assert list(tmp_path.iterdir()) == []


def test_the_theory_functions_refuse_what_is_not_their_input() -> None:
    from pyanalysis.theory.stability import ModelParameters, sigma_eff

    # Before: '0.2' was read as a number; None raised AttributeError
    with pytest.raises(ParameterError, match="q = '0.2'"):
        sigma_eff("0.2", 1.2, ModelParameters())
    with pytest.raises(ParameterError, match="params = None"):
        sigma_eff(0.2, 1.2, None)  # type: ignore[arg-type]
    assert sigma_eff(np.array([0.2]), 1.2, ModelParameters()).shape == (1,)


@pytest.mark.parametrize("command", [["fig1", "-o"], ["all", "--out"]])
def test_a_full_disk_is_named_and_leaves_no_empty_figure(
        small_disk: Path, full_disk: Callable[[], Path], command: list[str],
        capsys: pytest.CaptureFixture[str]) -> None:
    """Before: tracebacks, and 0-byte fig1.png left behind."""
    target = small_disk / "fig1.png" if command[0] == "fig1" else small_disk
    filler = full_disk()
    refused(["theory", command[0], command[1], str(target)], capsys, "could not write",
            "No space left on device", status=1)
    assert [p.name for p in small_disk.iterdir()] == ["filler"]
    filler.unlink()
    if command[0] == "fig1":
        assert main(["theory", "fig1", "-o", str(target)]) == 0
        assert target.read_bytes()[:4] == b"\x89PNG"


def test_parse_values_keeps_its_limit_exact_and_refuses_empty_items() -> None:
    # Before: 5 values with a limit of 5 were "at most 5 values"; 1,,2 was read as 1,2
    assert parse_values("Gamma", "1:1.4:0.1", 5) == [1.0, 1.1, 1.2, 1.3, 1.4]
    with pytest.raises(ParameterError, match="at most 5 values"):
        parse_values("Gamma", "1:1.5:0.1", 5)
    with pytest.raises(ParameterError, match="no empty item"):
        parse_values("Gamma", "1,,2")
    with pytest.raises(ParameterError, match="no empty item"):
        parse_values("Gamma", "1,2,")


def test_a_lock_survives_its_file_deleted_by_hand(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """Before: deleting .campaign.lock let a second sweep stop the first's solvers."""
    holder = subprocess.Popen([sys.executable, "-c",
                               "import sys, time; from pyanalysis.campaign.lock import "
                               "campaign_lock\nwith campaign_lock(sys.argv[1]):\n"
                               "    print('held', flush=True); time.sleep(60)", str(tmp_path)],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "held\n"
        (tmp_path / ".campaign.lock").unlink()
        refused(SWEEP + ["--out", str(tmp_path)], capsys, "is in use")
        refused(["sweep", "--cancel", "--out", str(tmp_path)], capsys, "is in use")
    finally:
        holder.kill()
        holder.wait()


@pytest.mark.parametrize(("option", "value", "named"), [
    ("--set", "writeEvery=1e-4", "max_writes = 500"),         # before: 64 MB in 15 s
    ("--set", "samplesPerPeriod=1e6", "max_samples = 1000000"),  # before: 32 MB in 90 s
])
def test_a_case_that_would_write_without_bound_is_refused(tmp_path: Path, option: str,
                                                          value: str, named: str,
                                                          capsys: pytest.CaptureFixture[str]
                                                          ) -> None:
    refused(SWEEP + [option, value, "--out", str(tmp_path / "o")], capsys, named, "raise --max-")
    refused(["onset", "--mesh", "8x8", "--periods", "2", option, value, "--out",
             str(tmp_path / "o")], capsys, named)
    assert not (tmp_path / "o").exists()
    # Raised on purpose, the plan is made
    assert plan_cases({"Gamma": [1.0]}, {"writeEvery": 1e-4, "periods": 2, "averageFrom": 1},
                      max_writes=20000)


def test_a_results_row_that_is_not_a_result_is_run_again_not_skipped(tmp_path: Path,
                                                                     caplog: pytest.LogCaptureFixture
                                                                     ) -> None:
    """Before: {"status": "done"} without measures skipped a cut-off case; a list raised
    AttributeError; report then failed with KeyError: 'measures'."""
    write(tmp_path / "results.json", {"cases": {"a": {"status": "done"}, "b": [1, 2],
                                                "c": {"status": "done", "measures": {"A": 1}}}})
    assert list(read_results(tmp_path)["cases"]) == ["c"]
    assert "case a is not a result (done without its measures)" in caplog.text
    assert "case b is not a result (a JSON list" in caplog.text
    table = read_results(tmp_path, keep_copy=True)
    assert list(table["cases"]) == ["c"]
    assert "'b': [" in (tmp_path / "results.json.unreadable-1").read_text().replace('"', "'")


def test_report_checks_its_options_and_folder_before_the_work(
        tmp_path: Path, small_disk: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Before: --animate bogus and --frames 0 warned and exited 0; a read-only RUNDIR
    failed after 33 s of work."""
    refused(["report", str(tmp_path), "--frames", "0"], capsys, "frames")
    refused(["report", str(tmp_path), "--animate", "bogus"], capsys, "--animate", "bogus")
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    refused(["report", str(small_disk)], capsys, "RUNDIR", "Read-only file system")


def test_one_folder_holds_one_campaign_of_one_kind(tmp_path: Path) -> None:
    from pyanalysis.campaign.run import check_same_campaign

    sweep = {"cases": {"a": {}}, "campaign": {"varied": {"Gamma": [1.0]},
                                             "fixed": {"nx": 8, "nz": 8}, "seed": None}}
    # More values of the same sweep, and the extremes one at a time, are one campaign each
    check_same_campaign(tmp_path, sweep, {"varied": {"Gamma": [1.1]},
                                          "fixed": {"nx": 8, "nz": 8}, "seed": None})
    check_same_campaign(tmp_path, {"cases": {"a": {}}, "campaign": {"extremes": ["a"]}},
                        {"extremes": ["b"], "cpu_limit": 120.0})
    with pytest.raises(ParameterError, match="fixed nx = 16, the table's 8"):
        check_same_campaign(tmp_path, sweep, {"fixed": {"nx": 16, "nz": 8}, "seed": None})
    with pytest.raises(ParameterError, match="another kind"):
        check_same_campaign(tmp_path, sweep, {"onset_search": True,
                                              "fixed": {"nx": 8, "nz": 8}, "seed": None})


def test_the_python_api_names_what_is_not_its_input(tmp_path: Path) -> None:
    """Found by the probe of issue 20: TypeErrors from deep inside."""
    from pyanalysis.campaign import run_sweep
    from pyanalysis.pde.maps import stability_map

    with pytest.raises(ParameterError, match="base = 'x'"):
        stability_map(tmp_path, "H", [5.0], [1.2], base="x")  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="out = None"):
        run_sweep({"Gamma": [1.0]}, None)  # type: ignore[arg-type]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(("kwargs", "named"), [
    ({"count": 100}, "count <= 20"),                  # before: hundreds of solver runs
    ({"count": 4, "parameters": {"nx": 1, "nz": 1}}, "count <= 1"),  # before: ARPACK's ncv
    ({"settle_periods": float("nan")}, "settle_periods"),
    ({"tolerance": -1.0}, "tolerance"),
    ({"parameters": {"Gamma": -1.0}}, "Gamma"),       # before: refused only once made
])
def test_solver_floquet_checks_its_input_before_any_case(tmp_path: Path, kwargs: dict[str, Any],
                                                         named: str) -> None:
    from pyanalysis.experiments.solver_floquet import solver_floquet

    arguments: dict[str, Any] = {"parameters": {"nx": 8, "nz": 8}} | kwargs
    with pytest.raises(ParameterError, match=named):
        solver_floquet(tmp_path / "o", **arguments)
    assert not (tmp_path / "o").exists()


def test_a_full_disk_met_by_any_writer_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """The command line's backstop for writers outside jsonout (the sweep report's figures)."""
    import errno

    def full(*args: Any, **kwargs: Any) -> None:
        raise OSError(errno.ENOSPC, "No space left on device", str(tmp_path / "f.png"))

    monkeypatch.setattr("pyanalysis.reports.theory.plot_fig1", full)
    refused(["theory", "fig1", "-o", str(tmp_path / "f.png")], capsys, "could not write",
            "f.png", "No space left on device", status=1)


def test_ctrl_c_anywhere_is_one_line_and_130(monkeypatch: pytest.MonkeyPatch,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    def pressed(*args: Any, **kwargs: Any) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr("pyanalysis.cli.theory.onset", pressed)
    refused(["theory", "onset"], capsys, "interrupted", status=130)


def test_units_beyond_the_models_scales_are_refused(capsys: pytest.CaptureFixture[str]) -> None:
    # Found by the probe: L = 1e-316 printed with exit 0, refused by every command after
    refused(["units", "--frequency", "50", "--amplitude", "0.002", "--width", "1e-320",
             "--height", "0.006", "--nu", "5e-3", "--temperature", "0.0018"], capsys,
            "L = 1.00640836e-316", "1e-100 <= L")


def test_scene_report_checks_its_out_before_measuring(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "file").write_text("")
    refused(["scene", "report", "bouncing", "--out", str(tmp_path / "file")], capsys,
            "out", "it is a file")


def test_the_python_api_names_what_the_second_probe_found(tmp_path: Path) -> None:
    """Before: an empty table for a file, AttributeError, a limit of -1 named as a
    case count, TypeError, and a film of 1e8 frames run until blockMesh failed."""
    from pyanalysis.campaign import plan_cases
    from pyanalysis.experiments.animation import check_frames
    from pyanalysis.experiments.solver_floquet import solver_floquet
    from pyanalysis.pde.stability import pde_stability

    a_file = tmp_path / "f"
    a_file.write_text("")
    with pytest.raises(ParameterError, match="it is a file"):
        read_results(a_file)
    with pytest.raises(ParameterError, match="params"):
        pde_stability({"gamma": 1.2}, [1])  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="max_cases = -1"):
        plan_cases({"Gamma": [1.0]}, max_cases=-1)
    with pytest.raises(ParameterError, match="parameters = None"):
        solver_floquet(tmp_path / "o", None)  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="frames <= 200"):
        check_frames(100_000_000)
    assert not (tmp_path / "o").exists()
