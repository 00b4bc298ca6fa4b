"""The explorer's page: Bokeh widgets and plots, redrawn on the server at each control change.

:class:`Explorer` builds the page into a Bokeh document. Every control change
runs :meth:`Explorer.update`: validate the controls, simulate the grasp
(:func:`underact.explore.model.run_grasp`), fetch the force map (cached) and
refresh the plots' data sources. The grasp is drawn from
:func:`underact.figures.grasp.grasp_scene`, the same numbers as the still
figures and the animations.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from bokeh.document import Document
from bokeh.events import Event, Tap
from bokeh.layouts import column, row

# Bokeh's models from their own modules: its package-level re-exports are invisible to mypy.
from bokeh.models.annotations.arrows import Arrow, NormalHead
from bokeh.models.annotations.geometry import Span
from bokeh.models.annotations.labels import Label, Title
from bokeh.models.annotations.legends import ColorBar
from bokeh.models.mappers import LinearColorMapper
from bokeh.models.ranges import Range1d
from bokeh.models.sources import ColumnDataSource
from bokeh.models.widgets.buttons import Button
from bokeh.models.widgets.inputs import Select, Spinner
from bokeh.models.widgets.markups import Div
from bokeh.models.widgets.sliders import Slider
from bokeh.palettes import YlOrRd9
from bokeh.plotting import figure

from .. import __version__
from ..core.options import MECHANICS, SCENARIOS
from ..core.outcomes import is_enveloped
from ..errors import UnderactError
from ..figures.grasp import FINGER_COLOURS, FORCE_COLOUR, LINK_COLOURS, force_scale, grasp_scene
from ..simulate import GraspResult
from .model import Controls, ForceMap, describe, force_map, run_grasp

SCENARIO_LABELS = {"1": "1: one actuator", "1a": "1a: one actuator, forward travel",
                   "2": "2: one actuator per finger", "2b": "2b: two actuators, alternative order"}
MECHANICS_LABELS = {"paper": "paper: closed-form event chain", "contacts": "contacts: contact engine"}
#: Numeric controls: name, label, step.
NUMBERS = (
    ("radius", "object radius r/l", 0.05),
    ("offset", "object offset x_c/l", 0.02),
    ("torque_ratio", "torque ratio τr/kr", 0.05),
    ("rest_proximal", "rest angle φ1 [deg]", 1.0),
    ("rest_distal", "rest angle φ2 [deg]", 1.0),
    ("stiffness_ratio", "stiffness ratio kr = k2/k1", 0.1),
    ("friction", "friction μ", 0.1),
    ("travel", "forward travel y/l (scenario 1a)", 0.01),
)
PLAY_PERIOD_MS = 60
#: Headroom of the map above the largest enveloped offset [fraction], as in Fig. 9.
MAP_HEADROOM = 0.15
PLAY_STEPS = 40
_EMPTY_ARROWS: dict[str, list[float]] = {"x0": [], "y0": [], "x1": [], "y1": []}


@dataclass
class Timing:
    """Server-side time of one redraw [ms]: the grasp and map computation, and the source updates."""

    compute_ms: float
    update_ms: float

    @property
    def total_ms(self) -> float:
        return self.compute_ms + self.update_ms


@dataclass
class Explorer:
    """The explorer page of one browser session, built into ``doc``."""

    doc: Document
    controls: Controls = field(default_factory=Controls)
    result: GraspResult | None = None
    fmap: ForceMap | None = None
    timings: list[Timing] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._holding = False
        self._play: Any = None
        self._scale = 1.0
        self._build_controls()
        self._build_grasp_plot()
        self._build_history_plot()
        self._build_map()
        self.doc.title = "underact explore"
        self.doc.add_root(self._layout())
        self.update()

    # -- page ---------------------------------------------------------------------------------
    def _build_controls(self) -> None:
        c = self.controls
        values = {"radius": c.radius, "offset": c.offset, "torque_ratio": c.torque_ratio,
                  "rest_proximal": c.rest_angles[0], "rest_distal": c.rest_angles[1],
                  "stiffness_ratio": c.stiffness_ratio, "friction": c.friction, "travel": c.travel}
        self.inputs = {name: Spinner(title=label, value=values[name], step=step, name=name, width=150)
                       for name, label, step in NUMBERS}
        scenarios: list[str | tuple[Any, str]] = [(s, SCENARIO_LABELS[s]) for s in SCENARIOS]
        mechanics: list[str | tuple[Any, str]] = [(m, MECHANICS_LABELS.get(m, m)) for m in MECHANICS]
        self.scenario = Select(title="scenario", name="scenario", value=c.scenario, width=310,
                               options=scenarios)
        self.mechanics = Select(title="mechanics", name="mechanics", value=c.mechanics, width=310,
                                options=mechanics)
        for w in self.inputs.values():
            w.on_change("value", self._on_control)
        self.scenario.on_change("value", self._on_control)
        self.mechanics.on_change("value", self._on_control)
        self.message = Div(name="message", width=310, styles={"color": "#b00020", "font-weight": "bold"})
        self.outcome = Div(name="outcome", width=310)
        self.timing = Div(name="timing", width=310, styles={"color": "#777", "font-size": "11px"})

    def _build_grasp_plot(self) -> None:
        self.grasp_title = Title(text="grasp")
        p = figure(name="grasp_plot", width=440, height=420, x_range=Range1d(start=-2.1, end=2.1),
                   y_range=Range1d(start=-0.15, end=2.3), match_aspect=True, tools="pan,wheel_zoom,reset,save",
                   title=self.grasp_title,
                   x_axis_label="x / l", y_axis_label="y / l")
        p.quad(left=-2.2, right=2.2, bottom=-0.12, top=0.0, color="#e6e6e6")
        self.fingers = ColumnDataSource({"xs": [[], []], "ys": [[], []], "colour": list(FINGER_COLOURS)},
                                        name="fingers")
        self.joints = ColumnDataSource({"x": [], "y": [], "colour": []})
        self.body = ColumnDataSource({"x": [0.0], "y": [1.0], "r": [0.5]}, name="object")
        self.contact_arrows = ColumnDataSource(dict(_EMPTY_ARROWS), name="contact_forces")
        self.total_arrow = ColumnDataSource(dict(_EMPTY_ARROWS), name="unbalanced_force")
        p.circle(x="x", y="y", radius="r", source=self.body, fill_color="#f2d7a6", line_color="#8a6d3b",
                 line_width=1.5, fill_alpha=0.9)
        p.multi_line(xs="xs", ys="ys", line_color="colour", line_width=7, line_cap="round",
                     source=self.fingers)
        p.scatter(x="x", y="y", size=9, fill_color="white", line_color="colour", line_width=2,
                  source=self.joints)
        for src, colour, width in ((self.contact_arrows, FORCE_COLOUR, 2), (self.total_arrow, "black", 3)):
            # Arrow has the line properties (Bokeh's type stubs name them body_*).
            p.add_layout(Arrow(source=src, x_start="x0", y_start="y0", x_end="x1", y_end="y1",  # type: ignore[call-arg]
                               line_color=colour, line_width=width,
                               end=NormalHead(size=10, fill_color=colour, line_color=colour)))
        self.instant_label = Label(x=8, y=8, x_units="screen", y_units="screen", text="",
                                   text_font_size="11px", text_color="#444")
        p.add_layout(self.instant_label)
        p.toolbar.logo = None
        self.grasp_plot = p
        self.progress = Slider(title="instant of the grasp (trace sample)", name="progress", start=0,
                               end=1, value=1, step=1, width=330)
        self.progress.on_change("value", self._on_progress)
        self.play = Button(label="▶ play", name="play", width=90)
        self.play.on_click(self._on_play)

    def _build_history_plot(self) -> None:
        h = figure(name="history_plot", width=470, height=420, title="forces against actuator torque",
                   x_axis_label="actuator torque τ/k1 (finger 2 proximal)", y_axis_label="force [k1/l]",
                   tools="pan,wheel_zoom,reset,save")
        self.history = ColumnDataSource({"s": [], "total": [], "n1": [], "n2": [], "n3": [], "n4": []},
                                        name="history")
        h.line("s", "total", source=self.history, line_width=3, color="black", legend_label="|F_Ru| l/k1")
        for k, colour in enumerate(LINK_COLOURS):
            h.line("s", f"n{k + 1}", source=self.history, line_width=1.5, color=colour,
                   legend_label=f"F_N link {k + 1}")
        self.events = ColumnDataSource({"s": [], "top": [], "name": []}, name="events")
        h.segment(x0="s", y0=0.0, x1="s", y1="top", source=self.events, line_color="#aaa")
        h.text(x="s", y="top", text="name", source=self.events, angle=math.pi / 2, text_align="right",
               text_baseline="bottom", text_font_size="10px", text_color="#666")
        self.limit = Span(location=1.0, dimension="width", line_dash="dashed", line_color=FORCE_COLOUR)
        self.now = Span(location=0.0, dimension="height", line_color="#2a9d8f", line_width=2)
        h.add_layout(self.limit)
        h.add_layout(self.now)
        h.legend.location = "top_left"
        h.legend.label_text_font_size = "10px"
        h.toolbar.logo = None
        self.history_plot = h

    def _build_map(self) -> None:
        self.map_y = Range1d(start=0.0, end=1.0)
        self.map_title = Title(text="max unbalanced force F_Ru l/k1 over torque ratio and x_c")
        m = figure(name="map_plot", width=620, height=380, tools="tap,reset", y_range=self.map_y,
                   title=self.map_title,
                   x_axis_label="torque ratio τr/kr", y_axis_label="object offset |x_c|/l")
        self.cells = ColumnDataSource({"tr": [], "xc": [], "force": []}, name="map_cells")
        self.mapper = LinearColorMapper(palette=list(reversed(YlOrRd9)), low=0.0, high=1.0,
                                        nan_color="#d9d9d9", high_color="black")
        cells = m.rect(x="tr", y="xc", width=0.1, height=0.02, source=self.cells, line_color=None,
                       fill_color={"field": "force", "transform": self.mapper})
        cells.nonselection_glyph = cells.glyph
        cells.selection_glyph = cells.glyph
        self.cell_glyph = cells.glyph
        self.marker = ColumnDataSource({"x": [], "y": []}, name="map_marker")
        m.scatter(x="x", y="y", source=self.marker, marker="circle_x", size=16, fill_color="white",
                  fill_alpha=0.3, line_color="#2a9d8f", line_width=3)
        m.add_layout(ColorBar(color_mapper=self.mapper, title="F_Ru l/k1 (black: over the limit, "
                              "grey: not enveloped)", title_text_font_size="10px"), "right")
        m.on_event(Tap, self._on_tap)
        m.toolbar.logo = None
        self.map_plot = m

    def _layout(self) -> Any:
        i = self.inputs
        controls = column(
            Div(text=f"<h2 style='margin:0'>underact explore</h2><small>underact {__version__}, "
                     "Dollar &amp; Howe (IJRR 2011) grasp model; lengths in l, forces in k1/l</small>"),
            row(i["radius"], i["offset"]), row(i["torque_ratio"], i["stiffness_ratio"]),
            row(i["rest_proximal"], i["rest_distal"]), row(i["friction"], i["travel"]),
            self.scenario, self.mechanics, self.message, self.outcome, self.timing, width=330)
        plots = column(row(self.grasp_plot, self.history_plot), row(self.progress, self.play),
                       self.map_plot)
        return row(controls, plots, name="explorer")

    # -- events -------------------------------------------------------------------------------
    def _on_control(self, attr: str, old: Any, new: Any) -> None:
        if not self._holding:
            self.update()

    def _on_tap(self, event: Event) -> None:
        if not isinstance(event, Tap) or self.fmap is None or event.x is None or event.y is None:
            return
        tr, xc = self.fmap.nearest(float(event.x), float(event.y))
        self.set_controls(torque_ratio=tr, offset=xc)

    def _on_progress(self, attr: str, old: Any, new: Any) -> None:
        if self.result is not None:
            self._draw_instant(int(new))

    def _on_play(self) -> None:
        if self._play is not None:
            self._stop()
            return
        if self.progress.value >= self.progress.end:
            self.progress.value = 0
        self.play.label = "❚❚ pause"
        self._play = self.doc.add_periodic_callback(self._step, PLAY_PERIOD_MS)

    def _step(self) -> None:
        n = int(self.progress.end)
        nxt = min(int(self.progress.value) + max(1, n // PLAY_STEPS), n)
        self.progress.value = nxt
        if nxt >= n:
            self._stop()

    def _stop(self) -> None:
        if self._play is not None:
            self.doc.remove_periodic_callback(self._play)
            self._play = None
        self.play.label = "▶ play"

    def set_controls(self, **values: float) -> None:
        """Set several numeric controls at once, with one redraw."""
        self._holding = True
        try:
            for name, value in values.items():
                self.inputs[name].value = value
        finally:
            self._holding = False
        self.update()

    # -- redraw -------------------------------------------------------------------------------
    def read_controls(self) -> Controls:
        """The controls as the page shows them (not yet validated)."""
        v = {name: w.value for name, w in self.inputs.items()}
        return Controls(radius=v["radius"], offset=v["offset"], torque_ratio=v["torque_ratio"],
                        rest_angles=(v["rest_proximal"], v["rest_distal"]),
                        stiffness_ratio=v["stiffness_ratio"], friction=v["friction"],
                        scenario=self.scenario.value, travel=v["travel"], mechanics=self.mechanics.value)

    def update(self) -> None:
        """Validate the controls, compute the grasp and its map, redraw; show an error instead if any."""
        self._stop()
        start = time.perf_counter()
        controls = self.read_controls()
        self.inputs["travel"].disabled = controls.scenario != "1a"
        try:
            fmap = force_map(controls)
            result = run_grasp(controls)
        except (UnderactError, NotImplementedError) as exc:
            self.message.text = f"Not computed: {exc}"
            self.outcome.text = ""
            return
        computed = time.perf_counter()
        self.controls, self.result = controls, result
        self.message.text = ""
        self._draw_result(result)
        if fmap is not self.fmap:
            self._draw_map(fmap)
        self.marker.data = {"x": [result.hand.torque_ratio], "y": [abs(result.obj.offset)]}
        done = time.perf_counter()
        timing = Timing(1e3 * (computed - start), 1e3 * (done - computed))
        self.timings.append(timing)
        self.timing.text = (f"last redraw on the server: {timing.total_ms:.1f} ms "
                            f"(compute {timing.compute_ms:.1f} ms, update {timing.update_ms:.1f} ms)")

    def _draw_result(self, result: GraspResult) -> None:
        t = result.trace
        force = "not simulated" if result.max_force is None else f"{result.max_force:.4g}"
        self.grasp_title.text = (f"scenario {result.scenario}: {result.outcome.name.lower()}, "
                                      f"max F_Ru l/k1 = {force}")
        self.outcome.text = (f"<p name='outcome-text'>{describe(result)}</p>"
                             f"<p>max F_Ru l/k1 = <b class='max-force'>{force}</b></p>")
        loaded = np.any(t.normal > 0, axis=0)
        columns = {f"n{k + 1}": np.where(loaded[k], t.normal[:, k], np.nan) for k in range(4)}
        self.history.data = {"s": t.progress, "total": t.force_magnitude, **columns}
        top = max(float(np.max(t.force_magnitude)), float(np.max(t.normal)), result.hand.force_limit)
        self.events.data = {"s": [e.progress for e in result.events],
                            "top": [1.05 * top] * len(result.events), "name": [e.name for e in result.events]}
        self.limit.location = result.hand.force_limit
        self._scale = force_scale(result)
        n = t.progress.size - 1
        self.progress.disabled = n == 0
        self.progress.end = max(n, 1)
        if self.progress.value != n:
            self.progress.value = n  # redraws the instant through _on_progress
        else:
            self._draw_instant(n)

    def _draw_instant(self, index: int) -> None:
        assert self.result is not None
        index = min(max(index, 0), self.result.trace.progress.size - 1)
        scene = grasp_scene(self.result, index)
        f1, f2 = scene.finger1, scene.finger2
        self.fingers.data = {"xs": [f1[:, 0], f2[:, 0]], "ys": [f1[:, 1], f2[:, 1]],
                             "colour": list(FINGER_COLOURS)}
        self.joints.data = {"x": [f1[0, 0], f1[1, 0], f2[0, 0], f2[1, 0]],
                            "y": [f1[0, 1], f1[1, 1], f2[0, 1], f2[1, 1]],
                            "colour": [FINGER_COLOURS[0]] * 2 + [FINGER_COLOURS[1]] * 2}
        self.body.data = {"x": [scene.centre[0]], "y": [scene.centre[1]], "r": [scene.radius]}
        s = self._scale
        self.contact_arrows.data = {
            "x0": [p[0] for _, p, _ in scene.contacts], "y0": [p[1] for _, p, _ in scene.contacts],
            "x1": [p[0] + s * f[0] for _, p, f in scene.contacts],
            "y1": [p[1] + s * f[1] for _, p, f in scene.contacts]}
        total = scene.force if np.linalg.norm(scene.force) > 0 else None
        self.total_arrow.data = dict(_EMPTY_ARROWS) if total is None else {
            "x0": [scene.centre[0]], "y0": [scene.centre[1]],
            "x1": [scene.centre[0] + s * total[0]], "y1": [scene.centre[1] + s * total[1]]}
        self.instant_label.text = (f"τ/k1 = {scene.progress:.3f}, |F_Ru| l/k1 = "
                                   f"{np.linalg.norm(scene.force):.3g}  {scene.event}")
        self.now.location = scene.progress

    def _draw_map(self, fmap: ForceMap) -> None:
        self.fmap = fmap
        xc, tr = np.meshgrid(fmap.offset, fmap.torque_ratio, indexing="ij")
        enveloped = is_enveloped(fmap.outcome)
        self.cells.data = {"tr": tr.ravel(), "xc": xc.ravel(),
                           "force": np.where(enveloped, fmap.max_force, np.nan).ravel()}
        self.cell_glyph.width = float(np.diff(fmap.torque_ratio).min())
        self.cell_glyph.height = float(np.diff(fmap.offset).min())
        self.mapper.high = fmap.force_limit
        # As Fig. 9: up to a little above the largest enveloped offset.
        step = float(np.diff(fmap.offset).min())
        top = float(xc[enveloped].max(initial=0.0))
        self.map_y.start = -step / 2
        self.map_y.end = min(float(fmap.offset[-1]), top * (1 + MAP_HEADROOM) + step) + step / 2
        self.map_title.text = (f"max F_Ru l/k1 over torque ratio and x_c, r/l = "
                                    f"{self.controls.radius:g} (click to select a grasp)")


def make_document(doc: Document) -> None:
    """Build the explorer into ``doc`` (a Bokeh server application handler)."""
    Explorer(doc)
