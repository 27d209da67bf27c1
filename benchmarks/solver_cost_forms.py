"""Cost of the two equation forms side by side: the convection scene at a fixed step.

The velocity form (the default) against the momentum form on the same build:
callgrind instruction counts per cell-step, from the difference of a 30- and
a 10-step run (start-up drops out; repeatable under load), at 64 x 64 with
the step of ``solver_cost.py``.

Run:  .venv/bin/python benchmarks/solver_cost_forms.py [--out runs/solver_cost_forms]
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from solver_cost import instructions_per_cell_step

CELLS_PER_SIDE = 64
STEP = 0.2 * 10 / CELLS_PER_SIDE  # as solver_cost.py: flow Courant 0.2 at the lid
FORMS = ("velocity", "momentum")


def cost_of_form(out: Path, form: str) -> float:
    """The scene's instructions per cell-step in equation form ``form``."""
    def set_form(case: Path) -> None:
        entries = case / "caseParameters"
        entries.write_text(re.sub(r"^equationForm\s+\w+;", f"equationForm {form};",
                                  entries.read_text(), flags=re.M))
    return instructions_per_cell_step(out, f"scene_{form}", "vibratedBedFoam scene",
                                      CELLS_PER_SIDE, STEP, set_form)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/solver_cost_forms"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    cost = {form: cost_of_form(args.out, form) for form in FORMS}
    for form in FORMS:
        print(f"{form}: {cost[form]:.0f} instructions per cell-step")
    print(f"velocity / momentum: {cost['velocity'] / cost['momentum']:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
