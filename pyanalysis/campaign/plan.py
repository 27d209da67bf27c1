"""What a campaign runs: one case per point of a plan, checked before anything is written.

A :class:`CaseSpec` names a case and the caseParameters entries that it sets;
:func:`plan_cases` makes one per point of a grid of values.  Every case is
checked as a whole against the template, and the plan is refused above
:data:`MAX_CASES` cases or :data:`MAX_CELLS` cells in a case unless the
caller raises those limits, before anything is allocated or written: a
mistyped step or mesh must not fill the memory or the disk.  So is a case
that would write more than :data:`MAX_WRITES` times or step more than
:data:`MAX_SAMPLES` times.
"""

from __future__ import annotations

import itertools
import logging
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, TypedDict

from pyanalysis.analysis.seeding import Seed
from pyanalysis.errors import ParameterError, check_integer, check_positive
from pyanalysis.foam.case import template_parameters
from pyanalysis.foam.parameters import CaseParameters
from pyanalysis.foam.presets import preset_parameters

__all__ = [
    "MAX_CASES",
    "MAX_CELLS",
    "MAX_WRITES",
    "MAX_SAMPLES",
    "CaseSpec",
    "parse_value",
    "parse_values",
    "parse_range",
    "parse_mesh",
    "case_name",
    "run_length",
    "case_settings",
    "case_parameters",
    "check_size",
    "check_seed",
    "plan_cases",
]

logger = logging.getLogger(__name__)

#: Cases of one plan above which it is refused unless asked for: more is more
#: likely a mistyped step than a plan (1000 cases of 32 x 32 for 40 periods
#: take about four hours on two cores).
MAX_CASES = 1000
#: Cells of one case above which it is refused unless asked for: 2048 x 2048,
#: about 5 GB for the solver at 1.25 kB a cell.
MAX_CELLS = 2048 * 2048
#: Writes (time folders) of one case above which it is refused unless asked
#: for: ``writeEvery = 1e-4`` made 1190 folders in 0.12 periods (64 MB in 15 s,
#: 2 GB projected).  A sweep's run length writes about eight.
MAX_WRITES = 500
#: Time steps of one case at the longest step (periods x samplesPerPeriod)
#: above which it is refused unless asked for: each step writes a row of every
#: probe table (``samplesPerPeriod = 1e6`` wrote 32 MB in 90 s).  The
#: template's 60 periods at 100 a period are 6000.
MAX_SAMPLES = 1_000_000


@dataclass(frozen=True)
class CaseSpec:
    """One case of a campaign.

    Attributes
    ----------
    name : str
        Its folder name under the campaign folder.
    point : dict
        What distinguishes it in the plan (the swept parameters' values).
    params : dict
        Every caseParameters entry that it sets (swept and fixed); the
        template's values fill in the rest.
    seed : Seed or None
        The initial perturbation, if any.
    """

    name: str
    point: dict[str, Any]
    params: dict[str, Any]
    seed: Seed | None = None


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


def parse_values(name: str, text: str,
                 max_count: int = MAX_CASES) -> list[int | float | bool | str]:
    """Values of a swept parameter: ``start:stop:step`` (stop included) or ``a,b,c``.

    Raises
    ------
    ParameterError
        For a range whose step is not positive or whose ends are not numbers,
        for no value at all, an empty item in a list (``1,,2``), or for more
        than ``max_count`` values (before they are made).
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
        if not stop >= start:
            raise ParameterError(name, text, "start <= stop in start:stop:step")
        steps = (stop - start) / step + 1e-9
        if not math.isfinite(steps) or math.floor(steps) + 1 > max_count:
            raise ParameterError(name, text, f"at most {max_count} values",
                                 "raise the limit on cases to run more")
        count = int(math.floor(steps)) + 1
        # Rounded to the step's digits, so that 0.8 + 7 * 0.05 is 1.15, not 1.1500000000000001.
        digits = max(0, -math.floor(math.log10(step)) + 3)
        values: list[int | float | bool | str] = [round(start + i * step, digits)
                                                  for i in range(count)]
    else:
        items = text.split(",")
        if any(not v.strip() for v in items) and any(v.strip() for v in items):
            # "1,,2" is a value left out, not the list 1,2
            raise ParameterError(name, text, "a,b,c with no empty item")
        values = [parse_value(v) for v in items if v.strip()]
    if not values:
        raise ParameterError(name, text, "one value or more")
    if len(values) > max_count:
        raise ParameterError(name, text, f"at most {max_count} values",
                             "raise the limit on cases to run more")
    return values


def parse_range(name: str, text: str) -> tuple[float, float]:
    """A range of values ``LOW:HIGH`` as two floats (their order is the caller's to check)."""
    try:
        low, high = (float(v) for v in text.split(":"))
    except ValueError:
        raise ParameterError(name, text, "LOW:HIGH, two numbers") from None
    return low, high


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


class RunLength(TypedDict):
    """A run length and the entries that follow from it."""

    periods: float
    writeEvery: float
    averageFrom: float


def run_length(periods: float) -> RunLength:
    """``periods`` with the write interval and spin-up that follow from it.

    About eight write windows for the history of A, and about a third of the
    run before the period average; in a run shorter than three windows the
    average starts half-way, and a run shorter than a period is one window.
    """
    periods = check_positive("periods", periods)
    write_every = max(1, round(periods / 8))
    average_from: float = write_every * max(1, round(periods / (3 * write_every)))
    if average_from >= periods:
        average_from = 0.5 * periods
    return {"periods": int(periods) if periods == int(periods) else periods,
            "writeEvery": min(write_every, periods), "averageFrom": average_from}


def case_settings(*, preset: str | None = None, periods: float | None = None,
                  mesh: tuple[int, int] | None = None,
                  settings: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """caseParameters set in every case of a sweep: a preset, a mesh, a run length, entries.

    Parameters
    ----------
    preset : str, optional
        A preset of :mod:`pyanalysis.foam.presets`: the numerics for the box (its
        L and H from ``settings``, else the template's).
    periods : float, optional
        The run length, with the write interval and the spin-up that follow
        from it (:func:`run_length`) unless ``settings`` sets them.
    mesh : (nx, nz), optional
        The mesh, instead of the preset's.
    settings : mapping, optional
        Entries set explicitly; they override the preset's and the run
        length's derived entries.

    Raises
    ------
    ParameterError
        For a mesh other than two integers; if ``settings`` sets what
        ``mesh`` or ``periods`` sets: one of the two would be dropped.
    """
    explicit = dict(settings or {})
    if mesh is not None and (isinstance(mesh, str) or not isinstance(mesh, Sequence)
                             or len(mesh) != 2):
        raise ParameterError("mesh", mesh, "(nx, nz), two integers",
                             "parse_mesh reads 'NXxNZ'" if isinstance(mesh, str) else "")
    if mesh is not None:
        mesh = (check_integer("nx", mesh[0], 1), check_integer("nz", mesh[1], 1))
    for name, given, by in (("nx", mesh, "the mesh"), ("nz", mesh, "the mesh"),
                            ("periods", periods, "the run length")):
        if given is not None and name in explicit:
            raise ParameterError(name, explicit[name], "one setting of each entry",
                                 f"{by} sets {name} too")
    out: dict[str, Any] = {}
    if preset is not None:
        template = template_parameters()
        out |= preset_parameters(preset, L=explicit.get("L", template.L),
                                 H=explicit.get("H", template.H))
    if mesh is not None:
        out |= {"nx": mesh[0], "nz": mesh[1]}
    if periods is not None:
        out |= run_length(periods)
    return out | explicit


def case_parameters(spec: CaseSpec) -> CaseParameters:
    """The complete, checked parameters of a planned case."""
    return template_parameters().replace(**spec.params)


def check_size(specs: Sequence[CaseSpec], max_cases: int = MAX_CASES,
               max_cells: int = MAX_CELLS, max_writes: int = MAX_WRITES,
               max_samples: int = MAX_SAMPLES) -> list[CaseParameters]:
    """Every case's parameters, after checking the number of cases and their sizes.

    Raises
    ------
    ParameterError
        For a case out of range, more than ``max_cases`` cases, a case of more
        than ``max_cells`` cells, of more than ``max_writes`` writes
        (periods/writeEvery) or ``max_samples`` steps at the longest step
        (periods x samplesPerPeriod), or two cases of the same name.
    """
    max_cases = check_integer("max_cases", max_cases, 1)
    max_cells = check_integer("max_cells", max_cells, 1)
    max_writes = check_integer("max_writes", max_writes, 1)
    max_samples = check_integer("max_samples", max_samples, 1)
    if len(specs) > max_cases:
        raise ParameterError("cases", len(specs), f"at most max_cases = {max_cases}",
                             "raise the limit on cases to run more")
    if len({s.name for s in specs}) != len(specs):
        raise ParameterError("cases", [s.name for s in specs], "distinct case names")
    params = [case_parameters(s) for s in specs]
    for spec, p in zip(specs, params):
        if p.cells > max_cells:
            raise ParameterError("cells", p.cells, f"at most max_cells = {max_cells}",
                                 f"case {spec.name} would need about {p.cells * 1.25e-6:.3g} GB; "
                                 "raise the limit on cells (--max-cells, max_cells=) to run it")
        writes = p.periods / p.writeEvery
        if writes > max_writes:
            raise ParameterError("writes", f"{writes:.6g}", f"at most max_writes = {max_writes}",
                                 f"case {spec.name} writes every {p.writeEvery:g} of "
                                 f"{p.periods:g} periods; raise --max-writes to write more")
        samples = p.periods * p.samplesPerPeriod
        if samples > max_samples:
            raise ParameterError("samples", f"{samples:.6g}",
                                 f"at most max_samples = {max_samples}",
                                 f"case {spec.name} steps {p.samplesPerPeriod:g} times a period "
                                 f"for {p.periods:g} periods, each a row of every probe "
                                 "table; raise --max-samples to run it")
    return params


def check_seed(seed: Any) -> Seed | None:
    """``seed`` after checking it is a :class:`~pyanalysis.analysis.seeding.Seed` or None."""
    if seed is not None and not isinstance(seed, Seed):
        raise ParameterError("seed", seed, "a Seed (pyanalysis.analysis.seeding) or None")
    return seed


def plan_cases(varied: Mapping[str, Sequence[Any]], fixed: Mapping[str, Any] | None = None,
               seed: Seed | None = None, *, max_cases: int = MAX_CASES,
               max_cells: int = MAX_CELLS, max_writes: int = MAX_WRITES,
               max_samples: int = MAX_SAMPLES) -> list[CaseSpec]:
    """Every combination of the varied parameters, each with the fixed ones.

    Parameters
    ----------
    varied : mapping
        caseParameters name to its values; the first varies slowest.
    fixed : mapping, optional
        Entries set in every case.
    seed : Seed, optional
        The perturbation of every case.
    max_cases, max_cells, max_writes, max_samples : int
        Limits of the plan (see :func:`check_size`).

    Returns
    -------
    list of CaseSpec

    Raises
    ------
    ParameterError
        Before anything is written, if a parameter is both varied and fixed,
        if any case's parameters are out of range (checked against the
        template's values for the rest), or if the plan exceeds the limits.
    """
    check_seed(seed)
    for name, values in varied.items():
        if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, Iterable):
            raise ParameterError(name, values, "a list of values, e.g. [1.0, 1.1]")
    varied = {name: list(values) for name, values in varied.items()}
    fixed = dict(fixed or {})
    both = set(varied) & set(fixed)
    if both:
        name = sorted(both)[0]
        raise ParameterError(name, fixed[name], "either swept or set, not both")
    for name, values in varied.items():
        if not values:
            raise ParameterError(name, list(values), "one value or more")
    max_cases = check_integer("max_cases", max_cases, 1)
    if math.prod(len(v) for v in varied.values()) > max_cases:
        raise ParameterError("cases", math.prod(len(v) for v in varied.values()),
                             f"at most max_cases = {max_cases}",
                             "raise the limit on cases to run more")
    names = list(varied)
    specs = []
    for values in itertools.product(*(varied[n] for n in names)):
        point = dict(zip(names, values))
        specs.append(CaseSpec(case_name(point), point, fixed | point, seed))
    if len({s.name for s in specs}) != len(specs):
        raise ParameterError("values", list(varied.values()), "distinct values of each parameter")
    check_size(specs, max_cases, max_cells, max_writes, max_samples)
    return specs
