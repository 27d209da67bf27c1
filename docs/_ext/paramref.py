"""``{case-parameters}``: every entry of ``caseParameters``, its range, default and meaning.

The ranges are pyanalysis's own (:data:`pyanalysis.foam.parameters.RANGES`,
the one table that every case is checked against), the defaults and the
meanings the template's (``cases/template/caseParameters``, its value and
the comment beside it), so the page cannot drift from either.
"""

from __future__ import annotations

import math
import re

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective


def _allowed(r) -> str:  # a pyanalysis.foam.parameters.Range
    if r.kind == "choice":
        return " | ".join(r.choices)
    if r.kind == "switch":
        return "true | false"
    if r.kind == "integer":
        return f"integer {r.low:g} … {r.high:g}"
    low = "" if r.low == -math.inf else f"{r.low:g} {'≤' if r.low_inclusive else '<'} "
    high = "" if r.high == math.inf else f" {'≤' if r.high_inclusive else '<'} {r.high:g}"
    return f"{low}x{high}"


def _template_entries(text: str) -> dict[str, tuple[str, str]]:
    """Entry name -> (value, comment) from a flat caseParameters."""
    entries: dict[str, tuple[str, str]] = {}
    last = None
    for line in text.splitlines():
        m = re.match(r"^(\w+)\s+([^;]*);\s*(?://\s*(.*))?$", line)
        if m:
            last = m.group(1)
            entries[last] = (m.group(2).strip(), (m.group(3) or "").strip())
        elif last and (c := re.match(r"^\s{8,}//\s*(.*)$", line)):
            value, comment = entries[last]
            entries[last] = (value, f"{comment} {c.group(1).strip()}".strip())
        else:
            last = None
    return entries


class CaseParameters(SphinxDirective):
    has_content = False

    def run(self) -> list[nodes.Node]:
        from pyanalysis.foam.environment import TEMPLATE_DIR
        from pyanalysis.foam.parameters import RANGES

        path = TEMPLATE_DIR / "caseParameters"
        self.env.note_dependency(str(path))
        template = _template_entries(path.read_text())
        table = nodes.table()
        group = nodes.tgroup(cols=4)
        table += group
        for width in (14, 22, 12, 52):
            group += nodes.colspec(colwidth=width)
        head = nodes.thead()
        body = nodes.tbody()
        group += head
        group += body

        def row(cells: list[str], literal: tuple[bool, ...]) -> nodes.row:
            r = nodes.row()
            for text, code in zip(cells, literal):
                entry = nodes.entry()
                para = nodes.paragraph()
                para += nodes.literal(text=text) if code and text else nodes.Text(text)
                entry += para
                r += entry
            return r

        head += row(["entry", "allowed", "template", "meaning"], (False,) * 4)
        for name, allowed in RANGES.items():
            value, comment = template.get(name, ("", ""))
            body += row([name, _allowed(allowed), value, comment], (True, False, True, False))
        return [table]


def setup(app: Sphinx) -> dict[str, bool]:
    app.add_directive("case-parameters", CaseParameters)
    return {"parallel_read_safe": True}
