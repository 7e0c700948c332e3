"""Sphinx configuration: the user guide and the design notes (Markdown, MyST), the command
reference from the click commands (sphinx-click), the API reference from the docstrings
(autodoc + numpydoc). ``python -m sphinx -W -b html docs docs/_build`` builds it; a test
does, with warnings as errors."""

project = "catchplan"
author = "the catchplan developers"
copyright = "2026, the catchplan developers"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx_click",
    "numpydoc",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build"]
myst_heading_anchors = 3
numpydoc_show_class_members = False
numpydoc_validation_checks: set[str] = set()
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False}
autodoc_typehints = "none"
suppress_warnings = ["myst.header"]
html_theme = "alabaster"
