"""Run a campaign: make its cases, run them through the one runner, record each outcome.

A campaign folder holds one case folder per :class:`~pyanalysis.campaign.plan.CaseSpec`,
its manifest beside it and the results table
(:mod:`pyanalysis.campaign.results`).  :func:`run_campaign` runs the cases
``workers`` at a time through :func:`pyanalysis.foam.runner.run_case` and
hands each finished one to the caller's ``measure``.  Only one campaign runs
in a folder at a time (:mod:`pyanalysis.campaign.lock`).

Running a campaign again in the same folder resumes it: a case that the
table records as settled (done or failed) is skipped; a case whose run was
cut short continues from its last whole write; a case never started is made.
A case is made in a hidden folder and renamed when whole, so a failure while
making it leaves nothing that a rerun would take for the case.
"""

from __future__ import annotations

import contextlib
import json
import logging
import math
import os
import shutil
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from pyanalysis.analysis.seeding import seed_values
from pyanalysis.campaign.lock import campaign_lock
from pyanalysis.campaign.plan import MAX_CASES, MAX_CELLS, MAX_SAMPLES, MAX_WRITES, CaseSpec, check_size
from pyanalysis.campaign.results import (
    RESULTS,
    STATUSES,
    check_manifest,
    manifest_path,
    plain,
    read_results,
    write_manifest,
    write_results,
)
from pyanalysis.campaign.signals import interrupt_on_signals
from pyanalysis.errors import CaseFailed, Interrupted, ParameterError, WriteFailed, check_integer
from pyanalysis.foam.case import check_case_path, make_case, read_parameters
from pyanalysis.foam.environment import require_solver
from pyanalysis.foam.executors import Executor, LocalExecutor
from pyanalysis.foam.fields import write_internal_field
from pyanalysis.foam.parameters import CaseParameters
from pyanalysis.foam.runner import allrun_wall_time, reached_last_write, run_case
from pyanalysis.jsonout import output_folder

__all__ = ["Measure", "NOT_MEASURABLE", "CampaignSummary", "prepare_case", "run_campaign",
           "check_same_campaign", "cancel_campaign"]

logger = logging.getLogger(__name__)

#: ``measure(case folder, spec) -> dict`` of JSON-ready measures of a run.
Measure = Callable[[Path, CaseSpec], Mapping[str, Any]]
#: The failure of a case that ran but could not be measured.
NOT_MEASURABLE = "not measurable"
_MAKING = ".making-"
# The fields of a row that measuring sets
_OUTCOME = ("status", "measures", "failure", "reason", "log")


@dataclass
class CampaignSummary:
    """What a call of :func:`run_campaign` did.

    Attributes
    ----------
    done, failed, skipped : list of str
        Case names that finished, that failed, and that an earlier run had
        already settled (done or failed).
    interrupted : bool
        Whether the campaign was stopped (SIGINT or SIGTERM) before the end.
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
        state = "interrupted" if self.interrupted else "finished"
        return (f"{state}: {len(self.done)} done, {len(self.failed)} failed, "
                f"{len(self.skipped)} already settled, of {len(self.rows)} case(s) "
                f"in {self.wall_time:.0f} s")


def prepare_case(out: Path, spec: CaseSpec, params: CaseParameters,
                 command: Sequence[str]) -> Path:
    """Make the case of ``spec`` under ``out`` with its seed and manifest, or check an existing one.

    Raises
    ------
    ParameterError
        If the folder exists but its manifest records other parameters: the
        campaign folder belongs to a different campaign.
    """
    case = out / spec.name
    if case.exists():
        check_manifest(out, spec)
        return case
    making = out / f"{_MAKING}{spec.name}"
    if making.exists():
        shutil.rmtree(making)
    try:
        _make(making, spec, params, out, command)
    except OSError as exc:
        # A full disk: the half-made case goes, what was made before stays
        shutil.rmtree(making, ignore_errors=True)
        raise WriteFailed.from_os_error(making, exc) from None
    making.rename(case)
    # ParaView's empty marker file is named after the case folder
    (case / f"{making.name}.foam").rename(case / f"{case.name}.foam")
    return case


def _make(making: Path, spec: CaseSpec, params: CaseParameters, out: Path,
          command: Sequence[str]) -> None:
    """Make the case of ``spec`` in ``making``, seed it, and write its manifest."""
    make_case(making, **spec.params)
    if spec.seed is not None:
        values = seed_values(spec.seed, params.nx, params.nz, params.width, params.height,
                             params.rho0, params.ny if params.three_d else 1, params.x_faces)
        write_internal_field(making, spec.seed.field, values)
        logger.info("seeded %s: %s", spec.name, spec.seed)
    write_manifest(out, spec, params, command)


#: What a campaign's description says about its cases besides what it varies:
#: two campaigns in one folder must agree on these.
_IDENTITY = ("fixed", "seed")
#: The kinds of campaign besides a sweep (by the key of their description):
#: another kind's cases are measured and reported otherwise.
_KINDS = ("onset_search", "study", "extremes")


def check_same_campaign(out: Path, table: Mapping[str, Any],
                        description: Mapping[str, Any]) -> None:
    """Refuse a campaign in a folder whose table records another: other fixed settings or seed.

    A sweep may add values to a sweep of the same settings (its cases are
    other cases); a sweep at another mesh, or a sweep into an onset search's
    folder, would be merged into one table and reported as one campaign.

    Raises
    ------
    ParameterError
        Naming the first setting that differs.
    """
    old = table.get("campaign")
    if not isinstance(old, dict) or not table.get("cases"):
        return
    new = plain(dict(description))
    kinds = [next((k for k in _KINDS if d.get(k)), "sweep") for d in (new, old)]
    if kinds[0] != kinds[1]:
        raise ParameterError("out", str(out), "a new folder, or one of the same campaign",
                             f"{out / RESULTS} records a campaign of another kind ({kinds[1]}, "
                             f"not {kinds[0]}); use another --out")
    for key in _IDENTITY:
        mine, theirs = new.get(key), old.get(key)
        if mine == theirs:
            continue
        if isinstance(mine, dict) and isinstance(theirs, dict):
            entry = next(k for k in sorted(set(mine) | set(theirs))
                         if mine.get(k) != theirs.get(k))
            what = f"{key} {entry} = {mine.get(entry)!r}, the table's {theirs.get(entry)!r}"
        else:
            what = f"{key} = {mine!r}, the table's {theirs!r}"
        raise ParameterError("out", str(out), "a new folder, or one of the same campaign",
                             f"{out / RESULTS} records another campaign ({what}); "
                             "use another --out")


def _changed_by_hand(out: Path, spec: CaseSpec) -> str | None:
    """Why a made case's caseParameters are not its manifest's (an entry edited in range), or None.

    An edit out of range is left to the runner, which refuses it naming the entry.
    """
    case = out / spec.name
    if not (case / "caseParameters").is_file():
        return None
    try:
        now = plain(read_parameters(case).entries())
        made = json.loads(manifest_path(out, spec.name).read_text())["parameters"]
    except (ParameterError, OSError, ValueError, KeyError, TypeError):
        return None  # the runner and check_manifest name what is wrong then
    for name, planned in made.items():
        value = now.get(name)
        same = (math.isclose(value, planned, rel_tol=1e-9, abs_tol=1e-300)
                if isinstance(value, (int, float)) and isinstance(planned, (int, float))
                and not isinstance(value, bool) else value == planned)
        if not same:
            return (f"{case / 'caseParameters'} sets {name} = {value!r} where its manifest "
                    f"has {planned!r}: changed by hand since it was made; remove the case "
                    "to run it again")
    return None


#: Free bytes below which a folder's disk counts as full: a run that failed
#: there failed for want of space (a write of the smallest case takes more).
_FULL = 1 << 20


def _disk_full(folder: Path) -> bool:
    """Whether the disk of ``folder`` has less than :data:`_FULL` bytes left for this user."""
    try:
        stat = os.statvfs(folder)
    except OSError:
        return False
    return stat.f_bavail * stat.f_frsize < _FULL


def _measured(case: Path, spec: CaseSpec, measure: Measure) -> dict[str, Any]:
    """The row's fields from measuring a finished run: done, or not measurable."""
    try:
        return {"status": "done", "measures": measure(case, spec)}
    except Exception as exc:  # whatever the files hold, the case's failure, not the campaign's
        logger.debug("measuring %s failed", spec.name, exc_info=True)
        return {"status": "failed", "failure": NOT_MEASURABLE, "reason": f"{NOT_MEASURABLE}: {exc}"}




def run_campaign(specs: Iterable[CaseSpec], out: str | Path, measure: Measure, *,
                 workers: int | None = None, processes: int = 1,
                 executor: Executor | None = None,
                 timeout: float | None = None, cpu_limit: float | None = None,
                 progress: bool = True, command: Sequence[str] | None = None,
                 description: Mapping[str, Any] | None = None, remeasure: bool = False,
                 measure_failed: Measure | None = None, max_cases: int = MAX_CASES,
                 max_cells: int = MAX_CELLS, max_writes: int = MAX_WRITES,
                 max_samples: int = MAX_SAMPLES) -> CampaignSummary:
    """Run the cases of a campaign, ``workers`` at a time, and record each outcome.

    Parameters
    ----------
    specs : iterable of CaseSpec
        The plan (e.g. :func:`pyanalysis.campaign.plan.plan_cases`).
    out : path
        The campaign folder (made if missing).
    measure : callable
        ``measure(case, spec) -> dict`` of JSON-ready measures of a finished case.
    workers : int, optional
        Cases run at once; by default one, or all of them for an executor
        with a queue of its own (Slurm: the queue decides what runs).
    processes : int
        MPI ranks per case.
    executor : Executor, optional
        Where the cases run; this machine by default.
    timeout : float, optional
        Seconds after which a case is stopped and recorded as failed.
    cpu_limit : float, optional
        CPU seconds after which a local case is stopped and recorded as
        failed (:func:`pyanalysis.foam.runner.run_case`).
    progress : bool
        Show the tqdm bar (cases done, running, queued in a batch queue, failed,
        and time left).
    command : sequence of str, optional
        The command line for the manifests; ``sys.argv`` by default.
    description : mapping, optional
        Stored in the table as ``campaign`` (what was asked for).
    remeasure : bool
        Measure the cases recorded as done (or not measurable) again from
        their files, without running them; a case whose last write is gone
        runs again from its last whole write instead.
    measure_failed : callable, optional
        Measures of a failed run's partial output, kept in its row.
    max_cases, max_cells, max_writes, max_samples : int
        Limits of the plan and of each case's output
        (:func:`pyanalysis.campaign.plan.check_size`).

    Returns
    -------
    CampaignSummary

    Raises
    ------
    ParameterError
        Before anything is written: for a case out of range, a plan over the
        limits, cases that the executor cannot run (more MPI ranks or
        workers than the cores here, options that sbatch refuses), or an output folder
        that cannot be used.
    FolderBusy
        If another campaign holds the output folder.
    FoamNotBuilt
        After those checks, if the solver is not built.

    Notes
    -----
    A case whose run fails (the solver's fatal error, e.g. ``rho <= 0``) or
    whose measuring raises is recorded with status ``failed`` and its reason;
    the other cases go on.  SIGINT and SIGTERM stop the running cases'
    processes, write the table and return with ``interrupted`` set.
    """
    processes = check_integer("processes", processes, 1)
    executor = executor or LocalExecutor()
    executor.check(processes)
    specs = list(specs)
    if workers is None:
        workers = max(1, len(specs)) if executor.queued else 1
    workers = check_integer("workers", workers, 1)
    executor.check_workers(workers)
    params = dict(zip((s.name for s in specs), check_size(specs, max_cases, max_cells,
                                                                  max_writes, max_samples)))
    out = output_folder(check_case_path(out, "out"), "out").resolve()
    # After every check of the input: a bad request is named as such, built or not.
    require_solver()
    with campaign_lock(out):
        return _Campaign(specs, params, out, measure, workers, processes, executor,
                         (timeout, cpu_limit), list(command if command is not None else sys.argv),
                         measure_failed).run(description, remeasure, progress)


class _Campaign:
    """One call of :func:`run_campaign`: its table, its cases in flight, its summary."""

    def __init__(self, specs: list[CaseSpec], params: dict[str, CaseParameters], out: Path,
                 measure: Measure, workers: int, processes: int, executor: Executor,
                 limits: tuple[float | None, float | None], command: list[str],
                 measure_failed: Measure | None) -> None:
        self.specs, self.params, self.out = specs, params, out
        self.measure, self.measure_failed = measure, measure_failed
        self.workers, self.processes, self.executor = workers, processes, executor
        (self.timeout, self.cpu_limit), self.command = limits, command
        self.table = read_results(out, keep_copy=True)
        self.summary = CampaignSummary()
        self.stop = threading.Event()
        self.reached: dict[str, float] = {}

    def _settle(self, description: Mapping[str, Any] | None,
                remeasure: bool) -> list[tuple[CaseSpec, Path]]:
        """Skip or remeasure the settled cases; make the others; return those to run."""
        if description is not None:
            check_same_campaign(self.out, self.table, description)
            self.table["campaign"] = dict(description) | {"command": self.command}
        todo = []
        for spec in self.specs:
            case = self.out / spec.name
            row = self.table["cases"].get(spec.name)
            if row:
                check_manifest(self.out, spec)
            settled = bool(row) and row.get("status") in STATUSES
            again = remeasure and settled and (row["status"] == "done"
                                               or row.get("failure") == NOT_MEASURABLE)
            changed = (not settled or again) and _changed_by_hand(self.out, spec)
            if changed:
                # Its files are another case's now: neither measured nor run as this one
                self.table["cases"][spec.name] = {
                    "point": spec.point, "case": str(case), "status": "failed",
                    "failure": "parameters", "reason": changed}
                self.summary.failed.append(spec.name)
            elif again and reached_last_write(case):
                kept = {k: v for k, v in row.items() if k not in _OUTCOME}
                self.table["cases"][spec.name] = row = kept | _measured(case, spec, self.measure)
                (self.summary.skipped if row["status"] == "done" else self.summary.failed
                 ).append(spec.name)
            elif settled and not again:
                self.summary.skipped.append(spec.name)
            else:
                todo.append((spec, prepare_case(self.out, spec, self.params[spec.name],
                                                self.command)))
        write_results(self.out, self.table)
        return todo

    def _job(self, spec: CaseSpec, case: Path) -> dict[str, Any]:
        def report(t: float) -> None:
            self.reached[spec.name] = t

        row: dict[str, Any] = {"point": spec.point, "case": str(case)}
        try:
            run_case(case, self.processes, resume=True, timeout=self.timeout,
                     cpu_limit=self.cpu_limit, executor=self.executor, progress=report, stop=self.stop)
        except CaseFailed as exc:
            if _disk_full(case):
                # Not the case's failure: unrecorded, it continues on a rerun with space
                raise WriteFailed(str(case), f"No space left on device ({exc.reason})") from None
            row |= {"status": "failed", "failure": exc.kind, "reason": exc.reason,
                    "log": str(exc.log) if exc.log else None}
        except ParameterError as exc:
            # A case changed by hand since it was made
            row |= {"status": "failed", "failure": "parameters", "reason": str(exc)}
            if self.measure_failed is not None:
                row |= {"measures": _measured(case, spec, self.measure_failed).get("measures")}
        else:
            row |= _measured(case, spec, self.measure)
        finally:
            self.reached.pop(spec.name, None)
        return row | {"allrun_wall_time_s": allrun_wall_time(case)}

    def _in_flight(self) -> str:
        """The cases started and not ended, for the bar: running, or still queued."""
        reached = list(self.reached.values())
        if not self.executor.queued:
            return f"{len(reached)} running"
        # A queued job has no solver time yet
        running = sum(t > 0 for t in reached)
        return f"{running} running, {len(reached) - running} queued"

    def run(self, description: Mapping[str, Any] | None, remeasure: bool,
            progress: bool) -> CampaignSummary:
        started = time.perf_counter()
        todo = self._settle(description, remeasure)
        ends = {spec.name: self.params[spec.name].end_time for spec, _ in todo}
        total = sum(ends.values())
        finished_time = 0.0

        signals = contextlib.ExitStack()  # SIGINT, SIGTERM: Interrupted, until the end
        signals.enter_context(interrupt_on_signals())
        pool = ThreadPoolExecutor(max_workers=self.workers)
        bar = tqdm(total=round(total, 3), unit="t", disable=not progress, dynamic_ncols=True,
                   bar_format="{desc} {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")
        summary = self.summary
        try:
            futures: dict[Future[dict[str, Any]], str] = {
                pool.submit(self._job, spec, case): spec.name for spec, case in todo}
            pending = set(futures)
            while pending:
                finished, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                for f in finished:
                    name = futures[f]
                    row = f.result()
                    self.table["cases"][name] = row
                    (summary.done if row["status"] == "done" else summary.failed).append(name)
                    if row["status"] == "failed":
                        logger.warning("case %s failed: %s", name, row.get("reason"))
                    finished_time += ends[name]
                    write_results(self.out, self.table)
                bar.set_description_str(f"{len(summary.done)} done, {self._in_flight()}, "
                                        f"{len(summary.failed)} failed of {len(todo)}")
                bar.n = round(min(total, finished_time + sum(self.reached.values())), 3)
                bar.refresh()
        except (Interrupted, KeyboardInterrupt):
            summary.interrupted = True
            logger.warning("interrupted: running cases stopped; run again to resume")
        finally:
            # Stops what still runs: after an interruption, or an error here.
            self.stop.set()
            pool.shutdown(wait=True, cancel_futures=True)
            bar.close()
            signals.close()
            write_results(self.out, self.table)
        summary.wall_time = time.perf_counter() - started
        summary.rows = {s.name: self.table["cases"].get(s.name) for s in self.specs}
        logger.info(summary.line)
        return summary


def cancel_campaign(out: str | Path, executor: Executor | None = None) -> list[str]:
    """Stop what a killed driver of the campaign in ``out`` left going: its jobs, or its processes.

    Only the cases of this folder are touched (those with a manifest), and
    only while no driver runs in it (:mod:`pyanalysis.campaign.lock`); a
    later run of the campaign continues them from their last whole write.

    Returns
    -------
    list of str
        The cases whose runs were stopped.

    Raises
    ------
    ParameterError
        If ``out`` is not a folder, or a driver is running in it (stopping
        that driver, with Ctrl-C or SIGTERM, stops its runs).
    """
    out = Path(out).resolve()
    if not out.is_dir():
        raise ParameterError("out", str(out), "an existing campaign folder")
    executor = executor or LocalExecutor()
    with campaign_lock(out):
        cases = sorted(p for p in out.iterdir()
                       if p.is_dir() and manifest_path(out, p.name).is_file())
        # At once: each stop waits for its job's end in the queue.
        with ThreadPoolExecutor(max_workers=max(1, min(64, len(cases)))) as pool:
            stopped = list(pool.map(executor.stop_leftover, cases))
        return [case.name for case, was in zip(cases, stopped) if was]
