"""The PDE commands under hostile input: one line and exit 2 before any state, nothing lost.

Each test reproduces a finding of issue 20 against ``theory pde``, ``pde-onset``,
``pde-map`` and ``pde-levels``: two maps in one folder, a rerun with other
settings, values that crashed the workers, an unusable ``--out``, corrupt map
files, killed drivers that left their workers running, grids without a limit.
The maps here replace the PDE's column with a stand-in of known numbers (in
the workers too: they are forked), so that each test takes a second; the
kills run the real thing.
"""

from __future__ import annotations

import contextlib
import json
import os
import pickle
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from pyanalysis import errors
from pyanalysis.cli import main
from pyanalysis.errors import CorruptData, ParameterError, StageFailed, WriteFailed
from pyanalysis.foam.environment import PROJECT_DIR
from pyanalysis.pde import maps
from pyanalysis.pde.maps import MapPoint, read_map, stability_map
from pyanalysis.pde.params import BedParameters


def refused(argv: list[str], capsys: pytest.CaptureFixture[str], *words: str,
            status: int = 2) -> str:
    """Run the command line; it must exit ``status`` with one line naming ``words``."""
    assert main(argv) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    for word in words:
        assert word in err, err
    return err


class Calls:
    """The columns that the stand-in computed, in any process: one file each."""

    folder = Path()

    def __call__(self) -> list[float]:
        return sorted(float(p.name) for p in self.folder.iterdir())


def stand_in(base: BedParameters, axis: str, value: float, gammas: list[float],
             modes: list[int], L: float, sides: str, fineness: float,
             max_grid: int) -> list[MapPoint]:
    """A column of known exponents: gamma - value / 4, for every mode."""
    (Calls.folder / repr(value)).touch()
    return [MapPoint(value, g, (16, 32), {str(m): g - value / 4 for m in modes},
                     {str(m): "real" for m in modes}, g - value / 4, modes[0])
            for g in gammas]


def failing(*args: Any) -> list[MapPoint]:
    """A column whose worker raises the package's error (it must reach the driver)."""
    raise ParameterError("T", 0.5, "T > 1", "raised in a worker")


@pytest.fixture
def fake_columns(monkeypatch: pytest.MonkeyPatch, tmp_path_factory: pytest.TempPathFactory
                 ) -> Calls:
    """The stand-in column in the pool's workers (forked: they see the patch)."""
    monkeypatch.setattr(maps, "column", stand_in)
    monkeypatch.setattr("pyanalysis.reports.pde._paper_onsets", lambda *a: {})
    Calls.folder = tmp_path_factory.mktemp("calls")
    return Calls()


MAP = ["theory", "pde-map", "--axis", "H", "--modes", "1", "--workers", "1"]


# --- 1, 2: one map at a time in a folder, a rerun keeps what is there ----------------

def test_a_second_map_in_a_held_folder_is_refused(tmp_path: Path, fake_columns: Calls,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """Before: no lock; the first lost its H = 5 column, the second crashed (ValueError)."""
    holder = subprocess.Popen([sys.executable, "-c",
                               "import sys, time; from pyanalysis.campaign.lock import "
                               "campaign_lock\nwith campaign_lock(sys.argv[1]):\n"
                               "    print('held', flush=True); time.sleep(60)",
                               str(tmp_path)], stdout=subprocess.PIPE, text=True, cwd=PROJECT_DIR)
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "held\n"
        refused([*MAP, "--values", "5", "--gamma", "1.2", "--out", str(tmp_path)], capsys,
                "is in use", f"process {holder.pid}")
    finally:
        holder.kill()
        holder.wait()
    assert not (tmp_path / "map_H.json").exists() and fake_columns() == []


def test_a_rerun_with_other_drives_is_refused_and_one_with_fewer_values_keeps_all(
        tmp_path: Path, fake_columns: Calls, capsys: pytest.CaptureFixture[str]) -> None:
    """Before: another --gamma silently replaced the map; a subset of --values crashed
    (``ValueError: 2.5 is not in list``)."""
    base = [*MAP, "--out", str(tmp_path)]
    assert main([*base, "--values", "4,8", "--gamma", "1.2,1.4"]) == 0
    first = (tmp_path / "map_H.json").read_text()
    refused([*base, "--values", "4", "--gamma", "1.3"], capsys, "gammas", "map_H.json",
            "another --out")
    assert (tmp_path / "map_H.json").read_text() == first
    assert fake_columns() == [4.0, 8.0]
    assert main([*base, "--values", "4", "--gamma", "1.2,1.4"]) == 0
    assert fake_columns() == [4.0, 8.0]  # nothing computed again
    assert main([*base, "--values", "12", "--gamma", "1.4,1.2"]) == 0
    assert fake_columns() == [4.0, 8.0, 12.0]
    table = read_map(tmp_path / "map_H.json")
    assert table.values == [4.0, 8.0, 12.0] and len(table.points) == 6
    assert [c.value for c in table.columns] == [4.0, 8.0, 12.0]
    # gamma - H/4 = 0 at Gamma = 1 for H = 4: the column grows from its first drive
    assert table.columns[0].gamma_c == 1.2 and table.columns[1].gamma_c is None


def test_an_unreadable_map_is_set_aside_not_fatal(tmp_path: Path, fake_columns: Calls,
                                                  caplog: pytest.LogCaptureFixture) -> None:
    (tmp_path / "map_H.json").write_text('{"axis": "H", "points": [')
    assert main([*MAP, "--values", "4", "--gamma", "1.2", "--out", str(tmp_path)]) == 0
    assert "set aside as map_H.json.unreadable-1" in caplog.text
    assert (tmp_path / "map_H.json.unreadable-1").read_text() == '{"axis": "H", "points": ['
    assert len(read_map(tmp_path / "map_H.json").points) == 1


# --- 9: values checked before the pool, errors that pickle -------------------------

@pytest.mark.parametrize(("args", "named"), [
    (["--axis", "H", "--values", "nan", "--gamma", "1.2"], "values = nan"),
    (["--axis", "H", "--values=-5", "--gamma", "1.2"], "H = -5.0"),
    (["--axis", "H", "--values", "5", "--gamma", "nan"], "gamma = nan"),
    (["--axis", "b", "--values", "2", "--gamma", "1.2"], "b = 2.0"),
    (["--axis", "H", "--values", "5", "--gamma", "1,,2"], "no empty item"),
    (["--axis", "H", "--values", "5", "--gamma", "1.2", "--modes", "1,1"], "distinct"),
    (["--axis", "H", "--values", "0.1:100:0.1", "--gamma", "1:2:0.1"], "max_points = 1000"),
    (["--axis", "H", "--values", "5", "--gamma", "1.2", "--fineness", "1e3"], "max_grid"),
    (["--axis", "R", "--values", "1e300", "--gamma", "1.2"], "max_grid"),
    (["--axis", "H", "--values", "5", "--gamma", "1.2", "--L", "0"], "L = 0.0"),
    (["--axis", "H", "--values", "5", "--gamma", "1.2", "--workers", "0"], "workers"),
])
def test_bad_map_input_is_refused_before_any_work(tmp_path: Path, args: list[str], named: str,
                                                  fake_columns: Calls,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """Before: TypeError (ParameterError could not be pickled back) and BrokenProcessPool."""
    refused(["theory", "pde-map", *args, "--out", str(tmp_path / "o")], capsys, named)
    assert not (tmp_path / "o").exists() and fake_columns() == []


@pytest.mark.parametrize("error", [
    ParameterError("T", 0.5, "T > 1", "why"), StageFailed(16, 32, 1.5, "no convergence"),
    errors.FolderBusy("out", "12"), errors.CaseFailed(Path("c"), None, "died", "killed"),
    WriteFailed("f", "No space left on device (errno 28)"), errors.ExecutionFailed("gone"),
    CorruptData("a map that is not one"),
])
def test_every_error_pickles_as_itself(error: errors.PyanalysisError) -> None:
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is type(error) and str(again) == str(error)
    assert again.__dict__ == error.__dict__


def test_an_error_in_a_worker_reaches_the_driver_as_itself(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(maps, "column", failing)
    refused([*MAP, "--values", "4", "--gamma", "1.2", "--out", str(tmp_path)], capsys,
            "T = 0.5 is out of range", "raised in a worker")


# --- 10, 11: the output checked first; corrupt maps named --------------------------

def test_a_file_as_out_is_refused_before_computing(tmp_path: Path, fake_columns: Calls,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    """Before: a file as --out computed until killed."""
    (tmp_path / "f").write_text("")
    refused([*MAP, "--values", "4", "--gamma", "1.2", "--out", str(tmp_path / "f")], capsys,
            "out", "it is a file")
    (tmp_path / "d" / "map_H.json").mkdir(parents=True)
    refused([*MAP, "--values", "4", "--gamma", "1.2", "--out", str(tmp_path / "d")], capsys,
            "map_H.json is a folder")
    assert fake_columns() == []


def test_a_read_only_out_is_refused_before_computing(small_disk: Path, fake_columns: Calls,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    """Before: it computed, then failed and lost the work (root ignores chmod: a ro mount)."""
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    refused([*MAP, "--values", "4", "--gamma", "1.2", "--out", str(small_disk)], capsys,
            "out", "Read-only file system")
    assert fake_columns() == []


def test_a_full_disk_is_a_named_error_and_the_map_so_far_is_kept(
        small_disk: Path, full_disk: Callable[[], Path], fake_columns: Calls,
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main([*MAP, "--values", "4", "--gamma", "1.2", "--out", str(small_disk)]) == 0
    kept = (small_disk / "map_H.json").read_text()
    filler = full_disk()
    refused([*MAP, "--values", "8", "--gamma", "1.2", "--out", str(small_disk)], capsys,
            "could not write", "map_H.json", "No space left on device", status=1)
    assert (small_disk / "map_H.json").read_text() == kept
    assert not [p for p in small_disk.iterdir() if p.stat().st_size == 0
                and p.name != ".campaign.lock"]
    filler.unlink()
    assert main([*MAP, "--values", "8", "--gamma", "1.2", "--out", str(small_disk)]) == 0
    assert read_map(small_disk / "map_H.json").values == [4.0, 8.0]


@pytest.mark.parametrize(("content", "named"), [
    (b'{"axis": "H", "points": [', "JSONDecodeError"),
    (b"", "JSONDecodeError"),
    (b"\xff\xfe\x00binary", "UnicodeDecodeError"),
    (b"[1, 2]", "a JSON list"),
    (b'{"axis": "H"}', "KeyError"),
    (b'{"axis": "H", "values": [5], "gammas": [1.2], "modes": [1], "base": {}, "L": 10,'
     b' "sides": "slip", "fineness": 1, "points": []}', "no points"),
])
def test_a_corrupt_map_is_named_by_pde_levels(tmp_path: Path, content: bytes, named: str,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    """Before: JSONDecodeError, UnicodeDecodeError, AttributeError, KeyError, TypeError."""
    (tmp_path / "map_H.json").write_bytes(content)
    refused(["theory", "pde-levels", "--map", str(tmp_path / "map_H.json"), "--value", "5",
             "--out", str(tmp_path / "o")], capsys, "map_H.json", named)
    with pytest.raises(CorruptData):
        read_map(tmp_path / "map_H.json")


def test_pde_levels_checks_its_out_first(tmp_path: Path, fake_columns: Calls,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    """Before: FileExistsError and OSError tracebacks."""
    stability_map(tmp_path, "H", [4.0], [1.2], [1], workers=1)
    (tmp_path / "file").write_text("")
    for out in (tmp_path / "file", tmp_path / "file" / "below"):
        refused(["theory", "pde-levels", "--map", str(tmp_path / "map_H.json"), "--value", "4",
                 "--modes", "1", "--out", str(out)], capsys, "out")
    refused(["theory", "pde-levels", "--map", str(tmp_path), "--value", "4"], capsys,
            "map", "Is a directory")
    refused(["theory", "pde-levels", "--map", str(tmp_path / "map_H.json"), "--value", "nan",
             "--modes", "1", "--out", str(tmp_path)], capsys, "value = nan")


# --- 6: a killed driver takes its workers with it -----------------------------------

def _children(pid: int) -> list[int]:
    tasks = Path(f"/proc/{pid}/task")
    return [int(c) for t in tasks.iterdir()
            for c in (t / "children").read_text().split()] if tasks.exists() else []


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


@pytest.mark.heavy
@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_a_killed_map_driver_leaves_no_worker(tmp_path: Path, how: signal.Signals) -> None:
    """Before: kill -9 and SIGTERM left the workers running, then sleeping with 62 MB each;
    Ctrl-C gave a KeyboardInterrupt traceback."""
    driver = subprocess.Popen([sys.executable, "-m", "pyanalysis", "theory", "pde-map",
                               "--axis", "H", "--values", "5,6", "--gamma", "1.2",
                               "--workers", "2", "--out", str(tmp_path)],
                              cwd=PROJECT_DIR, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True)
    deadline = time.monotonic() + 30
    while len(workers := _children(driver.pid)) < 2:
        assert time.monotonic() < deadline and driver.poll() is None
        time.sleep(0.1)
    try:
        time.sleep(0.5)
        os.kill(driver.pid, how)
        _, err = driver.communicate(timeout=30)
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers):
            assert time.monotonic() < deadline, f"workers {workers} outlived their driver"
            time.sleep(0.1)
    finally:
        for pid in (driver.pid, *workers):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        driver.wait()
    if how != signal.SIGKILL:
        assert driver.returncode == 130
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert "workers stopped; 0 of 2 columns kept" in err
        assert json.loads((tmp_path / "map_H.json").read_text())["points"] == []


# --- 7, 14: bounded work, refused before the base state ------------------------------

@pytest.mark.parametrize(("args", "named"), [
    (["pde", "--gamma", "1.2", "--fineness", "1e3"], "max_grid"),
    (["pde", "--gamma", "1.2", "--fineness", "1e6"], "max_grid"),
    (["pde", "--gamma", "1.2", "--nz", "2000000000", "--steps", "8"], "max_grid"),
    (["pde", "--gamma", "1.2", "--R", "1e300"], "max_grid"),
    (["pde", "--gamma", "1.2", "--H", "1e300"], "max_grid"),
    (["pde", "--gamma", "1.2", "--modes", "nan"], "modes = nan"),
    (["pde", "--gamma", "1.2", "--modes", "1e309"], "modes = inf"),
    (["pde", "--gamma", "1.2", "--modes", "1,1"], "distinct"),
    (["pde", "--gamma", "1.2", "--modes", "1:100:1"], "at most 64 modes"),
    (["pde", "--gamma", "1.2", "--count", "200"], "count = 200"),
    (["pde", "--gamma", "1.2", "--nz", "4", "--steps", "8", "--count", "9"], "count <= 7"),
    (["pde", "--gamma", "1.2", "--L", "0"], "L = 0.0"),
    (["pde-onset", "--modes", "nan"], "modes = nan"),
    (["pde-onset", "--modes", "1e309"], "modes = inf"),
    (["pde-onset", "--L", "0"], "L = 0.0"),
    (["pde-onset", "--fineness", "1e3"], "max_grid"),
    (["pde-onset", "--tol", "1e-300"], "tolerance"),
    (["pde-onset", "--scan", "100000"], "scan"),
])
def test_pde_work_is_bounded_and_checked_before_the_base_state(
        args: list[str], named: str, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Before: 790576 cells x 785408 steps accepted, GiBs allocated, tracebacks
    (OverflowError, ValueError, ARPACK's ncv), and --L 0 refused after 13 s."""
    def no_state(*a: Any, **k: Any) -> None:
        raise AssertionError("a base state was computed before the refusal")

    monkeypatch.setattr("pyanalysis.pde.stability.settled_state", no_state)
    refused(["theory", *args], capsys, named)


def test_the_grid_limit_can_be_raised_on_purpose() -> None:
    from pyanalysis.pde.params import Grid

    bed = BedParameters(gamma=1.2, H=40.0)
    with pytest.raises(ParameterError, match="max_grid"):
        Grid.resolving(bed, 4.0)
    assert Grid.resolving(bed, 4.0, max_grid=10**9).nz > 3 * Grid.resolving(bed, 1.0).nz
