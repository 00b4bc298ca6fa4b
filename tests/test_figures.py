"""Figure functions: they draw what the data says and return inspectable handles."""

from __future__ import annotations

import io

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from PIL import Image

from underact.core.outcomes import Outcome
from underact.design import GraspObject, HandDesign
from underact.figures import STYLE, panel_figure, save_figure
from underact.figures import quality as qfig
from underact.figures.gallery import gallery
from underact.figures.maps import force_map, force_panel
from underact.quality import figure12_curves, quality
from underact.simulate import simulate
from underact.sweep import sweep

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def small_sweep():
    return sweep([0.1, 0.5], np.round(np.arange(0, 41) * 0.025, 10), [0.3, 0.6, 1.0, 1.5, 2.0],
                 jobs=1, progress=False)


@pytest.fixture(scope="module")
def small_quality(small_sweep):
    return quality(small_sweep, x_t=[0.0, 0.2, 0.4])


def test_force_panel_colours_success_and_limit_cells(small_sweep):
    ds = small_sweep.sel(r=0.5)
    ax = force_panel(ds)
    in_limit, limited = ax.collections[:2]
    code = ds["outcome"].transpose("x_c", "torque_ratio").values
    # The meshes hold the rows up to two beyond the y range; every grasp of either outcome is
    # among them.
    rows = in_limit.get_coordinates().shape[0] - 1
    top = ax.get_ylim()[1]
    assert rows == min(code.shape[0], int(np.sum(ds["x_c"].values <= top)) + 2)
    assert rows < code.shape[0]  # this case leaves rows out
    assert not np.isin(code[rows:], [Outcome.SUCCESS, Outcome.FORCE_LIMIT]).any()
    # The cells kept have the lower edges they have in the whole grid; the last of them
    # starts above the y range, so the cells left out are out of view.
    whole = plt.figure().subplots().pcolormesh(ds["torque_ratio"].values, ds["x_c"].values,
                                                np.zeros(code.shape), shading="nearest")
    edges = in_limit.get_coordinates()[:rows, 0, 1]
    assert np.array_equal(edges, whole.get_coordinates()[:rows, 0, 1])
    assert edges[-1] >= top
    # Unmasked cells of each mesh are exactly the grasps of that outcome.
    shape = (rows, code.shape[1])
    assert np.array_equal(~np.ma.getmaskarray(in_limit.get_array()).reshape(shape),
                          code[:rows] == Outcome.SUCCESS)
    assert np.array_equal(~np.ma.getmaskarray(limited.get_array()).reshape(shape),
                          code[:rows] == Outcome.FORCE_LIMIT)
    assert limited.cmap(0.0) == to_rgba("black")
    assert ax.patches[0].get_hatch()  # unsuccessful background is hatched
    assert ax.get_ylim()[1] <= float(ds["x_c"][-1])


def test_force_map_shares_one_colour_scale(small_sweep):
    fig = force_map(small_sweep, title="t")
    panels = fig.axes[:2]
    norms = {(ax.collections[0].norm.vmin, ax.collections[0].norm.vmax) for ax in panels}
    assert norms == {(0.0, small_sweep.attrs["force_limit"])}
    assert len(fig.axes) == 3  # two panels and one colour bar
    assert [ax.get_title() for ax in panels] == ["r/l = 0.1", "r/l = 0.5"]


def test_quality_panel_stars_the_optimum(small_quality):
    q = small_quality["Q"].sel(r=0.1, sigma=1.5)
    ax = qfig.quality_panel(q)
    star = ax.collections[-1].get_offsets()[0]
    best = q.where(q == q.max(), drop=True)
    assert star[0] == pytest.approx(float(best["torque_ratio"][0]))
    assert star[1] == pytest.approx(float(best["x_t"][0]))


def test_quality_panel_flat_field_still_draws(small_quality):
    flat = small_quality["Q"].sel(r=0.1, sigma=1.5) * 0 + 2.0
    ax = qfig.quality_panel(flat, optimum=None)
    assert ax.collections  # one band, no error


def test_figure10_and_13_panels(small_quality):
    fig = qfig.figure10(small_quality, r=0.5, sigma=1.5)
    assert "force quality" in fig.axes[0].get_title()
    assert "range quality" in fig.axes[1].get_title()
    fig = qfig.figure13({"a": small_quality, "b": small_quality}, r=0.5, sigma=0.5)
    assert [ax.get_title() for ax in fig.axes] == ["a", "b"]


def test_figure11_grid_has_an_average_row(small_quality):
    fig = qfig.figure11(small_quality, radii=[0.1, 0.5], sigmas=[1.5, 0.1])
    titles = [ax.get_title() for ax in fig.axes]
    assert len(titles) == 6
    assert titles[-1] == "normalised average, σ/l = 0.1"


def test_figure12_line_styles(small_quality):
    ax = qfig.figure12(figure12_curves(small_quality, 0.1), radii=[0.1, 0.5])
    styles = [line.get_linestyle() for line in ax.lines]
    assert styles == ["-", "-", ":", "--"]  # sizes solid, mean dotted, minimum dashed
    mean = figure12_curves(small_quality, 0.1)["mean"].values
    assert np.allclose(ax.lines[2].get_ydata(), mean)


def test_gallery_one_panel_per_grasp():
    results = [simulate(HandDesign(torque_ratio=tr), GraspObject(0.5, 0.1)) for tr in (0.5, 2.0)]
    fig = gallery(results, title="g")
    assert len(fig.axes) == 2
    assert results[0].outcome.name.lower().replace("_", " ") in fig.axes[0].get_title()


def test_panel_figure_sizes_in_inches():
    fig, axes = panel_figure(2, 3, (2.0, 1.0), margins=(1.0, 1.0, 1.0, 1.0), gaps=(0.5, 0.5))
    assert axes.shape == (2, 3)
    assert fig.get_size_inches() == pytest.approx((2 + 6 + 1, 2 + 2 + 0.5))


def test_save_figure_writes_png_and_svg(tmp_path):
    fig, axes = panel_figure(1, 1, (2.0, 2.0))
    axes[0, 0].plot([0, 1], [0, 1])
    paths = save_figure(fig, tmp_path / "sub", "x")
    assert [p.name for p in paths] == ["x.png", "x.svg"]
    assert paths[0].read_bytes().startswith(PNG_SIGNATURE)
    assert b"<svg" in paths[1].read_bytes()
    assert isinstance(fig, Figure)


def test_saved_png_has_the_pixels_and_metadata_of_the_default_compression(tmp_path):
    fig, axes = panel_figure(1, 1, (2.0, 2.0))
    axes[0, 0].plot([0, 1], [0, 1])
    axes[0, 0].set_title(r"$x_c$ and τᵣ")
    png = save_figure(fig, tmp_path, "x", formats=("png",))[0]
    default = io.BytesIO()
    with matplotlib.rc_context(STYLE):
        fig.savefig(default, format="png")
    saved, expected = Image.open(png), Image.open(default)
    assert np.array_equal(np.asarray(saved.convert("RGBA")), np.asarray(expected.convert("RGBA")))
    assert saved.info["Title"] == "x" and "underact" in saved.info["Software"]
