"""Parameter sweeps: make one case per point, run them concurrently, keep a table.

A sweep folder holds one case folder per point of the sweep, a manifest
``<case>.json`` beside each (every parameter, the seed, the solver build, the
project's revision, the command line), and the results table
``results.json`` (with ``results.csv`` for spreadsheets), rewritten
atomically after every case (:mod:`pyanalysis.jsonout`).  Each case runs through its own ``Allrun`` in a
subprocess of its own session, so that a killed sweep can stop exactly the
processes it started.

Running a sweep again in the same folder resumes it: a case that the table
records as done or failed is skipped; a case whose run was cut short
continues from its last written time (its unfinished logs are set aside, so
that ``Allrun`` repeats those steps, and the solver starts from the latest
time as the template's controlDict asks); a case never started is made.
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import json
import logging
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pyanalysis import jsonout
from pyanalysis.errors import ParameterError, check_integer, check_positive
from pyanalysis.foam import (
    CaseFailed,
    allrun_command,
    check_parameters,
    make_case,
    read_parameters,
    run_failure,
)
from pyanalysis.foam.environment import PROJECT_DIR, SOLVER, environ_with_foam, require_solver
from pyanalysis.seeding import Seed, seed_case

__all__ = [
    "RESULTS",
    "ONSET_FILE",
    "CaseSpec",
    "SweepSummary",
    "parse_value",
    "parse_values",
    "parse_mesh",
    "plan_cases",
    "case_name",
    "solver_build",
    "project_revision",
    "prepare_case",
    "read_results",
    "run_sweep",
    "run_onset_search",
]

logger = logging.getLogger(__name__)

#: The results table of a sweep folder.
RESULTS = "results.json"
#: The result of an onset search, in its folder.
ONSET_FILE = "onset.json"
_PID_FILE = ".sweep.pid"
_LOG_PREFIX = "log."
_INTERRUPTED = ".interrupted-"


def parse_value(text: str) -> int | float | bool | str:
    """A caseParameters value from its text: int, float, switch, or word."""
    word = text.strip()
    if word in ("true", "false", "yes", "no", "on", "off"):
        return word in ("true", "yes", "on")
    for kind in (int, float):
        try:
            return kind(word)
        except ValueError:
            pass
    return word


def parse_values(name: str, text: str) -> list[int | float | bool | str]:
    """Values of a swept parameter: ``start:stop:step`` (stop included) or ``a,b,c``.

    Raises
    ------
    ParameterError
        For a range whose step is not positive or whose ends are not numbers.
    """
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ParameterError(name, text, "start:stop:step or a comma-separated list")
        try:
            start, stop, step = (float(p) for p in parts)
        except ValueError:
            raise ParameterError(name, text, "numbers in start:stop:step") from None
        step = check_positive(f"{name} step", step)
        if stop < start:
            raise ParameterError(name, text, "start <= stop in start:stop:step")
        count = int(math.floor((stop - start) / step + 1e-9)) + 1
        # Rounded to the step's digits, so that 0.8 + 7 * 0.05 is 1.15, not 1.1500000000000001.
        digits = max(0, -math.floor(math.log10(step)) + 3)
        return [round(start + i * step, digits) for i in range(count)]
    return [parse_value(v) for v in text.split(",") if v.strip()]


def parse_mesh(text: str) -> tuple[int, int]:
    """``NXxNZ`` (e.g. ``64x64``) as ``(nx, nz)``."""
    try:
        nx, nz = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ParameterError("mesh", text, "NXxNZ with integers, e.g. 64x64") from None
    return check_integer("nx", nx, 1), check_integer("nz", nz, 1)


def _format(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)


def case_name(point: Mapping[str, Any]) -> str:
    """The folder name of a sweep point, e.g. ``Gamma1.15_sideWallsnoSlip``."""
    return "_".join(f"{k}{_format(v)}" for k, v in point.items()) or "case"


@dataclass(frozen=True)
class CaseSpec:
    """One case of a sweep.

    Attributes
    ----------
    name : str
        Its folder name under the sweep folder.
    point : dict
        The swept parameters' values at this case.
    params : dict
        Every caseParameters entry that differs from the template (swept and fixed).
    seed : Seed or None
        The initial perturbation, if any.
    """

    name: str
    point: dict[str, Any]
    params: dict[str, Any]
    seed: Seed | None = None


def plan_cases(varied: Mapping[str, Sequence[Any]], fixed: Mapping[str, Any] | None = None,
               seed: Seed | None = None) -> list[CaseSpec]:
    """Every combination of the varied parameters, each with the fixed ones.

    Parameters
    ----------
    varied : mapping
        caseParameters name to its values; the first varies slowest.
    fixed : mapping, optional
        Entries set in every case.
    seed : Seed, optional
        The perturbation of every case.

    Returns
    -------
    list of CaseSpec

    Raises
    ------
    ParameterError
        Before anything is written, if any case's parameters are out of
        range (checked against the template's values for the rest).
    """
    from pyanalysis.foam.environment import TEMPLATE_DIR

    fixed = dict(fixed or {})
    both = set(varied) & set(fixed)
    if both:
        name = sorted(both)[0]
        raise ParameterError(name, fixed[name], "either swept or set, not both")
    template = read_parameters(TEMPLATE_DIR)
    specs = []
    names = list(varied)
    for values in itertools.product(*(varied[n] for n in names)):
        point = dict(zip(names, values))
        params = fixed | point
        check_parameters(template | params)
        specs.append(CaseSpec(case_name(point), point, params, seed))
    if len({s.name for s in specs}) != len(specs):
        raise ParameterError("values", list(varied.values()), "distinct values of each parameter")
    return specs


def solver_build() -> dict[str, str]:
    """The solver executable's path and SHA-1, which identify the build."""
    from pyanalysis.foam.environment import foam_environment

    path = shutil.which(SOLVER, path=foam_environment()["PATH"])
    if path is None:
        return {"path": "", "sha1": ""}
    return {"path": path, "sha1": hashlib.sha1(Path(path).read_bytes()).hexdigest()}


def project_revision() -> str:
    """The project's git commit, with ``+dirty`` when tracked files have changed."""
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=PROJECT_DIR, capture_output=True,
                              text=True).stdout.strip()

    commit = git("rev-parse", "HEAD") or "unknown"
    return commit + ("+dirty" if git("status", "--porcelain", "--untracked-files=no") else "")


def _plain(obj: Any) -> Any:
    """``obj`` as the JSON values it is written as (NaN as None, arrays as lists)."""
    return json.loads(jsonout.dumps(obj))


def _replace_text(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _check_manifest(out: Path, spec: CaseSpec) -> None:
    """Refuse a case folder that an earlier sweep made with other parameters."""
    path = out / f"{spec.name}.json"
    old = json.loads(path.read_text()) if path.is_file() else {}
    seed = spec.seed.as_dict() if spec.seed else None
    if old.get("set") != _plain(spec.params) or old.get("seed") != _plain(seed):
        raise ParameterError("out", str(out), "a new folder, or the same sweep's",
                             f"{out / spec.name} was made with other parameters or seed")


def prepare_case(out: Path, spec: CaseSpec, command: Sequence[str]) -> Path:
    """Make the case of ``spec`` under ``out`` with its manifest, or check an existing one.

    Raises
    ------
    ParameterError
        If the folder exists but its manifest records other parameters: the
        sweep folder belongs to a different sweep.
    """
    case = out / spec.name
    manifest_path = out / f"{spec.name}.json"
    seed = spec.seed.as_dict() if spec.seed else None
    if case.exists():
        _check_manifest(out, spec)
        return case
    make_case(case, **spec.params)
    params = read_parameters(case)
    if spec.seed is not None:
        seed_case(case, spec.seed, params)
    manifest = {
        "case": spec.name,
        "point": spec.point,
        "set": spec.params,
        "parameters": {k: (bool(v) if type(v).__name__ == "BoolProxy" else v)
                       for k, v in params.items()},
        "seed": seed,
        "solver": solver_build(),
        "revision": project_revision(),
        "command": list(command),
        "made": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    jsonout.write(manifest_path, manifest)
    return case


def read_results(out: Path) -> dict[str, Any]:
    """The results table of a sweep folder (empty if none yet)."""
    path = Path(out) / RESULTS
    if not path.is_file():
        return {"cases": {}}
    return json.loads(path.read_text())


def _write_results(out: Path, table: dict[str, Any]) -> None:
    """The table as JSON, and its scalar columns as CSV; both replaced atomically."""
    jsonout.write(out / RESULTS, table)
    rows = []
    for name, row in table["cases"].items():
        flat = {"case": name, "status": row.get("status"), "reason": row.get("reason", "")}
        flat |= dict(row.get("point", {}))
        flat |= {k: v for k, v in row.get("measures", {}).items()
                 if isinstance(v, (int, float, str, bool)) or v is None}
        rows.append(flat)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(dict.fromkeys(k for r in rows for k in r)))
    writer.writeheader()
    writer.writerows(_plain(rows))
    _replace_text(out / "results.csv", buffer.getvalue())


def _alive_group(pid: int, case: Path) -> bool:
    """Whether ``pid`` is still the Allrun that this sweep started in ``case``."""
    try:
        return Path(f"/proc/{pid}/cwd").resolve() == case.resolve()
    except OSError:
        return False


def _stop_group(pid: int, timeout: float = 10.0) -> None:
    """Stop the process group that a case's Allrun leads (its own session)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(pid, sig)
        except ProcessLookupError:
            return
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                os.killpg(pid, 0)
            except ProcessLookupError:
                return
            time.sleep(0.1)


def _set_aside_unfinished_logs(case: Path) -> None:
    """Rename the logs of steps cut short, so that Allrun runs those steps again."""
    for log in case.glob(_LOG_PREFIX + "*"):
        if _INTERRUPTED in log.name:
            continue
        with log.open("rb") as f:
            f.seek(max(0, log.stat().st_size - 200))
            finished = b"\nEnd" in f.read()
        if not finished:
            n = 1 + len(list(case.glob(log.name + _INTERRUPTED + "*")))
            log.rename(log.with_name(f"{log.name}{_INTERRUPTED}{n}"))
            logger.info("%s: %s was cut short; the case continues", case.name, log.name)


_TRAILER = b"// ****"


def _complete(time_dir: Path, previous: Path | None) -> bool:
    """Whether a written time folder is whole: every file of the previous write, each
    ending with OpenFOAM's closing line (a kill during the write leaves one short)."""
    files = [f for f in time_dir.rglob("*") if f.is_file()]
    if previous is not None:
        names = {f.relative_to(time_dir) for f in files}
        if any(f.relative_to(previous) not in names for f in previous.rglob("*") if f.is_file()):
            return False
    for f in files:
        with f.open("rb") as handle:
            handle.seek(max(0, f.stat().st_size - 200))
            if _TRAILER not in handle.read():
                return False
    return bool(files)


def _drop_incomplete_write(case: Path) -> None:
    """Remove the latest time folder (serial, and of each processor) if it is not whole."""
    from pyanalysis.foam import list_times

    for folder in [case, *sorted(case.glob("processor*"))]:
        times = [t for t in list_times(folder) if float(t) > 0]
        if not times:
            continue
        latest = folder / times[-1]
        previous = folder / times[-2] if len(times) > 1 else None
        if not _complete(latest, previous):
            logger.warning("%s: removing the half-written time %s", case.name, latest.name)
            shutil.rmtree(latest)


def _resume(case: Path) -> None:
    pid_file = case / _PID_FILE
    if pid_file.is_file():
        pid = int(pid_file.read_text().split()[0])
        if _alive_group(pid, case):
            logger.warning("%s: stopping the run left over from a killed sweep (pid %d)",
                           case.name, pid)
            _stop_group(pid)
        pid_file.unlink()
    if (case / "log.vibratedBedFoam").is_file():
        with (case / "log.vibratedBedFoam").open("rb") as f:
            f.seek(max(0, (case / "log.vibratedBedFoam").stat().st_size - 200))
            finished = b"\nEnd" in f.read()
        if not finished:
            _drop_incomplete_write(case)
    _set_aside_unfinished_logs(case)


def _end_time(case: Path) -> float:
    params = read_parameters(case)
    return float(params["periods"]) * 2 * math.pi / float(params["omega"])


@dataclass
class SweepSummary:
    """What a call of :func:`run_sweep` did.

    Attributes
    ----------
    done, failed, skipped : list of str
        Case names that finished, that failed, and that an earlier run had
        already settled (done or failed).
    interrupted : bool
        Whether the sweep was stopped (SIGINT or SIGTERM) before the end.
    wall_time : float
        Seconds.
    rows : dict
        The table's rows of the cases asked for, by name.
    """

    done: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    interrupted: bool = False
    wall_time: float = 0.0
    rows: dict[str, Any] = field(default_factory=dict)

    @property
    def line(self) -> str:
        """The summary line."""
        total = len(self.done) + len(self.failed) + len(self.skipped)
        state = "interrupted" if self.interrupted else "finished"
        return (f"sweep {state}: {len(self.done)} done, {len(self.failed)} failed, "
                f"{len(self.skipped)} already settled, of {total} case(s) "
                f"in {self.wall_time:.0f} s")


class _Interrupted(Exception):
    pass


class _Runner:
    """The cases in flight: their processes, progress and outcomes."""

    def __init__(self, processes: int) -> None:
        self.processes = processes
        self.lock = threading.Lock()
        self.running: dict[str, tuple[subprocess.Popen[str], Path]] = {}
        self.stopping = threading.Event()

    def run(self, case: Path) -> CaseFailed | None:
        env = environ_with_foam()
        with self.lock:
            if self.stopping.is_set():
                raise _Interrupted
            proc = subprocess.Popen(allrun_command(self.processes), cwd=case, env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                    text=True, start_new_session=True)
            self.running[case.name] = (proc, case)
        (case / _PID_FILE).write_text(f"{proc.pid}\n")
        _, stderr = proc.communicate()
        with self.lock:
            self.running.pop(case.name, None)
        if self.stopping.is_set():
            raise _Interrupted
        (case / _PID_FILE).unlink(missing_ok=True)
        return run_failure(case, case, proc.returncode, stderr)

    def stop_all(self) -> None:
        self.stopping.set()
        with self.lock:
            procs = list(self.running.values())
        for proc, _ in procs:
            _stop_group(proc.pid)

    def progress(self) -> float:
        """Solver time reached by the running cases, summed."""
        from pyanalysis.scenes import SOLVER_LOG, latest_solver_time

        with self.lock:
            cases = [case for _, case in self.running.values()]
        return sum(latest_solver_time(case / SOLVER_LOG) for case in cases)


def run_sweep(specs: Iterable[CaseSpec], out: str | Path, workers: int = 1, processes: int = 1,
              progress: bool = True, command: Sequence[str] | None = None,
              measure: Callable[[Path, CaseSpec], dict[str, Any]] | None = None,
              description: Mapping[str, Any] | None = None,
              remeasure: bool = False) -> SweepSummary:
    """Run the cases of a sweep, ``workers`` at a time, and record each outcome.

    Parameters
    ----------
    specs : iterable of CaseSpec
        From :func:`plan_cases`.
    out : path
        The sweep folder (made if missing).
    workers : int
        Cases run at once.
    processes : int
        MPI ranks per case.
    progress : bool
        Show the tqdm bar (cases done, running, failed, and time left).
    command : sequence of str, optional
        The command line for the manifests; ``sys.argv`` by default.
    measure : callable, optional
        ``measure(run_dir, spec) -> dict`` of JSON-ready measures for a finished
        case; :func:`pyanalysis.sweep_measure.measure_case` by default.
    description : mapping, optional
        Stored in the table as ``sweep`` (what was asked for).
    remeasure : bool
        Measure the cases recorded as done again, from their files, without
        running them (after a change of the measures).

    Returns
    -------
    SweepSummary

    Notes
    -----
    A case whose run fails (the solver's fatal error, e.g. ``rho <= 0``) or
    whose measuring raises is recorded with status ``failed`` and its reason;
    the other cases go on.  SIGINT and SIGTERM stop the running cases'
    process groups, write the table and return with ``interrupted`` set.
    """
    from tqdm import tqdm

    require_solver()
    workers = check_integer("workers", workers, 1)
    processes = check_integer("processes", processes, 1)
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    command = list(command if command is not None else sys.argv)
    if measure is None:
        from pyanalysis.sweep_measure import measure_case as measure
    specs = list(specs)
    table = read_results(out)
    if description is not None:
        table["sweep"] = dict(description) | {"command": command}
    summary = SweepSummary()
    todo: list[tuple[CaseSpec, Path]] = []
    for spec in specs:
        row = table["cases"].get(spec.name)
        if row:
            _check_manifest(out, spec)
        if row and row.get("status") == "done" and remeasure:
            row["measures"] = measure(out / spec.name, spec)
        if row and row.get("status") in ("done", "failed"):
            summary.skipped.append(spec.name)
            continue
        existed = (out / spec.name).exists()
        case = prepare_case(out, spec, command)
        if existed:
            _resume(case)
        todo.append((spec, case))
    _write_results(out, table)

    ends = {spec.name: _end_time(case) for spec, case in todo}
    total = sum(ends.values())
    finished_time = 0.0
    runner = _Runner(processes)
    started = time.perf_counter()

    def job(spec: CaseSpec, case: Path) -> dict[str, Any]:
        t0 = time.perf_counter()
        failure = runner.run(case)
        row: dict[str, Any] = {"point": spec.point, "case": str(case)}
        if failure is None:
            try:
                row["measures"] = measure(case, spec)
                row["status"] = "done"
            except Exception as exc:  # a measure that fails is that case's failure
                logger.exception("measuring %s failed", spec.name)
                row |= {"status": "failed", "reason": f"measuring failed: {exc}"}
        else:
            row |= {"status": "failed", "reason": failure.reason,
                    "log": str(failure.log) if failure.log else None}
        row["sweep_wall_time_s"] = time.perf_counter() - t0
        return row

    def on_signal(signum: int, frame: Any) -> None:
        raise _Interrupted

    in_main = threading.current_thread() is threading.main_thread()
    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)} \
        if in_main else {}
    pool = ThreadPoolExecutor(max_workers=workers)
    futures: dict[Future[dict[str, Any]], str] = {}
    bar = tqdm(total=round(total, 3), unit="t", disable=not progress, dynamic_ncols=True,
               bar_format="{desc} {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")

    def describe() -> None:
        running = len(runner.running)
        bar.set_description_str(f"{len(summary.done)} done, {running} running, "
                                f"{len(summary.failed)} failed of {len(todo)}")
        bar.n = round(min(total, finished_time + runner.progress()), 3)
        bar.refresh()

    try:
        futures = {pool.submit(job, spec, case): spec.name for spec, case in todo}
        pending = set(futures)
        while pending:
            finished = {f for f in pending if f.done()}
            for f in finished:
                name = futures[f]
                try:
                    row = f.result()
                except _Interrupted:
                    raise
                table["cases"][name] = row
                (summary.done if row["status"] == "done" else summary.failed).append(name)
                if row["status"] == "failed":
                    logger.warning("case %s failed: %s", name, row.get("reason"))
                finished_time += ends[name]
                _write_results(out, table)
            pending -= finished
            describe()
            time.sleep(0.5)
    except (_Interrupted, KeyboardInterrupt):
        summary.interrupted = True
        runner.stop_all()
        for f in futures:
            f.cancel()
        logger.warning("sweep interrupted: running cases stopped; run again to resume")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        bar.close()
        for s, handler in previous.items():
            signal.signal(s, handler)
        _write_results(out, table)
    summary.wall_time = time.perf_counter() - started
    summary.rows = {s.name: table["cases"].get(s.name) for s in specs}
    logger.info(summary.line)
    return summary


def run_onset_search(fixed: Mapping[str, Any], seed: Seed, low: float, high: float,
                     tolerance: float, out: str | Path, workers: int = 1, processes: int = 1,
                     initial: int = 3, progress: bool = False,
                     remeasure: bool = False) -> dict[str, Any]:
    """The simulated onset: :class:`pyanalysis.onset_search.OnsetSearch` driving sweeps.

    Each round's drive values run as a sweep in ``out`` (so the search
    resumes like a sweep); the growth exponent of each case is what the
    search is told.  Writes and returns the content of ``out/onset.json``:
    the estimate, every sample, the runs and cell-steps it cost, and the
    character of the bifurcation fitted to the A of the cases run
    (:func:`pyanalysis.onset_search.bifurcation_fit`, given four or more).
    ``remeasure`` measures cases run before again (see :func:`run_sweep`).
    """
    from pyanalysis.onset_search import OnsetSearch, bifurcation_fit

    out = Path(out)
    fixed = dict(fixed)
    search = OnsetSearch(low, high, tolerance, workers=workers, initial=initial)
    rows: dict[str, Any] = {}
    interrupted = False
    while not search.done:
        gammas = search.propose()
        specs = plan_cases({"Gamma": gammas}, fixed, seed)
        summary = run_sweep(specs, out, workers=workers, processes=processes, progress=progress,
                            description={"onset_search": True, "fixed": fixed,
                                         "seed": seed.as_dict()}, remeasure=remeasure)
        rows |= summary.rows
        if summary.interrupted:
            interrupted = True
            break
        for g, spec in zip(gammas, specs):
            exponent = ((summary.rows[spec.name] or {}).get("measures") or {}).get("growth_exponent")
            search.record(g, math.nan if exponent is None else float(exponent))
    estimate = search.result() if search.done else None
    done = [r["measures"] for r in rows.values() if r and r.get("status") == "done"]
    amplitudes = sorted((m["Gamma"], m["A"]) for m in done)
    character = None
    if len(amplitudes) >= 4 and estimate is not None and estimate.found:
        character = bifurcation_fit([a for a, _ in amplitudes], [b for _, b in amplitudes],
                                    gamma_c=estimate.gamma_c).description
    result = {
        "sideWalls": fixed.get("sideWalls"), "range": [low, high], "tolerance": tolerance,
        "fixed": fixed, "seed": seed.as_dict(), "interrupted": interrupted,
        "found": bool(estimate and estimate.found),
        "gamma_c": estimate.gamma_c if estimate else None,
        "bracket": list(estimate.bracket) if estimate else None,
        "message": estimate.message if estimate else "interrupted: run again to resume",
        "samples": [[g, e, next((m["growth_stderr"] for m in done if m["Gamma"] == g), None)]
                    for g, e in (estimate.samples if estimate else ())],
        "evaluations": len(rows),
        "cell_steps": sum(m["cell_steps"] for m in done),
        "amplitudes": amplitudes,
        "character": character,
    }
    jsonout.write(out / ONSET_FILE, result)
    return result
