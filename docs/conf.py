"""Sphinx configuration of the vibratedBed documentation.

Built by ``./Alltest`` with warnings as errors::

    .venv/bin/sphinx-build -W -q -b html docs build/docs

The API pages come from the package's numpydoc docstrings (autodoc, numpydoc);
the command-line reference from the parser itself (``_ext/cliref.py``), so
that neither can drift from the code.
"""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).parent / "_ext"))

import pyanalysis  # noqa: E402

project = "vibratedBed"
author = "The vibratedBed developers"
copyright = "the vibratedBed developers; GPL-3.0-or-later"
release = version = pyanalysis.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
    "cliref",
    "paramref",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build"]
myst_heading_anchors = 3
# The docstrings' own cross-references are plain text where Sphinx has no target
numpydoc_show_class_members = False
numpydoc_xref_param_type = False
autodoc_member_order = "bysource"
autodoc_typehints = "none"
autodoc_default_options = {"members": True, "show-inheritance": False}
# Importing the package needs neither OpenFOAM nor a display
autodoc_mock_imports: list[str] = []
nitpicky = False
html_theme = "alabaster"
html_theme_options = {"description": "granular convection in a vibrated bed", "fixed_sidebar": True}
html_static_path: list[str] = []
