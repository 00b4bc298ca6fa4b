"""Write the intersphinx inventories of NumPy, xarray and Matplotlib that the site links to.

The site is built where the projects' own inventories cannot be downloaded (the build
must not need the network), and none of the installed packages ships one. So this
script writes a small inventory of each, of the objects underact's documentation
names (its signatures and docstrings), each with its page on the project's stable
documentation; ``conf.py`` reads them from this folder::

    python docs/_inv/make_inventories.py

Add an object here when a docstring names one not listed (an unlisted name is shown
as plain text, not as an error).
"""

from __future__ import annotations

import zlib
from pathlib import Path

#: Project -> (its name and version line, the base URL, its objects: name -> (role, page)).
PROJECTS: dict[str, tuple[str, str, dict[str, tuple[str, str]]]] = {
    "numpy": ("NumPy", "https://numpy.org/doc/stable/", {
        "numpy.ndarray": ("class", "reference/generated/numpy.ndarray.html"),
        "numpy.dtype": ("class", "reference/generated/numpy.dtype.html"),
        "numpy.typing.ArrayLike": ("data", "reference/typing.html"),
        "numpy.typing.NDArray": ("data", "reference/typing.html"),
        "numpy.nan": ("data", "reference/constants.html"),
        "numpy.linspace": ("function", "reference/generated/numpy.linspace.html"),
        "numpy.random.Generator": ("class", "reference/random/generator.html"),
    }),
    "xarray": ("xarray", "https://docs.xarray.dev/en/stable/", {
        "xarray.Dataset": ("class", "generated/xarray.Dataset.html"),
        "xarray.DataArray": ("class", "generated/xarray.DataArray.html"),
        "xarray.apply_ufunc": ("function", "generated/xarray.apply_ufunc.html"),
        "xarray.open_dataset": ("function", "generated/xarray.open_dataset.html"),
        "xarray.open_zarr": ("function", "generated/xarray.open_zarr.html"),
        "xarray.Dataset.to_zarr": ("method", "generated/xarray.Dataset.to_zarr.html"),
        "xarray.Dataset.to_netcdf": ("method", "generated/xarray.Dataset.to_netcdf.html"),
        "xarray.Dataset.sel": ("method", "generated/xarray.Dataset.sel.html"),
    }),
    "matplotlib": ("Matplotlib", "https://matplotlib.org/stable/", {
        "matplotlib.figure.Figure": ("class", "api/_as_gen/matplotlib.figure.Figure.html"),
        "matplotlib.axes.Axes": ("class", "api/_as_gen/matplotlib.axes.Axes.html"),
        "matplotlib.artist.Artist": ("class", "api/_as_gen/matplotlib.artist.Artist.html"),
        "matplotlib.legend.Legend": ("class", "api/legend_api.html"),
        "matplotlib.colors.Normalize": ("class", "api/_as_gen/matplotlib.colors.Normalize.html"),
        "matplotlib.colors.LogNorm": ("class", "api/_as_gen/matplotlib.colors.LogNorm.html"),
        "matplotlib.pyplot.subplots": ("function", "api/_as_gen/matplotlib.pyplot.subplots.html"),
    }),
}


def inventory(name: str, version: str, objects: dict[str, tuple[str, str]]) -> bytes:
    """An objects.inv (Sphinx inventory version 2) of ``objects``: each its role in the
    Python domain and its page, the anchor the object's full name."""
    header = (f"# Sphinx inventory version 2\n# Project: {name}\n# Version: {version}\n"
              "# The remainder of this file is compressed using zlib.\n").encode()
    lines = "".join(f"{obj} py:{role} 1 {page}#{obj} -\n" for obj, (role, page) in sorted(objects.items()))
    return header + zlib.compress(lines.encode())


def main() -> None:
    here = Path(__file__).parent
    for key, (name, _, objects) in PROJECTS.items():
        (here / f"{key}.inv").write_bytes(inventory(name, "stable", objects))


if __name__ == "__main__":
    main()
