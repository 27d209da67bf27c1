"""``{cli-reference}``: every command of ``python -m pyanalysis`` with its ``--help``.

The help texts come from :func:`pyanalysis.cli.build_parser`, so the page
lists every option with its default exactly as the command line has it.
"""

from __future__ import annotations

import argparse
import os

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective


def _commands(parser: argparse.ArgumentParser, path: list[str]):
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(sub, [*path, name])


class CliReference(SphinxDirective):
    has_content = False

    def run(self) -> list[nodes.Node]:
        from pyanalysis.cli import build_parser

        os.environ["COLUMNS"] = "100"
        sections: list[nodes.Node] = []
        for path, parser in _commands(build_parser(), ["pyanalysis"]):
            title = " ".join(path)
            section = nodes.section(ids=[nodes.make_id(title)])
            section += nodes.title(text=title)
            section += nodes.literal_block(text=parser.format_help().rstrip())
            sections.append(section)
        return sections


def setup(app: Sphinx) -> dict[str, bool]:
    app.add_directive("cli-reference", CliReference)
    return {"parallel_read_safe": True}
