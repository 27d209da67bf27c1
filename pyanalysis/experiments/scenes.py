"""The paper's two scenes (Fig. 2): their folders, and runs of them.

A scene is a folder under ``cases/`` that holds only its ``caseParameters``
and scripts; its ``Allrun`` copies the template's dictionaries in.  A run
goes through :func:`pyanalysis.foam.runner.run_case` (the scene's own
folder, or its ``-test`` run), or is a fresh case made from the scene's
physics with a preset's numerics; :func:`measure_scenes` measures the runs
(:mod:`pyanalysis.measures.scene`) for the report to draw.
"""

from __future__ import annotations

import contextlib
import logging
import shutil
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

from tqdm import tqdm

from pyanalysis.campaign.lock import campaign_lock
from pyanalysis.campaign.signals import interrupt_on_signals
from pyanalysis.errors import ParameterError, check_choice, check_integer
from pyanalysis.foam.case import make_case, read_parameters
from pyanalysis.foam.environment import PROJECT_DIR
from pyanalysis.foam.executors import LocalExecutor
from pyanalysis.foam.presets import preset_parameters
from pyanalysis.foam.runner import Run, clean_case, run_case
from pyanalysis.measures.scene import SceneMeasures, measure_scene

__all__ = ["SCENES", "TEST_PERIODS", "scene_dir", "run_scene", "run_preset_scene", "measure_scenes"]

logger = logging.getLogger(__name__)

#: The scenes, by folder name under ``cases/``: the paper's Fig. 2a and 2b.
SCENES = ("bouncing", "convection")
#: The run length of the template's ``Allrun -test``.
TEST_PERIODS = 2


def scene_dir(name: str) -> Path:
    """The folder of scene ``name`` (one of :data:`SCENES`)."""
    return PROJECT_DIR / "cases" / check_choice("scene", name, SCENES)


def run_scene(name: str, test: bool = False, processes: int = 1,
              progress: bool = True) -> Run:
    """Run a scene from scratch through its ``Allclean`` and ``Allrun``.

    Parameters
    ----------
    name : str
        One of :data:`SCENES`.
    test : bool
        The short, coarse ``-test`` run (16 x 16, 2 periods) in ``<scene>/test``.
    processes : int
        MPI ranks.
    progress : bool
        Show a progress bar in solver time; without one, a log line every
        tenth of the run.

    Returns
    -------
    Run
        With the folder that holds the results.

    Raises
    ------
    ParameterError
        For an unknown scene or more ranks than the cores here, before
        anything is cleaned.
    FolderBusy
        If another scene run of ``name`` is going on (it holds the scene's folder).
    Interrupted
        On SIGINT or SIGTERM, once the run's processes are stopped.
    pyanalysis.foam.CaseFailed
        With OpenFOAM's message, if a step fails.
    """
    case = scene_dir(name)
    params = read_parameters(case)
    LocalExecutor().check(check_integer("processes", processes, 1))
    with _holding(case):
        if not test:
            # Allrun continues from the latest time: a new run must start clean.
            clean_case(case)
        return _run_scene(case, name, params.period * TEST_PERIODS if test else params.end_time,
                          test, processes, progress)


@contextlib.contextmanager
def _holding(case: Path) -> Iterator[None]:
    """One run of a scene at a time (the campaigns' lock on its folder), stopped by SIGINT
    or SIGTERM (:func:`pyanalysis.campaign.signals.interrupt_on_signals`)."""
    with campaign_lock(case, "scene", "a run of this scene"), interrupt_on_signals():
        yield


def _run_scene(case: Path, name: str, end_time: float, test: bool, processes: int,
               progress: bool) -> Run:
    """:func:`run_scene`'s run, with its progress bar or log lines."""
    started = time.perf_counter()
    reported = 0
    with tqdm(total=round(end_time, 3), desc=name, unit="t", disable=not progress,
              bar_format="{l_bar}{bar}| t = {n:.1f}/{total:.1f} [{elapsed}<{remaining}]") as bar:

        def report(t: float) -> None:
            nonlocal reported
            now = min(t, end_time)
            bar.n = round(now, 3)
            bar.refresh()
            if not progress and int(10 * now / end_time) > reported:
                reported = int(10 * now / end_time)
                logger.info("%s: t = %.1f of %.1f (%.0f s)", name, now, end_time,
                            time.perf_counter() - started)

        run = run_case(case, processes=processes, test=test, progress=report)
    logger.info("scene %s ran in %.1f s", name, time.perf_counter() - started)
    return run


def run_preset_scene(scene: str, preset: str, processes: int = 1) -> Run:
    """Run a scene of ``cases/`` with a preset's numerics, in ``cases/<scene>/<preset>``.

    The scene's own folder and its ``caseParameters`` stay untouched: the run
    is a fresh case made from the scene's physics and the preset's numerics
    (any earlier run of the same preset is replaced).

    Returns
    -------
    Run
        With the run's folder, which ``scene report --preset`` reads.

    Raises
    ------
    FolderBusy
        If another run of the scene is going on.
    Interrupted
        On SIGINT or SIGTERM, once the run's processes are stopped.
    pyanalysis.foam.CaseFailed
        With the solver's message, if a step fails.
    """
    physics = read_parameters(scene_dir(scene))
    numerics = preset_parameters(preset, physics.L, physics.H)
    LocalExecutor().check(check_integer("processes", processes, 1))
    case = scene_dir(scene) / preset
    with _holding(scene_dir(scene)):
        if case.exists():
            shutil.rmtree(case)
        make_case(case, **(physics.entries() | numerics))
        logger.info("running %s with preset %s (%d x %d cells) in %s", scene, preset,
                    numerics["nx"], numerics["nz"], case)
        return run_case(case, processes=processes)


def measure_scenes(names: Sequence[str], test: bool = False,
                   preset: str | None = None) -> dict[str, SceneMeasures]:
    """The measures of each scene's run (:func:`pyanalysis.measures.scene.measure_scene`).

    ``test`` measures the ``-test`` runs, ``preset`` the runs with that
    preset's numerics (``scene run --preset``).

    Raises
    ------
    ParameterError
        For an unknown scene or one that has not been run, before any is measured.
    """
    sub = "test" if test else preset
    run_dirs = {name: scene_dir(name) / sub if sub else scene_dir(name) for name in names}
    for name, run_dir in run_dirs.items():
        if not (run_dir / "postProcessing").is_dir():
            command = (f"python -m pyanalysis scene run {name}" + (" --test" if test else "")
                       + (f" --preset {preset}" if preset else ""))
            raise ParameterError("NAME", name, "a scene that has been run", f"run '{command}' first")
    return {name: measure_scene(run_dir, name) for name, run_dir in run_dirs.items()}
