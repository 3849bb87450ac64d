"""Sphinx configuration of the fem-impact documentation site.

    pip install ".[docs]"
    sphinx-build -W --keep-going -b html docs docs/_build/html

Sphinx with MyST: the pages are the Markdown files of docs/, readable on their own; the
scene-file and command-line references are generated from the code at build time
(docs/_ext/femdocs.py); the API reference comes from the docstrings (autodoc, napoleon).
Warnings are errors in CI, and MyST's reference checks make a broken internal link or
anchor a warning. External links are never fetched.
"""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(HERE.parent))          # the source checkout's fem_impact

import fem_impact  # noqa: E402

project = "fem-impact"
author = "fem-impact developers"
copyright = "fem-impact developers, BSD-3-Clause"
release = version = fem_impact.__version__

extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "femdocs"]
source_suffix = {".md": "markdown"}
root_doc = "index"
# README.md is the folder's index for readers of the repository; the site's root
# (index.md) includes it. _build is the output; figures are included by the pages.
exclude_patterns = ["_build", "README.md", "figures"]

myst_enable_extensions = ["dollarmath", "deflist"]
myst_heading_anchors = 3            # `model.md#4-contact` and the like, as on GitHub
suppress_warnings = []
nitpicky = False

autodoc_default_options = {"members": False}
autodoc_typehints = "description"
napoleon_google_docstring = True
napoleon_numpy_docstring = True

html_theme = "alabaster"
html_title = f"fem-impact {release}"
html_static_path = []
html_theme_options = {"description": "coefficient of restitution of impacts on slender "
                                     "elastic bodies", "fixed_sidebar": True}
