"""Sphinx configuration of the underact site: README, model, results, API reference, gallery.

Build with ``python -m sphinx -W -b html docs docs/_build/html`` (the ``docs``
extra); every script of ``examples/`` is run by sphinx-gallery, and a failing
example or any warning fails the build.
"""

from __future__ import annotations

import re
from pathlib import Path

from underact import __version__

project = "underact"
author = "underact developers"
release = version = __version__
copyright = "underact developers (MIT licence)"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.intersphinx",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip",
                    "auto_examples/*.json", "auto_examples/*.md5", "sg_execution_times.rst"]
myst_heading_anchors = 3

autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "description"
autodoc_member_order = "bysource"
napoleon_google_docstring = False
napoleon_numpy_docstring = True
# The docstrings describe each parameter in words after its name ("objects : shapes or
# radii ..."), which the Python domain reads as type names to link; a word that names
# several attributes (``radius``) is ambiguous, not an error.
suppress_warnings = ["ref.python"]

# Links to NumPy, xarray and Matplotlib from inventories kept in _inv/ (written by
# _inv/make_inventories.py): the site builds where the projects' own inventories cannot be
# downloaded, and no installed package ships one. The local file is the only location,
# so a build never reaches for the network.
intersphinx_mapping = {
    "numpy": ("https://numpy.org/doc/stable/", ("_inv/numpy.inv",)),
    "xarray": ("https://docs.xarray.dev/en/stable/", ("_inv/xarray.inv",)),
    "matplotlib": ("https://matplotlib.org/stable/", ("_inv/matplotlib.inv",)),
}
intersphinx_timeout = 1

sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    "plot_gallery": "True",
    # an example that draws no figure shows a grasp, not sphinx-gallery's placeholder
    "default_thumb_file": str(Path(__file__).parent / "img" / "any-hand.png"),
}

html_theme = "furo"
# No page loads anything from another site: no math is typeset (so no MathJax from its
# CDN), and the explorer is shown as a screenshot, not as an embedded Bokeh document.
html_static_path = ["_static"]
html_css_files = ["underact.css"]
html_title = f"underact {__version__}"

# The kernels' docstrings write absolute values as |x_c| and |F_Ru|, which
# reStructuredText reads as substitutions: define them as their own text.
rst_prolog = """
.. |x_c| replace:: \\|x_c\\|
.. |F_Ru| replace:: \\|F_Ru\\|
"""

#: docs/results keeps the report's PNG figures only; its links to the SVG
#: copies (written by ``underact reproduce`` beside the PNGs) are shown as text.
_REPORT = "results/report"


def _unlink_missing_svgs(app: object, docname: str, source: list[str]) -> None:
    if docname != _REPORT:
        return
    here = Path(__file__).parent / "results"
    source[0] = re.sub(r"\[([^\]]*)\]\(([^)]+\.svg)\)",
                       lambda m: m.group(0) if (here / m.group(2)).exists() else f"{m.group(1)} ({m.group(2)})",
                       source[0])


def _drop_cdn_scripts(app: object, docname: str, source: list[str]) -> None:
    """sphinx-gallery's table of computation times loads jQuery and DataTables from CDNs to
    sort itself: the site loads nothing from elsewhere, so the table stays a plain table."""
    if docname.endswith("sg_execution_times"):
        source[0] = re.sub(r"\n *\.\. raw:: html\n.*?(?=\n *\.\. list-table::)", "\n", source[0],
                           flags=re.DOTALL)


def setup(app: object) -> None:
    app.connect("source-read", _unlink_missing_svgs)  # type: ignore[attr-defined]
    app.connect("source-read", _drop_cdn_scripts)  # type: ignore[attr-defined]
