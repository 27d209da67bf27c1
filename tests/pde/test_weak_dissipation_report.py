"""The weak-dissipation benchmark's reading of its points: limits, signs and R_c.

Synthetic points whose exponents follow e(h, dt) = limit + C h^2 + D dt, so
that what the report must conclude is known exactly.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest


def _benchmark() -> ModuleType:
    path = Path(__file__).parents[2] / "benchmarks" / "weak_dissipation.py"
    spec = importlib.util.spec_from_file_location("weak_dissipation", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # a dataclass looks its module up there
    spec.loader.exec_module(module)
    return module


weak = _benchmark()


def point(R: float, nz: int, steps: int, exponent: float, gamma: float = 1.2) -> dict[str, Any]:
    return {"R": R, "gamma": gamma, "nz": nz, "steps": steps,
            "modes": [{"m": 1, "exponents": [exponent], "kinds": ["real positive"]}]}


def series(R: float, limit: float, cells: float = 4e-3, step: float | None = 0.5
           ) -> list[dict[str, Any]]:
    """Two cell counts at 6304 steps, second order in the cells; and, unless
    ``step`` is None, the finer cells at 3152 steps too, first order in the step."""
    def exponent(nz: int, steps: int) -> float:
        return limit + cells * (3168 / nz) ** 2 * 0.5 - (step or 0.0) * 1e-4 * 6304 / steps
    grids = [(3168, 6304), (6336, 6304)] + ([(6336, 3152)] if step is not None else [])
    return [point(R, nz, steps, exponent(nz, steps)) for nz, steps in grids]


def test_a_second_order_pair_bounds_its_limit_and_the_step_widens_it_upwards() -> None:
    (limit,) = weak.cells_limits(series(160.0, -5e-4))
    # At 6304 steps the step's error is -5e-5: the cells' band holds -5.5e-4, and
    # the measured halving (+5e-5) widens it upwards by d/(STEP_SHRINK - 1), to
    # hold the limit in both, -5e-4
    (cells_low, cells_high) = weak.limit_band(*(weak._m1(p) for p in series(160.0, -5e-4)[:2]),
                                              weak.ASYMPTOTIC_ORDERS)
    assert cells_low <= -5.5e-4 <= cells_high
    assert limit.low == cells_low
    assert limit.high == pytest.approx(cells_high + 5e-5 / (weak.STEP_SHRINK - 1))
    assert limit.low <= -5e-4 <= limit.high
    assert limit.step_checked and limit.sign == "decays"


@pytest.mark.parametrize("order", [1.0, 2.0])
def test_three_step_counts_bound_the_step_by_the_shrink_they_show(order: float) -> None:
    # The exponent rises by 4e-3 (6304/steps)^order with the step: run at 3152, 6304
    # and 12608 steps on the finer cells, the bound beyond 6304 is then exact
    records = [point(320.0, nz, steps, 1e-4 * (3168 / nz) ** 2 - 4e-3 * (6304 / steps) ** order)
               for nz, steps in [(3168, 6304), (6336, 6304), (6336, 3152), (6336, 12608)]]
    shift = weak._step_shift(records, 320.0, 1.2, 6336, 6304)
    assert shift == pytest.approx(4e-3)


def test_a_step_whose_halvings_do_not_shrink_bounds_nothing() -> None:
    records = [point(320.0, 6336, steps, value) for steps, value in
               [(3152, -3e-3), (6304, -2e-3), (12608, -1e-3)]] + [point(320.0, 3168, 6304, 0.0)]
    (limit,) = weak.cells_limits(records)
    assert limit.high == math.inf and limit.sign == "undecided"


def test_signs_need_the_step_checked_and_the_band_clear_of_zero() -> None:
    unchecked, near = (weak.cells_limits(s)[0] for s in
                       (series(160.0, -5e-4, step=None), series(200.0, 1e-5)))
    assert unchecked.sign == "decays in the cells, step unchecked"
    assert near.sign == "undecided"


def test_r_c_lies_between_the_largest_r_that_decays_and_the_smallest_that_grows() -> None:
    records = series(160.0, -6e-4) + series(200.0, 1e-5) + series(320.0, 1.5e-3)
    (line,) = weak.neutral_curve(weak.cells_limits(records))
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[0] == "1.2" and cells[1] == "160–320"
    estimate, low, high = (float(x) for x in cells[2].replace("(", "").replace(")", "")
                           .replace("–", " ").split())
    assert 160 < low < estimate < high < 320
    # The undecided R = 200 sits in the range; the decided ends are outside it
    assert low < 200 < high
    # the paper's theories' R_c beside it, far below (R_c about 5-9 at Gamma 1.2)
    assert float(cells[4]) == pytest.approx(5.48, abs=0.01)
    assert float(cells[5]) == pytest.approx(8.86, abs=0.01)


def test_no_crossing_is_claimed_where_no_r_grows() -> None:
    records = series(160.0, -6e-4) + series(320.0, -2e-4)
    (line,) = weak.neutral_curve(weak.cells_limits(records))
    assert "no crossing decided" in line
    assert not math.isnan(float(line.strip("|").split("|")[-1]))


def test_the_theories_r_c_is_found_beyond_r_160_as_the_drive_nears_1() -> None:
    # eq. 9's R_c at Gamma = 1.02 is about 243, past the search's old end (160)
    records = [dict(r, gamma=1.02) for r in series(160.0, -6e-4) + series(320.0, 1e-3)]
    (line,) = weak.neutral_curve(weak.cells_limits(records))
    averaged, floquet = (float(c) for c in line.strip("|").split("|")[-2:])
    assert 160 < floquet < 320
    assert averaged < floquet


def test_the_theories_have_no_r_c_where_their_bed_does_not_fly() -> None:
    records = [dict(r, gamma=1.0) for r in series(160.0, -6e-4) + series(320.0, 1e-3)]
    (line,) = weak.neutral_curve(weak.cells_limits(records))
    assert line.strip("|").split("|")[-2:] == [" no flight ", " no flight "]
    assert "| 1 | 160–320 |" in line


def test_a_theory_that_does_not_grow_in_the_range_searched_says_so() -> None:
    # just above Gamma = 1 the flight is so short that eq. 9 grows nowhere below R = 1e4
    records = [dict(r, gamma=1.0001) for r in series(160.0, -6e-4) + series(320.0, 1e-3)]
    (line,) = weak.neutral_curve(weak.cells_limits(records))
    assert line.strip("|").split("|")[-1] == f" > {weak.THEORY_R_MAX:g} "


def test_the_report_draws_the_plane_of_signs_and_r_c(tmp_path: Path) -> None:
    costs = {"state_s": 1.0, "periods": 9, "modes_s": 1.0, "maxrss_GB": 1.0}
    records = [dict(r, **costs) for r in series(160.0, -6e-4) + series(320.0, 1.5e-3)]
    weak.write_report(tmp_path, records)
    assert (tmp_path / "weak.png").stat().st_size > 0
    assert "| 1.2 | 160–320 |" in (tmp_path / "weak.md").read_text()


def test_a_saved_record_replaces_its_grid_and_keeps_the_others(tmp_path: Path) -> None:
    path = tmp_path / "records.json"
    for nz, exponent in [(6336, 1e-4), (3168, 2e-4), (6336, 3e-4)]:
        weak.save_record(path, point(320.0, nz, 6304, exponent))
    records = weak.read_records(path)
    assert [(r["nz"], weak._m1(r)) for r in records] == [(3168, 2e-4), (6336, 3e-4)]


def test_the_kept_records_hold_every_default_point() -> None:
    records = weak.read_records(weak.RECORDS)
    grids = {(r["R"], r["gamma"], r["nz"], r["steps"]): [m["m"] for m in r["modes"]]
             for r in records}
    assert {(R, gamma, nz, steps): list(modes) for R, gamma, nz, steps, modes
            in weak.DEFAULT_POINTS} == grids


def test_the_docs_print_the_tables_the_kept_records_give() -> None:
    doc = weak.DOCS.read_text()
    assert weak.paste_tables(doc, weak.report_tables(weak.read_records(weak.RECORDS))) == doc


def test_pasting_replaces_the_report_tables_and_keeps_the_others() -> None:
    doc = ("# x\n\n## Weak dissipation\n\n| a | b |\n| --- | --- |\n| 1 | 2 |\n\ntext\n\n"
           "| kept | c |\n| --- | --- |\n| 3 | 4 |\n\n## Tall boxes\n\n| a | b |\n| 9 | 9 |\n")
    pasted = weak.paste_tables(doc, ["| a | b |\n| --- | --- |\n| 5 | 6 |\n| 7 | 8 |"])
    assert pasted == doc.replace("| 1 | 2 |", "| 5 | 6 |\n| 7 | 8 |", 1)
    with pytest.raises(ValueError, match="not each of"):
        weak.paste_tables(doc, ["| missing |\n| --- |"])


def test_negative_numbers_are_set_with_the_minus_sign_and_exponents_are_not() -> None:
    assert weak._typeset("| -0.5 | +0.1 | 1e-09 | --- | (-2) |") == \
        "| \u22120.5 | +0.1 | 1e-09 | --- | (\u22122) |"


def test_a_recorded_point_gets_the_modes_it_lacks_and_keeps_the_rest(tmp_path: Path) -> None:
    # A coarse grid of a dissipative bed: seconds, and the record's bookkeeping is the test
    first = weak.run_point(tmp_path, [], 5.0, 1.2, 48, 48, (1,), 1e9)
    kept = dict(first["modes"][0])
    second = weak.run_point(tmp_path, [first], 5.0, 1.2, 48, 48, (1, 2), 1e9)
    assert [m["m"] for m in second["modes"]] == [1, 2]
    assert second["modes"][0] == kept
    assert second["modes_s"] == pytest.approx(kept["s"] + second["modes"][1]["s"])
    assert weak.run_point(tmp_path, [second], 5.0, 1.2, 48, 48, (2,), 1e9) is second


def test_the_table_names_a_state_tolerance_only_where_it_is_not_the_default() -> None:
    assert weak._looser({"tolerance": 1e-5}) == ", to 1e-05"
    assert weak._looser({"tolerance": weak.SETTLED}) == weak._looser({}) == ""


def test_a_second_mode_gets_its_own_band_from_the_pairs_that_ran_it() -> None:
    records = series(240.0, 4e-4)
    for r, value in zip(records[:2], (-1e-3, -3e-3)):
        r["modes"].append({"m": 2, "exponents": [value], "kinds": ["real positive"]})
    (limit,) = weak.cells_limits(records, m=2)
    assert limit.m == 2 and limit.grids == ((3168, 6304), (6336, 6304))
    assert (limit.low, limit.high) == weak.limit_band(-1e-3, -3e-3, weak.ASYMPTOTIC_ORDERS)
    # the step was halved for m = 1 only
    assert limit.sign == "decays in the cells, step unchecked"


def _with_mode(records: list[dict[str, Any]], m: int, values: list[float]) -> list[dict[str, Any]]:
    for r, value in zip(records, values):
        r["modes"].append({"m": m, "exponents": [value], "kinds": ["complex"]})
    return records


def test_a_higher_mode_that_grows_sets_the_onset_and_names_it() -> None:
    # m = 1 decays at R = 200; m = 2, refined on all three grids, grows there
    records = series(160.0, -6e-4) + _with_mode(series(200.0, -1e-4), 2, [3e-3, 2e-3, 2e-3])
    limits = weak.cells_limits(records) + weak.cells_limits(records, m=2)
    (low, _), (high, modes) = weak.leading(limits)
    assert (low.m, low.sign) == (1, "decays")
    assert (high.m, high.sign, modes) == (2, "grows", (1, 2))
    (line,) = weak.neutral_curve(limits)
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[1] == "160–200" and cells[3] == "m = 2, complex"


def test_the_largest_exponent_decays_only_where_every_mode_s_step_was_checked() -> None:
    records = _with_mode(series(320.0, -4e-3), 3, [-1e-3, -2e-3])
    limits = weak.cells_limits(records) + weak.cells_limits(records, m=3)
    ((largest, modes),) = weak.leading(limits)
    assert largest.sign == "decays in the cells, step unchecked" and modes == (1, 3)
    assert largest.m == 3 and largest.high == max(c.high for c in limits)
    (line,) = weak.neutral_curve(limits)
    assert "320: decays in the cells, step unchecked (m = 1, 3)" in line
