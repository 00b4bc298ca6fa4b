"""The explorer's page: Bokeh widgets and plots, computed on the server, drawn in the browser.

:class:`Explorer` builds the page into a Bokeh document. A control change
runs :meth:`Explorer.update`: validate every field
(:func:`underact.explore.model.field_errors`), simulate the grasp, and send
the page one combined patch of its data sources. The browser greys the plots
the moment a control changes (a busy state, no round trip) and draws the
grasp at any instant itself: the server sends every frame of the grasp at
once (:func:`underact.explore.model.frame_arrays`), so the slider and play
move without asking the server. The force map and the Q map are computed in a
worker process when not cached, so the page answers while they compute; they
follow when ready.
"""

from __future__ import annotations

import html
import math
import time
from collections.abc import Callable, Mapping
from concurrent.futures import Executor, Future
from dataclasses import dataclass
from typing import Any

import numpy as np
from bokeh.core.property.validation import without_property_validation
from bokeh.document import Document
from bokeh.events import DocumentReady, Event, Tap
from bokeh.layouts import column, row

# Bokeh's models from their own modules: its package-level re-exports are invisible to mypy.
from bokeh.models.annotations.arrows import Arrow, NormalHead
from bokeh.models.annotations.geometry import Span
from bokeh.models.annotations.labels import Title
from bokeh.models.annotations.legends import ColorBar, Legend, LegendItem
from bokeh.models.axes import LinearAxis
from bokeh.models.callbacks import CustomJS
from bokeh.models.mappers import LinearColorMapper
from bokeh.models.ranges import Range1d
from bokeh.models.sources import ColumnDataSource
from bokeh.models.widgets.buttons import Button
from bokeh.models.widgets.inputs import Select, Spinner
from bokeh.models.widgets.markups import Div
from bokeh.models.widgets.sliders import Slider
from bokeh.palettes import Viridis256, YlOrRd9
from bokeh.plotting import figure

from .. import __version__
from ..core.options import CONTACT_LAWS, MECHANICS, SCENARIOS
from ..core.outcomes import is_enveloped
from ..errors import InvalidParameterError, UnderactError
from ..figures.grasp import FINGER_COLOURS, FORCE_COLOUR, LINK_COLOURS, force_scale, last_event
from ..simulate import GraspResult
from ..validation import LIMITS
from . import model
from .model import (
    MM,
    NUMERIC_FIELDS,
    Controls,
    ForceMap,
    QualityMap,
    cli_line,
    describe,
    design_json,
    field_errors,
    fingers_overlap,
    force_map,
    force_map_cached,
    frames,
    quality_map,
    run_grasp,
    to_query,
)

SCENARIO_LABELS = {"1": "1: one actuator", "1a": "1a: one actuator, forward travel",
                   "2": "2: one actuator per finger", "2b": "2b: two actuators, alternative order"}
MECHANICS_LABELS = {"paper": "paper: closed-form event chain", "contacts": "contacts: contact engine"}
CONTACT_LAW_LABELS = {"skin": "skin: elastic, sticks in its friction cone",
                      "creep": "creep: no tangential force"}
#: Selects: field, title, options (a new model option is one more row here and a field of Controls).
SELECTS: tuple[tuple[str, str, dict[str, str]], ...] = (
    ("scenario", "scenario", {s: SCENARIO_LABELS.get(s, s) for s in SCENARIOS}),
    ("mechanics", "mechanics", {m: MECHANICS_LABELS.get(m, m) for m in MECHANICS}),
    ("contact_law", "contact law", {law: CONTACT_LAW_LABELS.get(law, law) for law in CONTACT_LAWS}),
)
#: Spinner steps of the numeric controls.
STEPS = {"radius": 0.05, "offset": 0.02, "torque_ratio": 0.05, "rest_proximal": 1.0, "rest_distal": 1.0,
         "stiffness_ratio": 0.1, "friction": 0.1, "travel": 0.01, "link_length_mm": 5.0,
         "proximal_stiffness": 0.01, "sigma": 0.05}
#: Step of the slider [k1].
SLIDER_STEP = 1e-4
#: Seconds that play takes for a whole grasp.
PLAY_SECONDS = 3.0
#: Headroom of the map above the largest enveloped offset [fraction], as in Fig. 9.
MAP_HEADROOM = 0.15
#: Pixels per character of the history plot's event labels (10 px sans-serif), to keep them apart.
LABEL_CHAR_PX = 5.6
#: Height of one row of event labels [fraction of the plot's force range].
LABEL_ROW = 0.075
HISTORY_FRAME_PX = 390
#: The page's texts (Divs of these names), sent together in the report source.
TEXTS = ("outcome", "message", "status", "note", "command", "compare", "notes")
_EMPTY_ARROWS: dict[str, list[float]] = {"x0": [], "y0": [], "x1": [], "y1": []}
STALE_CSS = ":host(.stale) { opacity: 0.3; filter: grayscale(1); }"
BAD_CSS = (":host(.bad) input { border: 2px solid #b00020; background: #fdecee; } "
           ":host(.bad) label { color: #b00020; font-weight: bold; }")


def _limits(name: str) -> tuple[float | None, float | None]:
    """The spinner bounds of a numeric control: its validation range (in mm for the link length)."""
    lim = LIMITS[NUMERIC_FIELDS[name][0]]
    scale = MM if name == "link_length_mm" else 1.0
    low = None if math.isinf(lim.low) else scale * lim.low
    high = None if math.isinf(lim.high) else scale * lim.high
    return low, high


def field_message(name: str, exc: InvalidParameterError, value: Any) -> str:
    """One line naming the page's field, the value typed and the allowed range."""
    label = NUMERIC_FIELDS[name][1] if name in NUMERIC_FIELDS else name
    shown = "empty" if value is None else f"{value!r}" if isinstance(value, str) else f"{value:g}"
    return f"{label} ({name}) = {shown} is invalid: must be {exc.allowed}"


def label_rows(events: list[tuple[float, str]], x_end: float, frame_px: float = HISTORY_FRAME_PX,
               char_px: float = LABEL_CHAR_PX) -> list[tuple[float, int, str]]:
    """Place event labels in rows so that none overlaps another: (x anchor, row, text align).

    A label starts at its event and runs right, or ends at it when it would
    run past ``x_end``; each takes the lowest row where it clears the labels
    already placed. ``frame_px`` is the plot's inner width [px].
    """
    per_px = x_end / frame_px
    rows: list[list[tuple[float, float]]] = []
    placed = []
    for s, name in events:
        width = (len(name) * char_px + 8) * per_px
        left, align = (s, "left") if s + width <= x_end else (s - width, "right")
        span = (left, left + width)
        for k, taken in enumerate(rows):
            if all(span[1] <= a or span[0] >= b for a, b in taken):
                taken.append(span)
                placed.append((s, k, align))
                break
        else:
            rows.append([span])
            placed.append((s, len(rows) - 1, align))
    return placed


@dataclass
class Timing:
    """Server-side time of one redraw [ms]: the grasp's computation, and building the patch."""

    compute_ms: float
    update_ms: float

    @property
    def total_ms(self) -> float:
        return self.compute_ms + self.update_ms


@dataclass
class Pinned:
    """A design kept for comparison: its controls, grasp and final drawing."""

    controls: Controls
    result: GraspResult
    final: dict[str, Any]


#: The columns of a frame's row in the frames source's ``xy`` array, in order: the fingers' six points
#: (base, joint, tip of finger 1, then of finger 2), each link's contact point and the tip of its
#: force arrow, and the unbalanced force arrow (from the object's centre). One array, so that the
#: frames travel as one binary buffer (a websocket message each) rather than one per column.
FRAME_COLUMNS = (*[f"p{k}{c}" for k in range(6) for c in "xy"],
                 *[f"{w}{k}{c}" for k in range(4) for w in "cu" for c in "xy"], "tx0", "ty0", "tx1", "ty1")
#: Draws the grasp at instant ``v`` [k1] from the frames (in the browser, in place: nothing is sent back).
DRAW_BODY = """
const d = frames.data, n = d.progress.length, w = columns.length;
if (n == 0) return;
let lo = 0, hi = n - 1;
while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (d.progress[mid] <= v) lo = mid; else hi = mid; }
const i = Math.abs(d.progress[hi] - v) < Math.abs(d.progress[lo] - v) ? hi : lo;
const xy = d.xy, row = i * w;  // indexed, not sliced: Bokeh's typed arrays with a shape slice badly
const at = (name) => xy[row + columns.indexOf(name)];
const px = [0, 1, 2, 3, 4, 5].map(k => xy[row + 2 * k]), py = [0, 1, 2, 3, 4, 5].map(k => xy[row + 2 * k + 1]);
fingers.data.xs = [px.slice(0, 3), px.slice(3)]; fingers.data.ys = [py.slice(0, 3), py.slice(3)];
fingers.change.emit();
joints.data.x = [px[0], px[1], px[3], px[4]]; joints.data.y = [py[0], py[1], py[3], py[4]]; joints.change.emit();
const a = {x0: [], y0: [], x1: [], y1: []};
for (let k = 0; k < 4; k++) {
  const x = at('c' + k + 'x');
  if (Number.isFinite(x)) {
    a.x0.push(x); a.y0.push(at('c' + k + 'y')); a.x1.push(at('u' + k + 'x')); a.y1.push(at('u' + k + 'y'));
  }
}
Object.assign(contacts.data, a); contacts.change.emit();
const pushed = Number.isFinite(at('tx0'));
total.data.x0 = pushed ? [at('tx0')] : []; total.data.y0 = pushed ? [at('ty0')] : [];
total.data.x1 = pushed ? [at('tx1')] : []; total.data.y1 = pushed ? [at('ty1')] : []; total.change.emit();
instant.data.text = [d.label[i]]; instant.change.emit();
now.data.x = [d.progress[i], d.progress[i]]; now.data.y = [0, yrange.end]; now.change.emit();
"""
#: The slider's instant.
DRAW_INSTANT_JS = "const v = slider.value;\n" + DRAW_BODY
#: Play: draw every frame of the grasp in PLAY_SECONDS in the browser's own frames, moving the
#: slider four times a second (each slider move is a message to the server).
PLAY_JS = """
const key = '__underact_play_' + button.id;
if (window[key]) { window[key] = null; return; }
if (slider.value >= slider.end) slider.value = slider.start;
const token = {}; window[key] = token;
const t0 = performance.now(), v0 = slider.value, span = slider.end - slider.start;
let last = t0, current = v0;
button.label = '❚❚ pause';
const draw = (v) => {""" + DRAW_BODY + """};
const tick = (t) => {
  if (window[key] !== token) { slider.value = current; button.label = '▶ play'; return; }
  const v = Math.min(Math.max(v0 + span * (t - t0) / (1000 * seconds), v0), slider.end);
  draw(v); current = v;
  if (v >= slider.end) { slider.value = v; window[key] = null; button.label = '▶ play'; return; }
  if (t - last > 250) { slider.value = v; last = t; }
  requestAnimationFrame(tick);
};
requestAnimationFrame(tick);
"""
#: Milliseconds from an answer to its design files (after the answer's repaint, before a click).
EXPORT_DELAY_MS = 150
#: Milliseconds after a change before the plots are dimmed, if the answer has not come by then
#: (a quick answer repaints without dimming first: every style change costs the page a recalculation).
BUSY_DIM_MS = 150
#: The busy state, set the moment a control changes (before the server answers): "computing…"
#: at once, and the grasp plots dimmed if the answer takes longer than BUSY_DIM_MS. The plots
#: keep painting as usual: Bokeh paints a plot once per animation frame however many of its
#: sources an answer changes (pausing a plot would repaint all of it, and every plot, on resuming).
BUSY_JS = """
const key = '__underact_busy_' + busy.id;
if (window[key]) clearTimeout(window[key]);
window[key] = setTimeout(() => {
  for (const p of plots) { const v = Bokeh.index.find_one(p); if (v) v.el.style.opacity = '0.55'; }
  window[key + '_dim'] = true;
}, dim_ms);
const b = Bokeh.index.find_one(busy); if (b) b.el.style.visibility = 'visible';
"""
#: The server's report: texts into the Divs, the bad fields and stale plots marked, the address
#: kept in step with the controls (written into the DOM: nothing is re-laid out).
REPORT_JS = """
const d = report.data;
keys.forEach((key, k) => {
  const v = Bokeh.index.find_one(divs[k]);
  if (v && v.markup_el && v.__shown !== d[key][0]) { v.markup_el.innerHTML = d[key][0]; v.__shown = d[key][0]; }
});
widgets.forEach((w, k) => {
  const v = Bokeh.index.find_one(w), bad = d.bad[0].includes(names[k]);
  if (v && v.el.classList.contains('bad') != bad) v.el.classList.toggle('bad', bad);
});
const key = '__underact_busy_' + busy.id, dimmed = Boolean(window[key + '_dim']);
if (window[key]) { clearTimeout(window[key]); window[key] = null; }
window[key + '_dim'] = false;
for (const p of stale_plots) {
  const v = Bokeh.index.find_one(p);
  if (v && v.el.classList.contains('stale') != d.stale[0]) v.el.classList.toggle('stale', d.stale[0]);
}
if (dimmed) for (const p of plots) { const v = Bokeh.index.find_one(p); if (v) v.el.style.opacity = ''; }
const b = Bokeh.index.find_one(busy); if (b && b.el.style.visibility != 'hidden') b.el.style.visibility = 'hidden';
if (url && d.query[0]) window.history.replaceState(null, '', '?' + d.query[0]);
"""
#: Once the page is drawn: the plots read their visuals from their models only. Bokeh reads every
#: visual property (colour, width, font...) from the CSS cascade first (its ``--bk-*`` variables)
#: and the plot's font size from its computed style, at each paint: every such read after a change
#: of the page recalculates its styles, a third of a plot's paint (Bokeh issue 15286). The page
#: sets no ``--bk-*`` variable and no font size of its own, so the values are the models' either way.
PLAIN_VISUALS_JS = """
const plain = () => '', seen = new Set();
const visit = (view) => {
  if (view == null || seen.has(view)) return;
  seen.add(view);
  for (const visual of Object.values(view.visuals ?? {})) {
    if (typeof visual?._get_css_value == 'function') visual._get_css_value = plain;
  }
  for (const key of ['glyph', 'selection_glyph', 'nonselection_glyph', 'hover_glyph', 'muted_glyph',
                     'decimated_glyph']) visit(view[key]);
  for (const child of view.children_views?.() ?? []) visit(child);
};
for (const p of plots) {
  const view = Bokeh.index.find_one(p);
  if (view == null) continue;
  Object.defineProperty(view, 'base_font_size', {value: view.base_font_size});
  visit(view);
}
"""
#: Save one column of the export source as a file.
DOWNLOAD_JS = """
const text = source.data[column][0];
if (!text) return;
const blob = new Blob([text], {type: mime});
const a = document.createElement('a');
a.href = URL.createObjectURL(blob); a.download = source.data.stem[0] + suffix;
document.body.appendChild(a); a.click(); a.remove();
"""

#: Computes a force map or the grasps of a Q map away from the page (a worker process, or inline).
MapSubmit = Callable[[Callable[..., Any], tuple[Any, ...]], "Future[Any] | None"]


class Explorer:
    """The explorer page of one browser session, built into ``doc``.

    Parameters
    ----------
    doc : the Bokeh document to build into.
    controls : the first design shown (default :class:`Controls`, a successful grasp).
    executor : where force maps and the Q map's grasps are computed when not
        cached (a process pool keeps the page responsive); ``None`` computes
        them inline, before the update returns.
    url_state : keep the browser's address in step with the controls (a served page).
    notes : lines shown under the controls (e.g. ignored address arguments).
    """

    def __init__(self, doc: Document, controls: Controls | None = None, *, executor: Executor | None = None,
                 url_state: bool = False, notes: tuple[str, ...] = ()) -> None:
        self.doc = doc
        self.controls = controls or Controls()
        self.result: GraspResult | None = None
        self.fmap: ForceMap | None = None
        self.qmap: QualityMap | None = None
        self.pinned: Pinned | None = None
        self.timings: list[Timing] = []
        self.errors: dict[str, InvalidParameterError] = {}
        self._executor = executor
        self._holding = False
        self._pending: dict[str, tuple[Any, ...]] = {}
        self._count = 0
        self._texts: dict[str, str] = dict.fromkeys(TEXTS, "")
        self._query = ""
        self._stale_view = False
        self._shown = False
        self.final: dict[str, list[Any]] = {}
        self._pinned_drawn: Pinned | None = None
        self._exported: Controls | None = None
        self._export_queued = False
        self._build_controls()
        self._build_grasp_plot()
        self._build_history_plot()
        self._build_maps()
        self._build_browser_side(url_state)
        self._say("notes", "<br>".join(html.escape(n) for n in notes))
        self.doc.title = "underact explore"
        self.doc.add_root(self._layout())
        self.doc.add_root(self.report)  # referenced by no widget: a root of its own, so that it is synced
        self.update()
        self._shown = True

    # -- page ---------------------------------------------------------------------------------
    def _build_controls(self) -> None:
        values = self.controls.values()
        self.inputs: dict[str, Spinner] = {}
        for name, (_, label) in NUMERIC_FIELDS.items():
            low, high = _limits(name)
            self.inputs[name] = Spinner(title=label, value=values[name], step=STEPS[name], low=low, high=high,
                                        name=name, width=150, stylesheets=[BAD_CSS])
        self.selects: dict[str, Select] = {}
        for name, title, options in SELECTS:
            opts: list[str | tuple[Any, str]] = list(options.items())
            self.selects[name] = Select(title=title, name=name, value=values[name], width=310, options=opts,
                                        stylesheets=[BAD_CSS])
        for w in (*self.inputs.values(), *self.selects.values()):
            w.on_change("value", self._on_control)
        # Fixed sizes: the browser writes their texts without re-laying out the page (REPORT_JS),
        # and contained boxes: a new text is laid out and styled inside its box only.
        scroll = {"overflow-y": "auto", "contain": "strict"}
        self.message = Div(name="message", width=310, height=110,
                           styles={**scroll, "color": "#b00020", "font-weight": "bold", "font-size": "12px"})
        self.outcome = Div(name="outcome", width=310, height=180, styles={**scroll, "font-size": "13px"})
        self.note = Div(name="note", width=310, height=92, styles={**scroll, "color": "#7a5200", "font-size": "12px"})
        self.notes = Div(name="notes", width=310, height=30, styles={**scroll, "color": "#777", "font-size": "11px"})
        self.status = Div(name="status", width=200, height=30,
                          styles={"color": "#777", "font-size": "11px", "contain": "strict"})
        self.busy = Div(name="busy", text="computing…", width=100,
                        styles={"visibility": "hidden", "color": "#2a6f97", "font-weight": "bold"})
        self.command = Div(name="command", width=310, height=62, styles={**scroll, "font-size": "11px"})
        self.export = ColumnDataSource({"stem": [""], "json": [""], "mjcf": [""]}, name="export")
        self.json_button = Button(label="⬇ design JSON", name="export_json", width=100)
        self.mjcf_button = Button(label="⬇ MJCF", name="export_mjcf", width=100)
        self.pin_button = Button(label="pin to compare", name="pin", width=150)
        self.unpin_button = Button(label="unpin", name="unpin", width=80, disabled=True)
        self.pin_button.on_click(self._on_pin)
        self.unpin_button.on_click(self._on_unpin)
        self.compare = Div(name="compare", width=310, height=110, styles={**scroll, "font-size": "11px"})

    def _build_grasp_plot(self) -> None:
        self.grasp_title = Title(text="grasp")
        p = figure(name="grasp_plot", width=440, height=420, x_range=Range1d(start=-2.1, end=2.1),
                   y_range=Range1d(start=-0.15, end=2.3), match_aspect=True, tools="pan,wheel_zoom,reset,save",
                   title=self.grasp_title, x_axis_label="x / l", y_axis_label="y / l",
                   stylesheets=[STALE_CSS])
        p.quad(left=-2.2, right=2.2, bottom=-0.12, top=0.0, color="#e6e6e6")
        self.fingers = ColumnDataSource({"xs": [[], []], "ys": [[], []], "colour": list(FINGER_COLOURS)},
                                        name="fingers")
        self.joints = ColumnDataSource({"x": [], "y": [], "colour": []}, name="joints")
        self.body = ColumnDataSource({"x": [], "y": [], "r": []}, name="object")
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
        # the pinned design on top, thin and dashed, so that it shows where the fingers coincide
        self.pinned_fingers = ColumnDataSource({"xs": [], "ys": []}, name="pinned_fingers")
        self.pinned_body = ColumnDataSource({"x": [], "y": [], "r": []}, name="pinned_object")
        p.circle(x="x", y="y", radius="r", source=self.pinned_body, fill_color=None, line_color="#555",
                 line_dash="dashed", line_width=1.5)
        p.multi_line(xs="xs", ys="ys", line_color="#333", line_width=2.5, line_dash="dashed",
                     source=self.pinned_fingers)
        self.instant = ColumnDataSource({"x": [-2.05], "y": [2.22], "text": [""]}, name="instant")
        p.text(x="x", y="y", text="text", source=self.instant, text_font_size="11px", text_color="#444",
               text_baseline="top")
        self.stale_label = ColumnDataSource({"x": [], "y": [], "text": []}, name="stale_label")
        p.toolbar.logo = None
        self.grasp_plot = p
        self.progress = Slider(title="actuator torque τ/k1 (finger 2 proximal)", name="progress", start=0,
                               end=1, value=1, step=SLIDER_STEP, width=330, format="0.000")
        self.play = Button(label="▶ play", name="play", width=90)

    def _build_history_plot(self) -> None:
        self.history_y = Range1d(start=0.0, end=1.0)
        self.history_x = Range1d(start=0.0, end=1.0)
        self.newtons = Range1d(start=0.0, end=1.0)
        h = figure(name="history_plot", width=470, height=420, title="forces against actuator torque",
                   x_axis_label="actuator torque τ/k1 (finger 2 proximal)", y_axis_label="force [k1/l]",
                   x_range=self.history_x, y_range=self.history_y, tools="pan,wheel_zoom,reset,save",
                   stylesheets=[STALE_CSS])
        h.extra_y_ranges = {"newtons": self.newtons}
        self.newton_axis = LinearAxis(y_range_name="newtons", axis_label="force [N]")
        h.add_layout(self.newton_axis, "right")
        self.history = ColumnDataSource({"s": [], "total": [], "n1": [], "n2": [], "n3": [], "n4": []},
                                        name="history")
        self.pinned_history = ColumnDataSource({"s": [], "total": []}, name="pinned_history")
        curves: list[tuple[str, ColumnDataSource, str, dict[str, Any]]] = [
            ("|F_Ru| l/k1", self.history, "total", {"line_width": 3, "color": "black"}),
            *[(f"F_N {k + 1}", self.history, f"n{k + 1}", {"line_width": 1.5, "color": colour})
              for k, colour in enumerate(LINK_COLOURS)],
            ("pinned", self.pinned_history, "total", {"line_width": 2, "color": "#999", "line_dash": "dashed"})]
        # The legend shows lines of the same style with data of their own, one point not drawn (a
        # legend draws no sample of an empty line): a legend rebuilds its items (a canvas each)
        # whenever the data of a renderer it names changes, i.e. at every answer.
        legend_source = ColumnDataSource({"s": [math.nan], "y": [math.nan]})
        items = []
        for label, source, column_name, style in curves:
            h.line("s", column_name, source=source, **style)
            shown: Any = h.line("s", "y", source=legend_source, **style)  # Bokeh's stubs: a Line renderer
            items.append(LegendItem(label=label, renderers=[shown]))
        self.events = ColumnDataSource({"s": [], "top": [], "x": [], "y": [], "name": [], "align": []},
                                       name="events")
        h.segment(x0="s", y0=0.0, x1="s", y1="top", source=self.events, line_color="#bbb")
        h.text(x="x", y="y", text="name", source=self.events, text_align="align", text_baseline="middle",
               text_font_size="10px", text_color="#555")
        self.limit = Span(location=1.0, dimension="width", line_dash="dashed", line_color=FORCE_COLOUR)
        h.add_layout(self.limit)
        self.now = ColumnDataSource({"x": [0.0, 0.0], "y": [0.0, 1.0]}, name="now")
        h.line("x", "y", source=self.now, line_color="#2a9d8f", line_width=2, level="overlay")
        legend = Legend(items=items, orientation="horizontal", label_text_font_size="10px", spacing=6,
                        margin=2, glyph_width=16)
        h.add_layout(legend, "below")
        h.toolbar.logo = None
        self.history_plot = h

    def _build_maps(self) -> None:
        self.map_y = Range1d(start=0.0, end=1.0)
        self.map_title = Title(text="max unbalanced force F_Ru l/k1 over torque ratio and x_c")
        m = figure(name="map_plot", width=560, height=380, tools="tap,reset", y_range=self.map_y,
                   x_range=Range1d(start=0.05, end=3.05), title=self.map_title,
                   x_axis_label="torque ratio τr/kr", y_axis_label="object offset |x_c|/l",
                   stylesheets=[STALE_CSS])
        self.cells = ColumnDataSource({"image": [], "x": [], "y": [], "dw": [], "dh": []}, name="map_cells")
        self.mapper = LinearColorMapper(palette=list(reversed(YlOrRd9)), low=0.0, high=1.0,
                                        nan_color="#d9d9d9", high_color="black")
        # image takes a colour mapper (Bokeh's type stubs do not list it).
        m.image(image="image", x="x", y="y", dw="dw", dh="dh", source=self.cells,
                color_mapper=self.mapper)  # type: ignore[call-arg]
        self.marker = ColumnDataSource({"x": [], "y": []}, name="map_marker")
        self.pinned_marker = ColumnDataSource({"x": [], "y": []}, name="pinned_map_marker")
        # Markers on the overlay layer: moving one repaints that layer only, not the map.
        m.scatter(x="x", y="y", source=self.pinned_marker, marker="square_x", size=14, fill_color="white",
                  fill_alpha=0.3, line_color="#666", line_width=2, level="overlay")
        m.scatter(x="x", y="y", source=self.marker, marker="circle_x", size=16, fill_color="white",
                  fill_alpha=0.3, line_color="#2a9d8f", line_width=3, level="overlay")
        m.add_layout(ColorBar(color_mapper=self.mapper, title="F_Ru l/k1 (black: over the limit, "
                              "grey: not enveloped)", title_text_font_size="10px", width=12), "right")
        m.on_event(Tap, self._on_tap)
        m.toolbar.logo = None
        self.map_plot = m

        self.q_title = Title(text="quality Q")
        q = figure(name="q_plot", width=470, height=380, tools="reset", title=self.q_title,
                   x_range=Range1d(start=0.05, end=3.05), y_range=Range1d(start=0.05, end=0.95),
                   x_axis_label="torque ratio τr/kr", y_axis_label="object radius r/l",
                   stylesheets=[STALE_CSS])
        self.q_cells = ColumnDataSource({"image": [], "x": [], "y": [], "dw": [], "dh": []}, name="q_cells")
        self.q_mapper = LinearColorMapper(palette=Viridis256, low=0.0, high=1.0)
        q.image(image="image", x="x", y="y", dw="dw", dh="dh", source=self.q_cells,
                color_mapper=self.q_mapper)  # type: ignore[call-arg]
        self.q_best = ColumnDataSource({"x": [], "y": []}, name="q_best")
        q.scatter(x="x", y="y", source=self.q_best, marker="star", size=11, fill_color="white",
                  line_color="black", legend_label="best τr/kr per size")
        self.q_marker = ColumnDataSource({"x": [], "y": []}, name="q_marker")
        q.scatter(x="x", y="y", source=self.q_marker, marker="circle_x", size=16, fill_color="white",
                  fill_alpha=0.3, line_color="#e76f51", line_width=3, level="overlay")
        q.legend.location = "top_left"
        q.legend.label_text_font_size = "10px"
        q.legend.background_fill_alpha = 0.0
        q.legend.border_line_alpha = 0.0
        q.legend.label_text_color = "white"
        q.add_layout(ColorBar(color_mapper=self.q_mapper, title="Q [l/k1]", title_text_font_size="10px",
                              width=12), "right")
        q.toolbar.logo = None
        self.q_plot = q

    def _build_browser_side(self, url_state: bool) -> None:
        self.frames = ColumnDataSource({"progress": [], "xy": np.zeros((0, len(FRAME_COLUMNS))), "label": []},
                                       name="frames")
        draw = CustomJS(args={"frames": self.frames, "columns": list(FRAME_COLUMNS), "slider": self.progress,
                              "fingers": self.fingers, "joints": self.joints, "contacts": self.contact_arrows,
                              "total": self.total_arrow, "instant": self.instant, "now": self.now,
                              "yrange": self.history_y},
                        code=DRAW_INSTANT_JS)
        self.progress.js_on_change("value", draw)
        self.frames.js_on_change("data", draw)
        self.play.js_on_click(CustomJS(args={**draw.args, "button": self.play, "seconds": PLAY_SECONDS},
                                       code=PLAY_JS))
        # The maps answer a change with a marker moved (their overlay layer) and are not dimmed.
        plots = [self.grasp_plot, self.history_plot]
        stale_plots = [*plots, self.map_plot, self.q_plot]
        busy = CustomJS(args={"plots": plots, "busy": self.busy, "dim_ms": BUSY_DIM_MS}, code=BUSY_JS)
        for w in (*self.inputs.values(), *self.selects.values()):
            w.js_on_change("value", busy)
        self.map_plot.js_on_event("tap", busy)
        self.report = ColumnDataSource({**{k: [""] for k in TEXTS}, "bad": [[]], "stale": [False], "query": [""]},
                                       name="report")
        divs = [getattr(self, k) for k in TEXTS]
        widgets = [*self.inputs.values(), *self.selects.values()]
        self.report.js_on_change("data", CustomJS(
            args={"report": self.report, "keys": list(TEXTS), "divs": divs, "widgets": widgets,
                  "names": [w.name for w in widgets], "plots": plots, "stale_plots": stale_plots,
                  "busy": self.busy, "url": url_state},
            code=REPORT_JS))
        self.doc.js_on_event(DocumentReady, CustomJS(args={"plots": stale_plots}, code=PLAIN_VISUALS_JS))
        self.json_button.js_on_click(CustomJS(args={"source": self.export, "column": "json",
                                                    "mime": "application/json", "suffix": ".json"},
                                              code=DOWNLOAD_JS))
        self.mjcf_button.js_on_click(CustomJS(args={"source": self.export, "column": "mjcf",
                                                    "mime": "application/xml", "suffix": ".xml"},
                                              code=DOWNLOAD_JS))

    def _layout(self) -> Any:
        i = self.inputs
        header = Div(text=f"<h2 style='margin:0'>underact explore</h2><small>underact {__version__}, "
                          "Dollar &amp; Howe (IJRR 2011) grasp model; lengths in l, forces in k1/l "
                          "and in N at the hand's scale</small>", width=310)
        controls = column(
            header,
            row(i["radius"], i["offset"]), row(i["torque_ratio"], i["stiffness_ratio"]),
            row(i["rest_proximal"], i["rest_distal"]), row(i["friction"], i["travel"]),
            *self.selects.values(),
            row(i["link_length_mm"], i["proximal_stiffness"]),
            row(self.busy, self.status), self.message, self.note, self.outcome,
            self.command, row(self.json_button, self.mjcf_button),
            row(self.pin_button, self.unpin_button), self.compare, self.notes, width=330)
        plots = column(row(self.grasp_plot, self.history_plot), row(self.progress, self.play),
                       row(self.map_plot, column(self.q_plot, i["sigma"])))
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

    def _on_pin(self) -> None:
        if self.result is None or self.errors:
            return
        self.pinned = Pinned(self.controls, self.result, {k: v[0] for k, v in self.final.items()})
        self.unpin_button.disabled = False
        self.update()

    def _on_unpin(self) -> None:
        self.pinned = None
        self.unpin_button.disabled = True
        self.update()

    def set_controls(self, **values: Any) -> None:
        """Set several controls at once, with one redraw."""
        self._holding = True
        try:
            for name, value in values.items():
                (self.selects[name] if name in self.selects else self.inputs[name]).value = value
        finally:
            self._holding = False
        self.update()

    # -- redraw -------------------------------------------------------------------------------
    def read_controls(self) -> Controls:
        """The controls as the page shows them (not yet validated)."""
        values: dict[str, Any] = {name: w.value for name, w in self.inputs.items()}
        values.update({name: w.value for name, w in self.selects.items()})
        return Controls(**values)

    @without_property_validation  # the page's own values, of the types its sources were built with
    def update(self) -> None:
        """Validate the controls, compute the grasp, redraw in one patch; show the bad fields instead if any."""
        start = time.perf_counter()
        controls = self.read_controls()
        self.inputs["travel"].disabled = controls.scenario != "1a"
        self._count += 1
        self._stale_view = False
        self.doc.hold("combine")
        try:
            self.errors = field_errors(controls)
            if self.errors:
                self._stale(controls, [field_message(n, e, getattr(controls, n)) for n, e in self.errors.items()])
                return
            try:
                result = run_grasp(controls)
            except UnderactError as exc:
                self._stale(controls, [f"Not computed: {exc}"])
                return
            computed = time.perf_counter()
            self.controls, self.result = controls, result
            self._say("message", "")
            self._draw_result(controls, result)
            self._request_maps(controls)
            self._queue_export()
            done = time.perf_counter()
            timing = Timing(1e3 * (computed - start), 1e3 * (done - computed))
            self.timings.append(timing)
            self._say("status", f"#{self._count} answered on the server in {timing.total_ms:.0f} ms "
                                f"(grasp {timing.compute_ms:.0f} ms, patch {timing.update_ms:.0f} ms)")
        finally:
            self._flush()
            self.doc.unhold()

    def _say(self, name: str, text: str) -> None:
        """Set one of the page's texts (sent with the others by :meth:`_flush`)."""
        self._texts[name] = text

    def text(self, name: str) -> str:
        """The HTML of one of the page's texts as the browser shows it (see :data:`TEXTS`)."""
        return str(self.report.data[name][0])

    def _flush(self) -> None:
        """Send the texts, the bad fields and the stale flag in one change of the report source.

        The browser writes them into the page itself: a Div's text or a widget's
        CSS class changed through Bokeh re-lays out the whole page (100-400 ms
        in Chromium), writing the same into the DOM does not. Before the page
        is first shown the models hold them, so that the page loads with them.
        """
        bad = sorted(self.errors)
        if not self._shown:
            for name in TEXTS:
                getattr(self, name).text = self._texts[name]
            for name, w in (*self.inputs.items(), *self.selects.items()):
                w.css_classes = ["bad"] if name in bad else []
            for p in (self.grasp_plot, self.history_plot, self.map_plot, self.q_plot):
                p.css_classes = ["stale"] if self._stale_view else []
        self.report.data = {**{k: [v] for k, v in self._texts.items()}, "bad": [bad],
                            "stale": [self._stale_view], "query": [self._query]}

    def _stale(self, controls: Controls, lines: list[str]) -> None:
        """Keep the last drawing, greyed and marked stale, with every problem named."""
        self._say("message", "Not computed, the drawing is of the last valid design:<br>"
                  + "<br>".join(html.escape(line) for line in lines))
        self._stale_view = True
        self.grasp_title.text = "stale: the last valid design (fix the fields in red)"
        self._say("status", f"#{self._count}: {len(lines)} invalid field(s)")

    def _draw_result(self, controls: Controls, result: GraspResult) -> None:
        hw = controls.hardware()
        unit = hw.force_unit
        t = result.trace
        force = "not simulated" if result.max_force is None else f"{result.max_force:.4g}"
        newtons = "" if result.max_force is None else f" = {hw.to_newtons(result.max_force):.3g} N"
        law = "" if result.mechanics == "paper" else f" ({result.contact_law} law)"
        self.grasp_title.text = (f"scenario {result.scenario}, {result.mechanics}{law}: "
                                 f"{result.outcome.name.lower()}, max F_Ru l/k1 = {force}")
        self._say("outcome", f"<p name='outcome-text'>{html.escape(describe(result))}</p>"
                             f"<p>max F_Ru l/k1 = <b class='max-force'>{force}</b>{newtons} "
                             f"(limit {hw.to_newtons(result.hand.force_limit):.3g} N at l = "
                             f"{1e3 * hw.link_length:g} mm, k1 = {hw.proximal_stiffness:g} N m/rad)</p>")
        # history: curves, fixed ranges (no auto-ranging in the browser), events in rows
        if t.progress.size:
            loaded = np.any(t.normal > 0, axis=0)
            columns = {f"n{k + 1}": np.where(loaded[k], t.normal[:, k], np.nan) for k in range(4)}
            self.history.data = {"s": t.progress, "total": t.force_magnitude, **columns}
            top = max(float(np.max(t.force_magnitude)), float(np.max(t.normal)), result.hand.force_limit)
            x_end = max(float(t.progress[-1]), 1e-3)
        else:
            self.history.data = {"s": [], "total": [], "n1": [], "n2": [], "n3": [], "n4": []}
            top, x_end = result.hand.force_limit, 1.0
        pinned = self.pinned
        if pinned is not None and pinned.result.trace.progress.size:
            pt = pinned.result.trace
            top = max(top, float(np.max(pt.force_magnitude)))
            x_end = max(x_end, float(pt.progress[-1]))
        events = [(e.progress, e.name) for e in result.events]
        placed = label_rows(events, x_end * 1.02)
        rows = 1 + max((k for _, k, _ in placed), default=-1)
        y_of = [top * (1.04 + LABEL_ROW * k) for _, k, _ in placed]
        self.events.data = {"s": [s for s, _ in events], "top": y_of,
                            "x": [s + (0.01 if a == "left" else -0.01) * x_end for (s, _, a) in placed],
                            "y": y_of, "name": [n for _, n in events], "align": [a for _, _, a in placed]}
        y_end = top * (1.04 + LABEL_ROW * (rows + 0.5))
        self.history_x.end = x_end * 1.02
        self.history_y.end = y_end
        self.newtons.end = y_end * unit
        self.limit.location = result.hand.force_limit
        # frames for the slider and play, and the final state drawn by the server
        self._draw_frames(result)
        end = float(self.frames.data["progress"][-1])
        self.progress.end = max(end, SLIDER_STEP)
        self.progress.disabled = end == 0
        self.progress.value = self.progress.end
        self.marker.data = {"x": [result.hand.torque_ratio], "y": [abs(result.obj.offset)]}
        self.q_marker.data = {"x": [result.hand.torque_ratio], "y": [result.obj.radius]}
        self._draw_pinned()
        self._say("command", "<b>this design on the command line:</b><br><code>"
                  f"{html.escape(cli_line(controls))}</code>")
        self._query = to_query(controls)

    def _send_export(self) -> None:
        """Put the design's files in the export source (the buttons save them in the browser).

        A served page gets them in a patch of their own, EXPORT_DELAY_MS after the
        answer (once for a quick run of changes): they are a third of the server's
        time of an answer, and nothing on the page waits for them.
        """
        self._export_queued = False
        controls, result = self.controls, self.result
        if result is None or self._exported == controls:
            return
        self._exported = controls
        self.export.data = {"stem": [f"underact-r{float(controls.radius):g}-xc{float(controls.offset):g}-"
                                     f"tr{float(controls.torque_ratio):g}-s{controls.scenario}"],
                            "json": [design_json(controls, result)], "mjcf": [self._mjcf(controls)]}

    def _queue_export(self) -> None:
        if self.doc.session_context is None:  # no server to send a second patch: at once
            self._send_export()
        elif not self._export_queued:
            self._export_queued = True
            self.doc.add_timeout_callback(self._send_export, EXPORT_DELAY_MS)

    def _mjcf(self, controls: Controls) -> str:
        """The design's MJCF, or a comment saying why there is none."""
        try:
            return model.design_mjcf(controls)
        except UnderactError as exc:
            return f"<!-- no MJCF for this design: {html.escape(str(exc))} -->"

    def _draw_frames(self, result: GraspResult) -> None:
        """Send every frame of the grasp as flat numeric columns (binary in the patch, NaN: nothing drawn)."""
        s = force_scale(result) if result.trace.progress.size else 1.0
        fr = frames(result)
        a = model.frame_arrays(result, fr, s)
        centre = np.array(result.object_center, dtype=float)
        n = fr.progress.size
        force = a["force"]
        magnitude = np.hypot(force[:, 0], force[:, 1])
        pushed = (magnitude > 0) & bool(np.all(np.isfinite(centre)))
        arrow = np.where(pushed[:, None], np.concatenate([np.broadcast_to(centre, (n, 2)), centre + s * force],
                                                         axis=1), np.nan)
        # one row per frame in the order of FRAME_COLUMNS
        xy = np.concatenate([a["finger1"].reshape(n, 6), a["finger2"].reshape(n, 6),
                             np.concatenate([a["contact"], a["tip"]], axis=2).reshape(n, 16), arrow], axis=1)
        events = [(e.progress, e.name) for e in result.events]
        labels = [f"τ/k1 = {p:.3f}, |F_Ru| l/k1 = {f:.3g}  {last_event(events, float(p))}"
                  for p, f in zip(fr.progress, magnitude, strict=True)]
        self.frames.data = {"progress": fr.progress, "xy": xy, "label": labels}
        shown = bool(np.all(np.isfinite(centre)))
        _set_data(self.body, {"x": [float(centre[0])], "y": [float(centre[1])], "r": [result.obj.radius]}
                  if shown else {"x": [], "y": [], "r": []})
        # The final state, drawn by the browser at the slider's end; before the page is first shown
        # the sources hold it, after that the browser draws every instant from the frames.
        touching = np.isfinite(a["contact"][-1, :, 0])
        last = {"f1x": [a["finger1"][-1, :, 0].tolist()], "f1y": [a["finger1"][-1, :, 1].tolist()],
                "f2x": [a["finger2"][-1, :, 0].tolist()], "f2y": [a["finger2"][-1, :, 1].tolist()],
                "cx": [a["contact"][-1, touching, 0].tolist()], "cy": [a["contact"][-1, touching, 1].tolist()],
                "ux": [a["tip"][-1, touching, 0].tolist()], "uy": [a["tip"][-1, touching, 1].tolist()]}
        self.final = last
        if not self._shown:
            self.fingers.data = {"xs": [last["f1x"][0], last["f2x"][0]], "ys": [last["f1y"][0], last["f2y"][0]],
                                 "colour": list(FINGER_COLOURS)}
            self.joints.data = {"x": [*last["f1x"][0][:2], *last["f2x"][0][:2]],
                                "y": [*last["f1y"][0][:2], *last["f2y"][0][:2]],
                                "colour": [FINGER_COLOURS[0]] * 2 + [FINGER_COLOURS[1]] * 2}
            self.contact_arrows.data = {"x0": last["cx"][0], "y0": last["cy"][0], "x1": last["ux"][0],
                                        "y1": last["uy"][0]}
            self.total_arrow.data = {end: [float(arrow[-1, k])] if pushed[-1] else []
                                     for k, end in enumerate(("x0", "y0", "x1", "y1"))}
            self.instant.data = {"x": [-2.05], "y": [2.22], "text": [labels[-1]]}
            self.now.data = {"x": [float(fr.progress[-1])] * 2, "y": [0.0, self.history_y.end]}
        crossing = fingers_overlap({"progress": fr.progress,
                                    "f1x": a["finger1"][..., 0], "f1y": a["finger1"][..., 1],
                                    "f2x": a["finger2"][..., 0], "f2y": a["finger2"][..., 1]})
        self._say("note", "" if crossing is None else
                          f"Note: from τ/k1 = {crossing:.3f} the fingers' links overlap in the drawing. "
                          "The paper's fingers are slightly offset out of the plane, so overlapping links "
                          "do not touch each other (Section 2.3); the model ignores finger-finger contact.")

    def _draw_pinned(self) -> None:
        p = self.pinned
        changed = p is not self._pinned_drawn
        self._pinned_drawn = p
        if p is None:
            if changed:
                self.pinned_fingers.data = {"xs": [], "ys": []}
                self.pinned_body.data = {"x": [], "y": [], "r": []}
                self.pinned_marker.data = {"x": [], "y": []}
                self.pinned_history.data = {"s": [], "total": []}
            self._say("compare", "")
            return
        same_map = (p.controls.with_values(torque_ratio=0, offset=0, sigma=0)
                    == self.controls.with_values(torque_ratio=0, offset=0, sigma=0))
        marker = ({"x": [p.result.hand.torque_ratio], "y": [abs(p.result.obj.offset)]}
                  if same_map else {"x": [], "y": []})
        if marker != self.pinned_marker.data:
            self.pinned_marker.data = marker
        self._say("compare", self._comparison(p))
        if not changed:
            return
        pt = p.result.trace
        self.pinned_history.data = {"s": pt.progress, "total": pt.force_magnitude}
        f = p.final
        self.pinned_fingers.data = {"xs": [f["f1x"], f["f2x"]], "ys": [f["f1y"], f["f2y"]]}
        centre = p.result.object_center
        self.pinned_body.data = ({"x": [centre[0]], "y": [centre[1]], "r": [p.result.obj.radius]}
                                 if all(map(math.isfinite, centre)) else {"x": [], "y": [], "r": []})

    def _comparison(self, p: Pinned) -> str:
        """A table: the fields that differ, the outcomes and the peak forces (k1/l and N)."""
        assert self.result is not None
        a, b = p.controls.values(), self.controls.values()
        rows = [(NUMERIC_FIELDS[k][1] if k in NUMERIC_FIELDS else k, a[k], b[k]) for k in a if a[k] != b[k]]

        def force(c: Controls, r: GraspResult) -> str:
            if r.max_force is None:
                return "n/a"
            return f"{r.max_force:.4g} ({c.hardware().to_newtons(r.max_force):.3g} N)"
        rows += [("outcome", p.result.outcome.name.lower(), self.result.outcome.name.lower()),
                 ("max F_Ru l/k1", force(p.controls, p.result), force(self.controls, self.result))]
        body = "".join(f"<tr><td>{html.escape(str(n))}</td><td>{html.escape(_fmt(x))}</td>"
                       f"<td>{html.escape(_fmt(y))}</td></tr>" for n, x, y in rows)
        return ("<table name='comparison' style='border-collapse:collapse'><tr><th></th><th>pinned "
                "(dashed)</th><th>current</th></tr>" + body + "</table>")

    # -- maps ---------------------------------------------------------------------------------
    def _request_maps(self, controls: Controls) -> None:
        fmap = force_map_cached(controls)
        if fmap is None and self._executor is None:
            fmap = force_map(controls)
        if fmap is not None:
            self._draw_map(controls, fmap)
        else:
            self.map_title.text = f"computing the force map of r/l = {float(controls.radius):g}…"
            self._submit("map", model.compute_map_for, (controls,), lambda c, m: self._draw_map(c, m))
        self._request_quality(controls)

    def _request_quality(self, controls: Controls) -> None:
        if self._executor is None or model.sizes_cached(controls):
            self._draw_quality(controls, quality_map(controls))
            return
        self.q_title.text = "computing the Q map (every object size)…"
        self._submit("quality", model.compute_sizes_for, (controls,),
                     lambda c, _: self._draw_quality(c, quality_map(c)))

    def _submit(self, kind: str, job: Callable[..., Any], args: tuple[Any, ...],
                then: Callable[[Controls, Any], None]) -> None:
        """Compute ``job(*args)`` on the executor, then draw with ``then`` if the page still wants it."""
        assert self._executor is not None
        controls = args[0]
        key = model.hand_key(controls) + ((float(controls.radius),) if kind == "map" else ())
        if self._pending.get(kind) == key:
            return
        self._pending[kind] = key
        future = self._executor.submit(job, *args)

        def arrived(done: Future[Any]) -> None:
            def apply() -> None:
                if self._pending.get(kind) == key:
                    self._pending.pop(kind)
                try:
                    value = model.store(kind, controls, done.result())
                except Exception as exc:  # the worker's failure, shown rather than lost
                    self._say("message", html.escape(f"{kind} not computed: {exc}"))
                    self._flush()
                    return
                if not self.errors and model.hand_key(self.controls) == model.hand_key(controls):
                    self.doc.hold("combine")
                    try:
                        then(controls, value)
                    finally:
                        self.doc.unhold()
            self.doc.add_next_tick_callback(apply)
        future.add_done_callback(arrived)

    def _draw_map(self, controls: Controls, fmap: ForceMap) -> None:
        if float(controls.radius) != float(self.controls.radius):
            return
        self.map_title.text = (f"max F_Ru l/k1 over τr/kr and x_c, r/l = {float(controls.radius):g}, "
                               f"scenario {controls.scenario}, {controls.mechanics} (click: select)")
        if fmap is self.fmap:
            return
        self.fmap = fmap
        enveloped = is_enveloped(fmap.outcome)
        dtr = float(np.diff(fmap.torque_ratio).min())
        dxc = float(np.diff(fmap.offset).min())
        self.cells.data = {"image": [np.where(enveloped, fmap.max_force, np.nan)],
                           "x": [float(fmap.torque_ratio[0]) - dtr / 2], "y": [float(fmap.offset[0]) - dxc / 2],
                           "dw": [dtr * fmap.torque_ratio.size], "dh": [dxc * fmap.offset.size]}
        self.mapper.high = fmap.force_limit
        # As Fig. 9: up to a little above the largest enveloped offset.
        xc = np.broadcast_to(fmap.offset[:, None], fmap.outcome.shape)
        top = float(xc[enveloped].max(initial=0.0))
        self.map_y.start = -dxc / 2
        self.map_y.end = min(float(fmap.offset[-1]), top * (1 + MAP_HEADROOM) + dxc) + dxc / 2

    def _draw_quality(self, controls: Controls, q: QualityMap) -> None:
        self.q_title.text = (f"Q = Q_xcmax/Q_FRu at σ/l = {q.sigma:g}, x_t = {q.x_t:g}, "
                             f"scenario {controls.scenario}, {controls.mechanics}")
        if q is self.qmap:
            return
        self.qmap = q
        if q.radius.size == 0:
            self.q_cells.data = {"image": [], "x": [], "y": [], "dw": [], "dh": []}
            self.q_title.text = "Q map: the hand holds none of the sizes"
            return
        dtr = float(np.diff(q.torque_ratio).min())
        dr = float(np.diff(q.radius).min()) if q.radius.size > 1 else 0.1
        self.q_cells.data = {"image": [q.q], "x": [float(q.torque_ratio[0]) - dtr / 2],
                             "y": [float(q.radius[0]) - dr / 2], "dw": [dtr * q.torque_ratio.size],
                             "dh": [dr * q.radius.size]}
        self.q_mapper.high = float(np.nanmax(q.q)) if np.any(q.q > 0) else 1.0
        best = [(q.best(float(r)), float(r)) for r in q.radius]
        self.q_best.data = {"x": [b for b, _ in best if b is not None], "y": [r for b, r in best if b is not None]}


def _set_data(source: ColumnDataSource, data: dict[str, list[Any]]) -> None:
    """Replace a small source's data of plain lists, unless it holds that already (nothing to send or repaint)."""
    if source.data != data:
        source.data = data


def _fmt(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def make_document(doc: Document, executor: Executor | None = None) -> None:
    """Build the explorer into ``doc`` (a Bokeh server application handler).

    The controls start from the page's address (``?radius=0.5&offset=0.1...``,
    the names of :class:`~underact.explore.model.Controls`) when it has any.
    """
    arguments: Mapping[str, Any] = {}
    context = doc.session_context
    request = getattr(context, "request", None)  # a served session's HTTP request
    if request is not None:
        arguments = request.arguments
    controls, ignored = model.from_query(arguments)
    notes = tuple(f"address argument ignored: {x}" for x in ignored)
    Explorer(doc, controls, executor=executor, url_state=context is not None, notes=notes)

