"""Sphinx configuration of the API reference, built from the docstrings.

Build it from the repository root with ``python3 -m sphinx -b html docs/api docs/api/_build``;
CI builds it with warnings as errors (``-W --keep-going``, tests/test_docs.py).
"""
import os
import re
import sys

# the packages live at the repository root (also importable when installed editable)
sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))

project = "granukin"
author = "granukin contributors"
copyright = "granukin contributors"

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.viewcode"]

# public names only: autodoc skips names starting with "_" and private modules are not listed;
# a package with __all__ documents exactly those names
autodoc_default_options = {"members": True, "member-order": "bysource"}
autodoc_typehints = "description"

# the docstrings are numpydoc style (Parameters / Returns sections)
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_ivar = True

exclude_patterns = ["_build"]
# primes stay primes (beta', g''), quotes stay straight, as in the docstrings
smartquotes = False
html_theme = "alabaster"
html_title = "granukin API reference"


# The docstrings write absolute values and norms in plain text, |u|, <|v|^2>, sup|g'|, which
# reST would read as substitution references (|name|); none is meant as one. So a bar is made
# literal (escaped) everywhere except in ``inline literals`` and literal blocks (after "::"),
# where reST shows text as it is. Nothing else in a docstring is changed.
_LITERAL = re.compile(r"(``.+?``)")


def _escape_bars(line):
    parts = _LITERAL.split(line)
    return "".join(part if i % 2 else part.replace("|", r"\|") for i, part in enumerate(parts))


def literal_bars(app, what, name, obj, options, lines):
    block = None  # indent of the paragraph that opened a literal block, while in one
    for i, line in enumerate(lines):
        indent = len(line) - len(line.lstrip())
        if block is not None:
            if not line.strip() or indent > block:
                continue
            block = None
        lines[i] = _escape_bars(line)
        if line.rstrip().endswith("::"):
            block = indent


def setup(app):
    app.connect("autodoc-process-docstring", literal_bars)
