"""Sphinx configuration of the gear-fmu documentation site (MyST Markdown, autodoc, numpydoc via napoleon).

Build it offline from the repository's root with

    python3 -m sphinx -W -b html docs docs/_build/html

(``tests/test_docs.py`` builds it the same way, warnings as errors).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the packages from this checkout, installed or not

project = "gear-fmu"
author = "the gear-fmu developers"
copyright = "2026, the gear-fmu developers"  # noqa: A001 - Sphinx's name
release = "0.1.0"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "img/before-after"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 4  # links to sections: page.md#a-section-title

napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": False}

html_theme = "alabaster"
html_title = "gear-fmu"
html_static_path: list[str] = []


def _absolute_values(app, what, name, obj, options, lines):
    """Docstrings write |T| for an absolute value; reST would read a substitution: escape the bars."""
    import re

    for i, line in enumerate(lines):
        lines[i] = re.sub(r"(?<!\\)\|([^|\s][^|]*?)\|", r"\\|\1\\|", line)


def setup(app):
    app.connect("autodoc-process-docstring", _absolute_values)
