"""Figure functions: they draw what the data says and return inspectable handles."""

from __future__ import annotations

import io

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr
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


def test_every_title_names_the_mechanics(small_sweep, small_quality):
    """The force map, the quality figures and the gallery say which mechanics computed them
    (a file without the attribute was the paper's chain), and the contact law when the
    data's attributes name one."""
    from underact.figures import model_name

    engine = small_sweep.assign_attrs(mechanics="contacts")
    assert force_map(engine, title="Fig. 9").texts[0].get_text() == "Fig. 9 (contact engine, skin contact law)"
    unnamed = engine.copy()
    unnamed.attrs.pop("contact_law", None)
    assert force_map(unnamed, title="Fig. 9").texts[0].get_text() == "Fig. 9 (contact engine)"
    chain = small_sweep.copy()
    chain.attrs.pop("mechanics", None)
    assert force_map(chain).texts[0].get_text() == "paper's chain"
    lawful = small_quality.assign_attrs(mechanics="contacts", contact_law="coulomb")
    fig10 = qfig.figure10(lawful, r=0.5, sigma=1.5)
    assert fig10.texts[0].get_text().endswith("(contact engine, coulomb contact law)")
    ax = qfig.figure12(figure12_curves(lawful, 0.1), radii=[0.1])
    assert ax.get_title().endswith("(contact engine, coulomb contact law)")
    fig13 = qfig.figure13({"a": lawful, "b": lawful}, r=0.5, sigma=0.5)
    assert fig13.texts[0].get_text().endswith("(contact engine, coulomb contact law)")
    grasps = [simulate(HandDesign(), GraspObject(0.5, 0.1), mechanics="paper")]
    assert gallery(grasps, title="g").texts[0].get_text() == "g (paper's chain)"
    assert model_name({"mechanics": "contacts"}) == "contact engine"


def test_force_map_panels_share_the_y_scale(small_sweep):
    """One y range for every radius (the largest panel's), tick labels on the first panel
    only; with ``sharey=False`` each its own, and the titles say so."""
    fig = force_map(small_sweep)
    panels = fig.axes[:2]
    assert panels[0].get_ylim() == panels[1].get_ylim()
    fig.canvas.draw()
    assert not [t for t in panels[1].get_yticklabels() if t.get_visible() and t.get_text()]
    assert [t for t in panels[0].get_yticklabels() if t.get_visible() and t.get_text()]
    own = force_map(small_sweep, sharey=False)
    assert all(ax.get_title().endswith("(own y scale)") for ax in own.axes[:2])


def test_figure10_force_quality_is_on_a_log_scale(small_quality):
    """Panel (a)'s levels are evenly spaced in the logarithm over its positive values, its
    colour bar logarithmic; panel (b) keeps linear levels."""
    fig = qfig.figure10(small_quality, r=0.5, sigma=1.5)
    force_levels = np.asarray(fig.axes[0].collections[0].levels)
    ratios = force_levels[1:] / force_levels[:-1]
    assert np.allclose(ratios, ratios[0]) and ratios[0] > 1
    range_levels = np.asarray(fig.axes[1].collections[0].levels)
    assert np.allclose(np.diff(range_levels), np.diff(range_levels)[0])
    q = small_quality["Q_FRu"].sel(r=0.5, sigma=1.5).values
    positive = q[np.isfinite(q) & (q > 0)]
    assert force_levels[0] == pytest.approx(positive.min()) and force_levels[-1] == pytest.approx(positive.max())


def test_figure13_panels_share_one_colour_scale(small_quality):
    """Both scenarios' panels have the same levels, spanning the values of both."""
    other = small_quality.copy()
    other["Q"] = small_quality["Q"] * 2
    fig = qfig.figure13({"a": small_quality, "b": other}, r=0.5, sigma=0.5)
    first, second = (np.asarray(ax.collections[0].levels) for ax in fig.axes[:2])
    assert np.array_equal(first, second)
    both = np.concatenate([small_quality["Q"].sel(r=0.5, sigma=0.5).values.ravel(),
                           other["Q"].sel(r=0.5, sigma=0.5).values.ravel()])
    assert first[-1] == pytest.approx(np.nanmax(both))


def test_figure12_legend_is_outside_the_curves(small_quality):
    """The legend sits right of the axes: no curve passes under it."""
    ax = qfig.figure12(figure12_curves(small_quality, 0.1), radii=[0.1, 0.5])
    fig = ax.figure
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    assert legend.x0 >= ax.get_window_extent().x1


def test_optimum_star_is_not_clipped(small_quality):
    """The star at the optimum is drawn whole even on the axes' edge."""
    ax = qfig.quality_panel(small_quality["Q"].sel(r=0.1, sigma=1.5))
    assert ax.collections[-1].get_clip_on() is False


def _peaked(at: float) -> xr.DataArray:
    """A quality field over torque ratio 0.5..3 and target 0..0.4 peaking at ``at``, x_t = 0."""
    tr = np.round(np.arange(1, 7) * 0.5, 10)
    xt = np.array([0.0, 0.2, 0.4])
    z = np.exp(-((tr[:, None] - at) ** 2)) * np.exp(-xt[None, :])
    return xr.DataArray(z, dims=("torque_ratio", "x_t"), coords={"torque_ratio": tr, "x_t": xt})


def _texts(ax) -> str:
    return " ".join(t.get_text() for t in ax.texts)


def test_an_optimum_on_the_grid_bound_is_noted_in_its_panel():
    """A maximum at the largest (or smallest) torque ratio gets a note naming the bound; one
    inside the grid, or at the centre target x_t = 0 (the design space's own edge), does not."""
    ax = qfig.quality_panel(_peaked(5.0))
    assert "optimum on the grid's bound" in _texts(ax) and "= 3" in _texts(ax)
    ax = qfig.quality_panel(_peaked(0.0))
    assert "optimum on the grid's bound" in _texts(ax) and "= 0.5" in _texts(ax)
    assert _texts(qfig.quality_panel(_peaked(1.5))) == ""
    plt.close("all")


def test_figure12_marks_the_curves_that_peak_on_the_bound():
    """A size whose normalised curve peaks at the last torque ratio is labelled so, and a
    note beside the legend says the optimum may lie beyond; interior peaks are not."""
    tr = np.round(np.arange(1, 7) * 0.5, 10)
    curve = np.stack([np.exp(-((tr - 1.5) ** 2)), tr / tr[-1]])
    curves = xr.Dataset({"normalised": (("r", "torque_ratio"), curve / curve.max(axis=1, keepdims=True)),
                         "mean": ("torque_ratio", curve.mean(axis=0)),
                         "minimum": ("torque_ratio", curve.min(axis=0))},
                        coords={"r": [0.1, 0.9], "torque_ratio": tr}, attrs={"sigma": 0.1})
    ax = qfig.figure12(curves, radii=[0.1, 0.9])
    labels = ax.get_legend_handles_labels()[1]
    assert labels[0] == "r/l = 0.1" and labels[1] == "r/l = 0.9 (max on bound)"
    assert "3" in _texts(ax) and "may lie beyond" in _texts(ax)
    plt.close("all")


def test_outcome_row_colours_every_cell_by_its_outcome(small_sweep):
    """``outcomes=True`` adds one panel per radius whose cells hold the outcome codes, in the
    colour of :data:`OUTCOME_COLOURS`, and a legend naming exactly the outcomes present."""
    from underact.figures.maps import OUTCOME_COLOURS, outcome_label

    fig = force_map(small_sweep, outcomes=True, sharey=False)
    radii = small_sweep["r"].values
    panels = fig.axes[len(radii):2 * len(radii)]
    for ax, r in zip(panels, radii, strict=True):
        mesh = ax.collections[0]
        code = small_sweep["outcome"].sel(r=r).transpose("x_c", "torque_ratio").values
        shown = np.asarray(mesh.get_array()).reshape(-1, code.shape[1])
        assert np.array_equal(shown, code[:shown.shape[0]])
        for value in np.unique(shown):
            assert np.allclose(mesh.cmap(mesh.norm(value)), to_rgba(OUTCOME_COLOURS[Outcome(int(value))]))
    present = {outcome_label(Outcome(int(c))) for c in np.unique(small_sweep["outcome"].values)}
    legend = next(lg for lg in fig.legends if lg.get_title().get_text().startswith("outcome"))
    assert {t.get_text() for t in legend.get_texts()} == present
    plt.close(fig)


def test_a_flat_field_has_no_optimum_star_and_no_bound_note():
    """Q = 0 everywhere (no grasp range at any torque ratio) has no optimum: no star at the
    first grid point, no bound note, and the panel says there is none."""
    flat = _peaked(1.5) * 0.0
    ax = qfig.quality_panel(flat)
    assert len(ax.collections) == 1  # the contour set only, no star
    assert "no optimum" in _texts(ax) and "bound" not in _texts(ax)
    plt.close("all")
