"""Cost of vibratedBedFoam against Debian's icoFoam and rhoPimpleFoam, side by side.

Physics: a lid-driven cavity, 10 x 10, lid speed 1, nu = 0.1 (Re = 100), run
by all three solvers on the same mesh with the same fixed time step, step
count and linear-solver tolerances (1e-10 absolute; relTol 0.01 before the
final corrector, 0; U solved to 1e-10).  The compressible solvers see the
same gas: P = 10 rho (vibratedBedFoam's T = 10, b = 0; rhoPimpleFoam's
perfect gas with R T = 10 and a heat capacity so large that T stays at
300 K: as isothermal as its energy equation allows, which it still solves).
icoFoam is the incompressible floor of one PISO step; every solver takes two
pressure correctors.  vibratedBedFoam also runs the paper's convection scene
(Gamma = 1.2) at the same fixed step, its real load.

Run:  .venv/bin/python benchmarks/solver_cost.py [--out runs/solver_cost] [--quick]

Measures, written as ``solver_cost.md`` with date, machine and commit:

- cost per cell-step of each solver at 64 x 64: callgrind instruction counts
  (the difference between a 30- and a 10-step run, so start-up drops out;
  repeatable under load) and CPU time (ExecutionTime between the first and
  last step of a longer run); the ratios against icoFoam and rhoPimpleFoam;
- where vibratedBedFoam's instructions go (callgrind, inclusive, by stage), and
  the cavity stage by stage against rhoPimpleFoam compiled from the fetched
  source (``Allwmake -stock rhoPimpleFoam``, a minute's build the first time);
- cost per step from 16^2 to 256^2 cells and its fitted exponent;
- the solver's own peak resident memory (VmHWM) at 128^2 to 512^2 cells, and
  its slope (bytes per cell);
- the 2-rank MPI speed-up at 128^2 and 256^2, from the wall time of the
  extra steps of a long run over a short one (the one measurement that uses
  both cores; other users' load on the machine shows in it).

One core except for the MPI runs; about eleven minutes (``--quick``: two).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pyanalysis.campaign.provenance import provenance
from pyanalysis.foam import make_case
from pyanalysis.foam.environment import PROJECT_DIR, environ_with_foam, require_solver

HEADER = "FoamFile { version 2.0; format ascii; class %s; object %s; }\n"
SOLVERS = ("icoFoam", "rhoPimpleFoam subsonic", "rhoPimpleFoam transonic",
           "vibratedBedFoam subsonic", "vibratedBedFoam transonic",
           "rhoPimpleFoam transonic backward", "vibratedBedFoam transonic backward",
           "vibratedBedFoam scene")

# Linear solvers, identical for every solver: a symmetric p matrix takes
# PCG/DIC, an asymmetric one (transonic) PBiCGStab/DILU.
P_SYMMETRIC = "solver PCG; preconditioner DIC;"
P_ASYMMETRIC = "solver PBiCGStab; preconditioner DILU;"
TOLERANCES = """
    p      {{ {p} tolerance 1e-10; relTol 0.01; }}
    pFinal {{ {p} tolerance 1e-10; relTol 0; }}
    "(U|e|UFinal|eFinal)" {{ solver PBiCGStab; preconditioner DILU; tolerance 1e-10; relTol 0; }}
    "(rho|rhoFinal)" {{ solver diagonal; }}
"""


def _write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def _field(cls: str, name: str, dims: str, internal: str, lid: str, walls: str) -> str:
    return (HEADER % (cls, name) + f"dimensions {dims};\ninternalField uniform {internal};\n"
            f"boundaryField {{ movingWall {{ {lid} }} fixedWalls {{ {walls} }} "
            "frontAndBack { type empty; } }\n")


def _cavity(case: Path, solver: str, n: int, dt: float, steps: int) -> None:
    """A lid-driven cavity for ``solver`` (a key of :data:`SOLVERS`), n x n cells.

    Euler with one outer corrector, or (``backward`` in the key) the
    second-order default of vibratedBedFoam's template: backward with two."""
    app, *modes = solver.split()
    transonic = "transonic" in modes
    scheme, outer = ("backward", 2) if "backward" in modes else ("Euler", 1)
    _write(case / "system" / "blockMeshDict", HEADER % ("dictionary", "blockMeshDict") + f"""
vertices ((0 0 0) (10 0 0) (10 10 0) (0 10 0) (0 0 {10 / n}) (10 0 {10 / n}) (10 10 {10 / n})
          (0 10 {10 / n}));
blocks (hex (0 1 2 3 4 5 6 7) ({n} {n} 1) simpleGrading (1 1 1));
boundary (
    movingWall {{ type wall; faces ((3 7 6 2)); }}
    fixedWalls {{ type wall; faces ((0 4 7 3) (2 6 5 1) (1 5 4 0)); }}
    frontAndBack {{ type empty; faces ((0 3 2 1) (4 5 6 7)); }}
);
""")
    _write(case / "system" / "controlDict", HEADER % ("dictionary", "controlDict") + f"""
application {app}; startFrom startTime; startTime 0; stopAt endTime; endTime {dt * steps!r};
deltaT {dt!r}; writeControl timeStep; writeInterval {steps}; purgeWrite 0; writeFormat binary;
writePrecision 12; timeFormat general; timePrecision 12; runTimeModifiable false;
""")
    convection = {"icoFoam": "div(phi,U) Gauss linearUpwind grad(U);"}.get(
        app, "div(phi,U) Gauss linearUpwind grad(U); div(phid,p) Gauss limitedLinear 1;"
             " div(phi,e) Gauss upwind; div(phi,K) Gauss linear; div(phiv,p) Gauss linear;"
             " div(U) Gauss linear; div(((rho*nuEff)*dev2(T(grad(U))))) Gauss linear;")
    _write(case / "system" / "fvSchemes", HEADER % ("dictionary", "fvSchemes") + f"""
ddtSchemes {{ default {scheme}; }} gradSchemes {{ default Gauss linear; }}
divSchemes {{ default none; {convection} }}
laplacianSchemes {{ default Gauss linear corrected; }}
interpolationSchemes {{ default linear; }} snGradSchemes {{ default corrected; }}
""")
    p_solver = P_ASYMMETRIC if transonic else P_SYMMETRIC
    algorithm = ("PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }"
                 if app == "icoFoam" else
                 f"PIMPLE {{ momentumPredictor yes; transonic {'yes' if transonic else 'no'}; "
                 f"nOuterCorrectors {outer}; nCorrectors 2; nNonOrthogonalCorrectors 0; }}")
    _write(case / "system" / "fvSolution", HEADER % ("dictionary", "fvSolution")
           + "solvers {" + TOLERANCES.format(p=p_solver) + "}\n" + algorithm + "\n")
    lid, wall = "type fixedValue; value uniform (1 0 0);", "type noSlip;"
    zero_gradient = "type zeroGradient;"
    _write(case / "0" / "U", _field("volVectorField", "U", "[0 1 -1 0 0 0 0]", "(0 0 0)", lid,
                                    wall))
    if app == "icoFoam":
        _write(case / "constant" / "transportProperties",
               HEADER % ("dictionary", "transportProperties") + "nu [0 2 -1 0 0 0 0] 0.1;\n")
        _write(case / "0" / "p", _field("volScalarField", "p", "[0 2 -2 0 0 0 0]", "0",
                                        zero_gradient, zero_gradient))
    elif app == "rhoPimpleFoam":
        # R = 8314.47/W J/(kg K): W makes R T = 10 at T = 300 K; Cp huge keeps T there.
        _write(case / "constant" / "thermophysicalProperties",
               HEADER % ("dictionary", "thermophysicalProperties") + """
thermoType { type hePsiThermo; mixture pureMixture; transport const; thermo hConst;
             equationOfState perfectGas; specie specie; energy sensibleInternalEnergy; }
mixture { specie { molWeight 249434.1; } thermodynamics { Cp 1e12; Hf 0; }
          transport { mu 0.1; Pr 1; } }
""")
        _write(case / "constant" / "turbulenceProperties",
               HEADER % ("dictionary", "turbulenceProperties") + "simulationType laminar;\n")
        _write(case / "0" / "p", _field("volScalarField", "p", "[1 -1 -2 0 0 0 0]", "10",
                                        zero_gradient, zero_gradient))
        _write(case / "0" / "T", _field("volScalarField", "T", "[0 0 0 1 0 0 0]", "300",
                                        zero_gradient, zero_gradient))
    else:
        _write(case / "constant" / "granularProperties",
               HEADER % ("dictionary", "granularProperties") + """
T [0 2 -2 0 0 0 0] 10; b [-1 3 0 0 0 0 0] 0; nu [0 2 -1 0 0 0 0] 0.1; chi 0;
g [0 1 -2 0 0 0 0] 0; omega [0 0 -1 0 0 0 0] 1; drive constant 0;
""")
        flux_pressure = "type fixedFluxPressure; value uniform 10;"
        _write(case / "0" / "p", _field("volScalarField", "p", "[1 -1 -2 0 0 0 0]", "10",
                                        flux_pressure, flux_pressure))
        _write(case / "0" / "rho", _field("volScalarField", "rho", "[1 -3 0 0 0 0 0]", "1",
                                          zero_gradient, zero_gradient))


def _scene(case: Path, n: int, dt: float, steps: int) -> None:
    """The convection scene from the template, at a fixed step."""
    make_case(case, nx=n, nz=n, periods=dt * steps / (2 * math.pi), averageFrom=0,
              writeEvery=1e6)
    control = case / "system" / "controlDict"
    text = control.read_text()
    text = re.sub(r"^adjustTimeStep\s+yes;", "adjustTimeStep  no;", text, flags=re.M)
    text = re.sub(r"^deltaT\s+.*;", f"deltaT          {dt!r};", text, flags=re.M)
    text = re.sub(r"^endTime\s+.*;", f"endTime         {dt * steps!r};", text, flags=re.M)
    # The per-step function objects are the scene's outputs, not the solver's cost.
    text = text.replace("functions\n{", "functions\n{}\nunusedFunctions\n{", 1)
    control.write_text(text)
    shutil.copytree(case / "0.orig", case / "0")


def make(case: Path, solver: str, n: int, dt: float, steps: int) -> Path:
    """Make the benchmark case of ``solver`` and mesh it."""
    if case.exists():
        shutil.rmtree(case)
    if solver == "vibratedBedFoam scene":
        _scene(case, n, dt, steps)
    else:
        _cavity(case, solver, n, dt, steps)
    subprocess.run(["blockMesh", "-case", str(case)], env=environ_with_foam(), check=True,
                   capture_output=True)
    return case


#: Open MPI's shared-memory transport, forced: Debian's default choice of
#: transport made 2 ranks slower than 1 on this machine.
SHARED_MEMORY = {"OMPI_MCA_pml": "ob1", "OMPI_MCA_btl": "self,vader"}


def run(case: Path, prefix: list[str] | None = None, ranks: int = 1,
        extra_env: dict[str, str] | None = None, executable: str | None = None
        ) -> dict[str, float]:
    """Run the case's application (or ``executable``); its CPU time between first and
    last step, and peak RSS."""
    env = environ_with_foam() | (extra_env or {})
    app = re.search(r"^application\s+(\w+);", (case / "system" / "controlDict").read_text(),
                    re.M).group(1)
    command = (prefix or []) + [executable or app, "-case", str(case)]
    if ranks > 1:
        command = ["mpirun", "-np", str(ranks)] + command + ["-parallel"]
    log = case / f"log.{app}.{ranks}"
    started = time.perf_counter()
    with log.open("w") as out:
        process = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT, env=env)
        peak_rss = _peak_rss_until_exit(process)
    wall = time.perf_counter() - started
    status = process.returncode
    if status != 0:
        raise RuntimeError(f"{' '.join(command)} failed: see {log}")
    found = re.findall(r"^ExecutionTime = (\S+) s\s+ClockTime = (\S+) s", log.read_text(), re.M)
    times = np.array(found, dtype=float)
    steps = len(times)
    return {"steps": steps, "cpu_per_step": (times[-1, 0] - times[0, 0]) / (steps - 1),
            "clock_per_step": (times[-1, 1] - times[0, 1]) / (steps - 1), "wall": wall,
            "max_rss_bytes": peak_rss}


def _peak_rss_until_exit(process: subprocess.Popen) -> float:
    """The process's peak resident memory (VmHWM, bytes), polled until it exits.

    The kernel's VmHWM belongs to the program alone; getrusage's ru_maxrss of
    a child also counts the Python parent's pages at the fork (some 100 MB).
    """
    status, peak = Path(f"/proc/{process.pid}/status"), 0.0
    while process.poll() is None:
        try:
            found = re.search(r"^VmHWM:\s+(\d+) kB", status.read_text(), re.M)
        except OSError:  # it exited between poll and read
            break
        if found:
            peak = max(peak, 1024.0 * int(found.group(1)))
        time.sleep(0.01)
    process.wait()
    return peak


def callgrind(case: Path, out: Path, executable: str | None = None) -> Path:
    """Run the case under callgrind; the profile's path."""
    profile = out / f"callgrind.{case.name}"
    run(case, ["valgrind", "--tool=callgrind", f"--callgrind-out-file={profile}"],
        executable=executable)
    return profile


def _inclusive(profile: Path) -> tuple[int, list[tuple[int, str]]]:
    """A profile's total instructions, and callgrind's inclusive count of each function."""
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100",
                           str(profile)], capture_output=True, text=True, check=True).stdout
    total = int(re.search(r"^([\d,]+) \(100.0%\)\s+PROGRAM TOTALS", text, re.M)
                .group(1).replace(",", ""))
    lines = re.findall(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+(\S.*?)(?: \[\S+\])?$", text, re.M)
    return total, [(int(count.replace(",", "")), label) for count, label in lines]


#: Stages of a step: callgrind's inclusive counts of a solver's include files
#: (attributed as "file:main") and of the library calls in them.  The same
#: patterns fit rhoPimpleFoam when it is compiled from source (Allwmake -stock).
SCALAR_SOLVES = r"Foam::fvMatrix<double>::solveSegregated\("
VECTOR_SOLVES = r"Foam::fvMatrix<Foam::Vector<double> >::solveSegregated\("
STAGES = {
    "pressure equation (pEqn.H), all": r"pEqn\.H:main$",
    "  of which the scalar linear solves (p)": SCALAR_SOLVES,
    "momentum (UEqn.H), all": r"UEqn\.H:main$",
    "  of which the U linear solve": VECTOR_SOLVES,
    "continuity (rhoEqn.H)": r"rhoEqn\.H:main$",
    "closure P(rho), psi(rho) (closure.H)": r"closure\.H:main$",
    "Courant numbers (acousticCourantNo.H)": r"acousticCourantNo\.H:main$",
    "across the stages: cell vectors from face fluxes (fluxReconstruction)":
        r"fluxReconstruction::operator\(\)\(Foam::GeometricField",
    "across the stages: bounds check (checkBounded)": r"Foam::vibratedBed::checkBounded",
    "across the stages: heap allocation (malloc)": r"malloc\.c:malloc$",
}
#: The stages that do not overlap, which with the rest make up a step.
TOP_LEVEL = ("pressure equation (pEqn.H), all", "momentum (UEqn.H), all", "continuity (rhoEqn.H)",
             "closure P(rho), psi(rho) (closure.H)", "Courant numbers (acousticCourantNo.H)")
#: Stages of the side-by-side profile against the stock rhoPimpleFoam.
STOCK_STAGES = {
    "momentum (UEqn.H), all": r"UEqn\.H:main$",
    "  of which the U linear solve": VECTOR_SOLVES,
    "  of which the viscous stress": r"Foam::vibratedBed::viscousForce|::divDevRhoReff\(",
    "energy (EEqn.H), all": r"EEqn\.H:main$",
    "  of which the thermophysical update": r"Foam::hePsiThermo<.*>::correct\(\)",
    "pressure equation (pEqn.H), all": r"pEqn\.H:main$",
    "continuity (rhoEqn.H)": r"rhoEqn\.H:main$",
    "across the stages: scalar linear solves (p; e in rhoPimpleFoam)": SCALAR_SOLVES,
}
WHOLE_STEP = "whole step"


def instructions_per_cell_step(out: Path, name: str, solver: str, n: int, dt: float,
                               edit: Callable[[Path], None] | None = None) -> float:
    """Instructions per cell-step: callgrind over 10 and 30 steps, differenced so
    that the start-up cancels.  ``edit`` changes each case before it runs; the
    profiles are ``out/callgrind.<name>_10`` and ``_30``."""
    counts = []
    for steps in (10, 30):
        case = make(out / f"{name}_{steps}", solver, n, dt, steps)
        if edit is not None:
            edit(case)
        counts.append(_inclusive(callgrind(case, out))[0])
    return (counts[1] - counts[0]) / 20 / n**2


def stage_counts(short: Path, long: Path, stages: dict[str, str],
                 cell_steps: float) -> dict[str, float]:
    """Instructions per cell-step of each stage, and of the whole step, in the extra
    steps of ``long`` over ``short``.

    The difference of two runs that differ only in their step count removes
    the start-up (reading the mesh, loading libraries).  A stage counts its
    largest matching function; one that matches nothing counts 0.
    """
    counts = []
    for profile_file in (short, long):
        total, lines = _inclusive(profile_file)
        found = {stage: max((c for c, label in lines if re.search(pattern, label)), default=0)
                 for stage, pattern in stages.items()}
        counts.append(found | {WHOLE_STEP: total})
    return {stage: (counts[1][stage] - counts[0][stage]) / cell_steps for stage in counts[0]}


def outside_linear_solvers(short: Path, long: Path, cell_steps: float) -> float:
    """Instructions per cell-step spent outside the linear solvers (assembly and the rest).

    The linear solvers' work depends on how hard each solver's pressure
    equation is to converge, the rest on the algorithm's assembly.
    """
    counts = stage_counts(short, long, {"scalar": SCALAR_SOLVES, "vector": VECTOR_SOLVES},
                          cell_steps)
    return counts[WHOLE_STEP] - counts["scalar"] - counts["vector"]


def profile(short: Path, long: Path) -> dict[str, float]:
    """Share of each stage of :data:`STAGES` in a step."""
    counts = stage_counts(short, long, STAGES, 1.0)
    shares = {stage: counts[stage] / counts[WHOLE_STEP] for stage in STAGES}
    shares["rest of the step (time loop, PIMPLE control, field algebra in main)"] = 1 - sum(
        shares[stage] for stage in TOP_LEVEL)
    return shares


def stock_profile(out: Path, n0: int, dt: float) -> dict[str, dict[str, float]]:
    """Stage by stage against rhoPimpleFoam compiled from the fetched source.

    Debian's binary has no line information, so ``Allwmake -stock`` compiles
    the same source as vibratedBedFoam is compiled; its whole step is
    compared with Debian's, to show that it is the same program.
    """
    subprocess.run([str(PROJECT_DIR / "Allwmake"), "-q", "-stock", "rhoPimpleFoam"], check=True)
    stock = str(PROJECT_DIR / "build" / "stock" / "bin" / "rhoPimpleFoam")
    profiles = [callgrind(make(out / f"rhoPimpleFoam_stock_{k}", "rhoPimpleFoam transonic", n0,
                               dt, k), out, stock) for k in (10, 30)]
    ours = [out / f"callgrind.vibratedBedFoam_transonic_{k}" for k in (10, 30)]
    cell_steps = 20 * n0**2
    return {"rhoPimpleFoam (from source)": stage_counts(*profiles, STOCK_STAGES, cell_steps),
            "vibratedBedFoam": stage_counts(*ours, STOCK_STAGES, cell_steps)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/solver_cost"))
    parser.add_argument("--quick", action="store_true", help="smaller meshes and fewer steps")
    parser.add_argument("--report", action="store_true",
                        help="rewrite solver_cost.md from a finished run's json and profiles")
    args = parser.parse_args()
    require_solver()
    out = args.out.resolve()
    if args.report:
        results = json.loads((out / "solver_cost.json").read_text())
        n0 = results["mesh"]
        for solver, entry in results["side_by_side"].items():
            name = solver.replace(" ", "_")
            entry["outside_linear_solvers_per_cell_step"] = outside_linear_solvers(
                out / f"callgrind.{name}_10", out / f"callgrind.{name}_30", 20 * n0**2)
        results["profile"] = profile(out / "callgrind.vibratedBedFoam_scene_10",
                                     out / "callgrind.vibratedBedFoam_scene_30")
        results["stock_profile"] = stock_profile(out, n0, results["deltaT"])
        (out / "solver_cost.json").write_text(json.dumps(results, indent=1) + "\n")
        (out / "solver_cost.md").write_text(markdown(results))
        print(markdown(results))
        return 0
    out.mkdir(parents=True, exist_ok=True)
    n0 = 32 if args.quick else 64
    dt = 0.2 * 10 / n0  # flow Courant 0.2 at the lid, acoustic about 0.8
    results: dict = {"meta": provenance() | {"load_average": os.getloadavg()[0]},
                     "mesh": n0, "deltaT": dt}

    # 1. Side by side: CPU per cell-step and instructions per cell-step
    side = {}
    for solver in SOLVERS:
        name = solver.replace(" ", "_")
        timed = run(make(out / name, solver, n0, dt, 200 if args.quick else 300))
        side[solver] = timed | {
            "instructions_per_cell_step": instructions_per_cell_step(out, name, solver, n0, dt),
            "cpu_per_cell_step": timed["cpu_per_step"] / n0**2}
        print(f"{solver}: {side[solver]['instructions_per_cell_step']:.0f} Ir/cell-step, "
              f"{1e9 * side[solver]['cpu_per_cell_step']:.0f} ns/cell-step", flush=True)
    results["side_by_side"] = side
    for solver in SOLVERS:
        name = solver.replace(" ", "_")
        side[solver]["outside_linear_solvers_per_cell_step"] = outside_linear_solvers(
            out / f"callgrind.{name}_10", out / f"callgrind.{name}_30", 20 * n0**2)

    # 2. Where the time goes: the scene's two callgrind runs of part 1, and
    # the cavity stage by stage against the stock solver
    results["profile"] = profile(out / "callgrind.vibratedBedFoam_scene_10",
                                 out / "callgrind.vibratedBedFoam_scene_30")
    results["stock_profile"] = stock_profile(out, n0, dt)

    # 3. Growth with cells; memory above the start-up plateau (the solver's
    # peak RSS is set by loading libraries up to some 16k cells)
    meshes = (16, 32, 64, 128) if args.quick else (16, 32, 64, 128, 256)
    growth = {}
    for n in meshes:
        # About a second of CPU per run, the fastest of three: ExecutionTime has
        # 10 ms resolution, and a busy second core slows the odd run
        steps = max(20, int(400 * (64 / n) ** 2))
        case = make(out / f"scene_{n}", "vibratedBedFoam scene", n, 0.2 * 10 / n, steps)
        growth[n] = min((run(case) for _ in range(3)), key=lambda r: r["cpu_per_step"])
    memory_meshes = (64, 128, 256) if args.quick else (128, 256, 512)
    memory = {n: growth[n]["max_rss_bytes"] if n in growth else
              run(make(out / f"scene_{n}", "vibratedBedFoam scene", n, 0.2 * 10 / n, 3))
              ["max_rss_bytes"] for n in memory_meshes}
    cells = np.array([n * n for n in meshes], dtype=float)
    cpu = np.array([growth[n]["cpu_per_step"] for n in meshes])
    results["growth"] = {str(n): growth[n] for n in meshes}
    results["memory"] = {str(n): v for n, v in memory.items()}
    big = cells >= 1024  # below that a step is dominated by fixed costs
    results["exponent_per_step"] = float(np.polyfit(np.log(cells[big]), np.log(cpu[big]), 1)[0])
    results["bytes_per_cell"] = float(np.polyfit([n * n for n in memory], list(memory.values()),
                                                 1)[0])

    # 4. MPI speed-up: wall time of the extra steps of a long run over a short
    # one, serial and on 2 ranks, so that start-up and decomposition drop out
    mpi = {}
    for n in (64, 128) if args.quick else (128, 256):
        short, long = (20, 100) if n <= 128 else (10, 50)
        walls = {}
        for steps in (short, long):
            case = make(out / f"mpi_{n}_{steps}", "vibratedBedFoam scene", n, 0.2 * 10 / n, steps)
            walls["serial", steps] = run(case)["wall"]
            subprocess.run(["decomposePar", "-force", "-case", str(case)],
                           env=environ_with_foam(), check=True, capture_output=True)
            walls["2 ranks", steps] = run(case, ranks=2)["wall"]
            walls["2 ranks, shared memory", steps] = run(case, ranks=2,
                                                         extra_env=SHARED_MEMORY)["wall"]
        per_step = {how: (walls[how, long] - walls[how, short]) / (long - short)
                    for how, _ in walls}
        mpi[n] = {"s_per_step": per_step,
                  "speed_up": {how: per_step["serial"] / t for how, t in per_step.items()}}
    results["mpi"] = {str(n): v for n, v in mpi.items()}
    results["meta"]["load_average_end"] = os.getloadavg()[0]

    (out / "solver_cost.json").write_text(json.dumps(results, indent=1) + "\n")
    (out / "solver_cost.md").write_text(markdown(results))
    print(markdown(results))
    return 0


def markdown(r: dict) -> str:
    """The results as the tables of docs/performance.md."""
    m, side = r["meta"], r["side_by_side"]
    ico, vbf = side["icoFoam"], side["vibratedBedFoam transonic"]
    lines = [f"# Solver cost\n\n{m['date']}, {m['machine']}, commit {m['commit']}; load average "
             f"{m['load_average']:.2f} at the start, {m['load_average_end']:.2f} at the end.\n",
             f"Lid-driven cavity {r['mesh']} x {r['mesh']}, fixed deltaT = {r['deltaT']:.4g}, "
             "two pressure correctors, tolerances 1e-10 (relTol 0.01 then 0).\n",
             "| solver | instructions per cell-step | vs icoFoam | vs vibratedBedFoam transonic | "
             "outside the linear solvers | vs icoFoam | CPU ns per cell-step | vs icoFoam | "
             "peak RSS MB |", "|---|---|---|---|---|---|---|---|---|"]
    for name, s in side.items():
        outside = s["outside_linear_solvers_per_cell_step"]
        lines.append(f"| {name} | {s['instructions_per_cell_step']:.0f} | "
                     f"{s['instructions_per_cell_step'] / ico['instructions_per_cell_step']:.2f} | "
                     f"{s['instructions_per_cell_step'] / vbf['instructions_per_cell_step']:.2f} | "
                     f"{outside:.0f} | "
                     f"{outside / ico['outside_linear_solvers_per_cell_step']:.2f} | "
                     f"{1e9 * s['cpu_per_cell_step']:.0f} | "
                     f"{s['cpu_per_cell_step'] / ico['cpu_per_cell_step']:.2f} | "
                     f"{s['max_rss_bytes'] / 1e6:.0f} |")
    lines += ["", "Where vibratedBedFoam's instructions go (convection scene, callgrind, "
              "inclusive, steps 11 to 30; indented rows are part of the row above):", "",
              "| stage | share |", "|---|---|"]
    lines += [f"| {k} | {100 * v:.1f}% |" for k, v in r["profile"].items()]
    stock = r["stock_profile"]
    debian = side["rhoPimpleFoam transonic"]["instructions_per_cell_step"]
    lines += ["", "Stage by stage on the cavity (transonic), instructions per cell-step; "
              "rhoPimpleFoam compiled from the fetched source as vibratedBedFoam is "
              f"(`Allwmake -stock`): {stock['rhoPimpleFoam (from source)'][WHOLE_STEP]:.0f} per "
              f"cell-step against {debian:.0f} for Debian's binary:", "",
              "| stage | " + " | ".join(stock) + " |", "|---" * (len(stock) + 1) + "|"]
    for stage in list(STOCK_STAGES) + [WHOLE_STEP]:
        lines.append(f"| {stage} | " + " | ".join(
            f"{c[stage]:.0f}" if c[stage] > 0 else "—" for c in stock.values()) + " |")
    lines += ["", f"Cost per step against cells (convection scene, flow Courant 0.2): fitted "
              f"exponent {r['exponent_per_step']:.2f} (meshes of 1024 cells and more); peak "
              f"memory grows by {r['bytes_per_cell']:.0f} bytes per cell (fit over the "
              "memory meshes below).", "",
              "| mesh | cells | CPU ms per step | ns per cell-step | peak RSS MB |",
              "|---|---|---|---|---|"]
    for n, g in r["growth"].items():
        cells = int(n) ** 2
        lines.append(f"| {n}x{n} | {cells} | {1e3 * g['cpu_per_step']:.2f} | "
                     f"{1e9 * g['cpu_per_step'] / cells:.0f} | {g['max_rss_bytes'] / 1e6:.0f} |")
    lines += ["", "Peak resident memory: " + ", ".join(
        f"{int(n) ** 2} cells {v / 1e6:.0f} MB" for n, v in r["memory"].items()) + ".", "",
              "| mesh | serial wall s per step | 2 ranks (Open MPI default) | speed-up | "
              "2 ranks (pml ob1, btl self,vader) | speed-up |", "|---|---|---|---|---|---|"]
    for n, v in r["mpi"].items():
        t, x = v["s_per_step"], v["speed_up"]
        lines.append(f"| {n}x{n} | {t['serial']:.4f} | {t['2 ranks']:.4f} | {x['2 ranks']:.2f} | "
                     f"{t['2 ranks, shared memory']:.4f} | {x['2 ranks, shared memory']:.2f} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    sys.exit(main())
