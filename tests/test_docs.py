"""The docs site: its build runs every gallery example, and a broken example fails it.

``.ci/run`` builds the site once and passes it here as ``UNDERACT_DOCS_HTML``;
without it the site is built into a temporary folder. Skipped locally without
Sphinx (the ``docs`` extra); under CI (``CI`` set) that is a failure.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("plot_*.py"))


def _require_sphinx() -> None:
    for module in ("sphinx", "sphinx_gallery", "myst_parser"):
        try:
            __import__(module)
        except ImportError:
            if os.environ.get("CI"):
                pytest.fail(f"{module} is required on CI (the docs extra)")
            pytest.skip(f"{module} not installed (pip install '.[docs]')")


def build(source: Path, out: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html",
                           str(source), str(out)], capture_output=True, text=True)


def copy_site(dest: Path) -> Path:
    """A fresh copy of the site's sources (no executed examples kept from an earlier build)."""
    shutil.copytree(ROOT / "docs", dest / "docs",
                    ignore=shutil.ignore_patterns("_build", "auto_examples", "sg_execution_times.rst"))
    shutil.copytree(ROOT / "examples", dest / "examples")
    shutil.copy(ROOT / "README.md", dest / "README.md")
    return dest / "docs"


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    given = os.environ.get("UNDERACT_DOCS_HTML")
    if given:
        return Path(given).resolve()
    _require_sphinx()
    tmp = tmp_path_factory.mktemp("site")
    out = tmp / "html"
    done = build(copy_site(tmp), out)
    assert done.returncode == 0, done.stdout + done.stderr
    return out


def test_there_are_examples_for_each_figure_and_workflow():
    names = {p.stem for p in EXAMPLES}
    assert {f"plot_fig{n}" for n in ("09", "10", "11", "12", "13", "14")} <= {n[:10] for n in names}
    assert {"plot_one_grasp", "plot_sweep", "plot_quality_measures", "plot_si_units"} <= names


@pytest.mark.parametrize("example", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_build_ran_every_example(site, example):
    """Each example's page holds what running it produced: a figure or printed output."""
    page = site / "auto_examples" / f"{example.stem}.html"
    assert page.exists(), f"{example.name} has no page"
    html = page.read_text()
    figures = list((site / "_images").glob(f"sphx_glr_{example.stem}_0*.png"))
    assert figures or "sphx-glr-script-out" in html, f"{example.name} shows no result"
    times = (site / "auto_examples" / "sg_execution_times.html").read_text()
    assert re.search(rf"{example.stem}\.py", times)


def test_site_has_the_readme_model_report_and_api(site):
    for page, text in (("readme.html", "One grasp"), ("model.html", "nomenclature"),
                       ("results/report.html", "Claims of Section 3"), ("api.html", "grasp_batch")):
        assert text.lower() in (site / page).read_text().lower(), page


def test_broken_example_fails_the_build(tmp_path):
    _require_sphinx()
    docs = tmp_path / "docs"
    docs.mkdir()
    shutil.copy(ROOT / "docs" / "conf.py", docs / "conf.py")
    (docs / "index.rst").write_text("Site\n====\n\n.. toctree::\n\n   auto_examples/index\n")
    examples = tmp_path / "examples"
    examples.mkdir()
    shutil.copy(ROOT / "examples" / "GALLERY_HEADER.rst", examples)
    (examples / "plot_broken.py").write_text('"""\nBroken\n======\n"""\n\nraise RuntimeError("this example is broken")\n')
    done = build(docs, tmp_path / "html")
    assert done.returncode != 0
    assert "this example is broken" in done.stdout + done.stderr


def test_site_starts_a_newcomer_and_loads_nothing_from_elsewhere(site):
    """A getting-started page first in the contents; no page loads a script, style sheet or
    image from another site (links to other sites are fine); the API's types link to
    NumPy, xarray and Matplotlib through the local inventories; no gallery thumbnail is
    sphinx-gallery's placeholder."""
    index = (site / "index.html").read_text()
    assert "getting-started.html" in index
    assert index.index("getting-started.html") < index.index("readme.html")
    tags = re.compile(r"<(script|img|link|iframe)\b[^>]*>", re.IGNORECASE)
    elsewhere = re.compile(r"\b(?:src|href)=[\"'](?:https?:)?//", re.IGNORECASE)
    for page in site.rglob("*.html"):
        for tag in tags.finditer(page.read_text()):
            loads = tag.group(1).lower() != "link" or re.search(r"rel=[\"'](?:stylesheet|preload|icon)",
                                                               tag.group(0))
            assert not (loads and elsewhere.search(tag.group(0))), (page.name, tag.group(0))
    api = (site / "api.html").read_text()
    for target in ("https://numpy.org/doc/stable/", "https://docs.xarray.dev/en/stable/",
                   "https://matplotlib.org/stable/"):
        assert f'href="{target}' in api, target
    import sphinx_gallery

    placeholder = (Path(sphinx_gallery.__file__).parent / "_static" / "no_image.png").read_bytes()
    thumbs = list(site.rglob("sphx_glr_*_thumb.png"))
    assert len(thumbs) >= len(EXAMPLES)
    assert not [t.name for t in thumbs if t.read_bytes() == placeholder]
