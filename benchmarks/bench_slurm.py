"""Overhead of running a campaign's cases through Slurm instead of as local processes.

The same campaign runs twice on this machine, side by side in one script:
as local processes one at a time (``workers=1``), and through a one-node
Slurm cluster of this machine (tests/foam/slurm_node.py) as one job per
case, all queued at once, each asking for the whole node (``--exclusive``),
so that one case runs at a time there too.

A campaign's overhead is its wall time less the wall time of its cases'
Allruns (each case's own run, as the runner records it): making and
measuring cases, and for Slurm submission, scheduling, the job's start and
the driver's polling.  That difference per case does not depend on how fast
the solver runs, so it is the number to trust on a loaded machine, and so
is the ratio at equal runs: the local campaign's Allruns with each
executor's overhead added, Slurm's over local's.  The ratio of the measured
wall times is given beside it, and the mean gap
between one job's end and the next one's start, which is Slurm's own
scheduling (its default ``batch_sched_delay`` of 3 s lets a pending job wait
up to that long after the node frees).

Cases: the convection scene's parameters on 16 x 16 cells (units g = omega
= 1), Gamma from 1.0 in steps of 0.01; 20 cases of 4 periods (about 1.5 s
each), and 3 cases of 200 periods (about a minute each).  Goals (issue 12):
under 2 s a case, and under 10% for cases of a minute or more.

Run as root (slurmd starts the jobs), after ./Allwmake:

    .venv/bin/python benchmarks/bench_slurm.py [--cases 20] [--periods 4]
        [--long-cases 3] [--long-periods 200] [--out runs/bench_slurm]

Takes about 10 minutes; writes ``bench_slurm.json`` in the output folder.
"""

from __future__ import annotations

import argparse
import logging
import os
import shutil
import subprocess
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Any

from pyanalysis import jsonout
from pyanalysis.campaign import plan_cases, run_campaign
from pyanalysis.foam.executors import Executor, LocalExecutor
from pyanalysis.foam.slurm import SlurmExecutor, SlurmSettings
from pyanalysis.measures.sweep import measure_case

# The test cluster is the tests' tool, not the package's.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "foam"))
from slurm_node import OneNodeSlurm, unavailable

logger = logging.getLogger(__name__)

MESH = {"nx": 16, "nz": 16, "averageFrom": 1, "writeEvery": 1}


def _campaign(out: Path, cases: int, periods: int, executor: Executor) -> tuple[float, float]:
    """Wall time of one campaign of ``cases`` cases in a fresh folder ``out``, and its Allruns'."""
    shutil.rmtree(out, ignore_errors=True)
    specs = plan_cases({"Gamma": [round(1.0 + 0.01 * i, 2) for i in range(cases)]},
                       MESH | {"periods": periods})
    started = time.perf_counter()
    summary = run_campaign(specs, out, measure_case, executor=executor, progress=False)
    wall = time.perf_counter() - started
    if summary.failed:
        raise RuntimeError(f"{out}: cases failed: {summary.failed}")
    return wall, sum(row["allrun_wall_time_s"] for row in summary.rows.values())


def _scheduling_gap(out: Path) -> float:
    """Mean seconds from one job's end to the next one's start, for the jobs under ``out``."""
    listing = subprocess.run(["squeue", "--states=all", "--noheader", "-O",
                              "StartTime:|,EndTime:|,WorkDir:|"],
                             capture_output=True, text=True, check=True).stdout
    spans = sorted(tuple(datetime.fromisoformat(t).timestamp() for t in line.split("|")[:2])
                   for line in listing.splitlines()
                   if line.split("|")[2].startswith(str(out) + "/"))
    gaps = [b[0] - a[1] for a, b in zip(spans, spans[1:])]
    return sum(gaps) / len(gaps) if gaps else float("nan")


def _compare(out: Path, cases: int, periods: int) -> dict[str, Any]:
    local, local_runs = _campaign(out / "local", cases, periods, LocalExecutor())
    slurm, slurm_runs = _campaign(out / "slurm", cases, periods,
                                  SlurmExecutor(SlurmSettings(sbatch_args=("--exclusive",))))
    row = {"cases": cases, "periods": periods, "local_s": local, "slurm_s": slurm,
           "local_allruns_s": local_runs, "slurm_allruns_s": slurm_runs,
           "local_overhead_per_case_s": (local - local_runs) / cases,
           "slurm_overhead_per_case_s": (slurm - slurm_runs) / cases,
           "ratio": slurm / local, "scheduling_gap_s": _scheduling_gap(out / "slurm")}
    row["added_per_case_s"] = row["slurm_overhead_per_case_s"] - row["local_overhead_per_case_s"]
    row["ratio_at_equal_runs"] = (local_runs + slurm - slurm_runs) / local
    print(f"{cases:3d} cases of {periods:4d} periods ({local_runs / cases:5.1f} s a run): "
          f"local {local:6.1f} s, Slurm {slurm:6.1f} s, ratio {row['ratio']:.3f} "
          f"({row['ratio_at_equal_runs']:.3f} at equal runs); "
          f"overhead a case: local {row['local_overhead_per_case_s']:.2f} s, "
          f"Slurm {row['slurm_overhead_per_case_s']:.2f} s (+{row['added_per_case_s']:.2f} s); "
          f"Slurm's gap between jobs {row['scheduling_gap_s']:.1f} s", flush=True)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=20)
    parser.add_argument("--periods", type=int, default=4)
    parser.add_argument("--long-cases", type=int, default=3)
    parser.add_argument("--long-periods", type=int, default=200)
    parser.add_argument("--out", type=Path, default=Path("runs/bench_slurm"))
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    reason = unavailable()
    if reason is not None:
        sys.exit(f"bench_slurm: {reason}")
    out = args.out.resolve()
    with OneNodeSlurm() as cluster:
        os.environ.update(cluster.environ)
        rows = [_compare(out / "short", args.cases, args.periods)]
        if args.long_cases:
            rows.append(_compare(out / "long", args.long_cases, args.long_periods))
    result = {"cpus": cluster.cpus, "load_average": os.getloadavg(), "rows": rows,
              "goals": {"overhead_per_case_s": 2.0, "ratio_minute_cases": 1.10}}
    jsonout.write(out / "bench_slurm.json", result)
    print(f"wrote {out / 'bench_slurm.json'}")


if __name__ == "__main__":
    main()
