"""The reproduce report: what each figure shows, and the paper's claims checked.

The report is built once as a list of blocks (headings, paragraphs, tables,
figures) and rendered twice: ``report.md`` links the PNG files beside it,
``report.html`` embeds them as base64. Every number in it is read from the
sweep and quality Datasets or the claim verdicts.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .. import __version__
from ..core.outcomes import Outcome, is_enveloped
from ..io import write_text
from ..parameters import dollar_howe_2011 as dh
from ..quality import best, figure12_curves
from .claims import AVERAGE_GOOD_ABOVE, ClaimResult
from .pipeline import (
    FIG10_RADIUS,
    FIG10_SIGMA,
    FIG11_RADII,
    FIG12_RADII,
    FIG12_SIGMA,
    Results,
    pick_cases,
)


@dataclass(frozen=True)
class Heading:
    text: str
    level: int = 2


@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Table:
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


@dataclass(frozen=True)
class Image:
    stem: str
    caption: str


Block = Heading | Paragraph | Table | Image


def verdict(holds: bool) -> str:
    """The report's wording of a verdict."""
    return "holds" if holds else "does not hold"


def _fmt(values: Iterable[float]) -> str:
    return ", ".join(f"{v:g}" for v in values)


def _argmax(q: xr.DataArray) -> dict[str, float]:
    """Coordinates and value of the maximum of a finite-valued array."""
    flat = int(np.nanargmax(q.values))
    index = np.unravel_index(flat, q.shape)
    return {**{str(d): float(q[d].values[i]) for d, i in zip(q.dims, index, strict=True)},
            "value": float(q.values[index])}


def describe_force_map(ds: xr.Dataset, figure: str) -> str:
    """Paragraph for Fig. 9 or 14: ranges, force-limited share and in-limit forces."""
    code = ds["outcome"]
    env = xr.apply_ufunc(is_enveloped, code)
    limited = (code == Outcome.FORCE_LIMIT).sum() / env.sum() if int(env.sum()) else np.nan
    ok = ds["max_force"].where(code == Outcome.SUCCESS)
    tr = ds["torque_ratio"].values
    ranges = "; ".join(
        f"r/l = {float(r):g}: {float(ds['x_cmax'].sel(r=r)[0]):.3g} to {float(ds['x_cmax'].sel(r=r)[-1]):.3g}"
        for r in ds["r"].values)
    forces = (f"in-limit forces span {float(ok.min()):.3g} to {float(ok.max()):.3g}"
              if int(ok.count()) else "no grasp stays within the force limit")
    return (f"{figure} maps the maximum unbalanced force of scenario {ds.attrs['scenario']} for "
            f"r/l = {_fmt(ds['r'].values)} over tau_r/k_r = {tr[0]:g}..{tr[-1]:g} and "
            f"x_c/l = {float(ds['x_c'][0]):g}..{float(ds['x_c'][-1]):g}. "
            f"{int(env.sum())} of {env.size} grid points envelop the object; "
            f"{float(limited):.1%} of those exceed the force limit {ds.attrs['force_limit']:g} "
            f"(black) and {forces}. The successful range x_cmax (envelope rule, blue line) from "
            f"tau_r/k_r = {tr[0]:g} to {tr[-1]:g}: {ranges}.")


def describe_fig10(q: xr.Dataset) -> str:
    """Paragraph for Fig. 10: where force and range quality are best."""
    sel = {"r": FIG10_RADIUS, "sigma": FIG10_SIGMA}
    f = q["Q_FRu"].sel(sel).transpose("torque_ratio", "x_t")
    low = _argmax(-f)
    high = _argmax(q["Q_xcmax"].sel(sel).transpose("torque_ratio", "x_t"))
    return (f"Fig. 10 shows the two quality measures for r/l = {FIG10_RADIUS:g}, "
            f"sigma/l = {FIG10_SIGMA:g}. The weighted force Q_FRu is lowest, {-low['value']:.3g}, "
            f"at tau_r/k_r = {low['torque_ratio']:g}, x_t/l = {low['x_t']:g}, and ranges up to "
            f"{float(f.max()):.3g}; the range quality Q_xcmax is highest, {high['value']:.3g}, at "
            f"tau_r/k_r = {high['torque_ratio']:g}, x_t/l = {high['x_t']:g}.")


def fig11_table(q: xr.Dataset) -> Table:
    """Optimum (tau_r/k_r, x_t/l) of every panel of Fig. 11."""
    rows = []
    for r in FIG11_RADII:
        rows.append((f"r/l = {r:g}",) + tuple(
            "tau_r/k_r = {torque_ratio:g}, x_t/l = {x_t:g} (Q = {value:.3g})".format(
                **_argmax(q["Q"].sel(r=r, sigma=s).transpose("torque_ratio", "x_t")))
            for s in dh.SIGMAS))
    recs = [best(q, s) for s in dh.SIGMAS]
    rows.append(("normalised average",) + tuple(
        f"tau_r/k_r = {c.fixed_target_torque_ratio:g}, x_t/l = {c.fixed_target:g} "
        f"({c.fixed_target_quality:.3f})" for c in recs))
    return Table(("panel",) + tuple(f"sigma/l = {s:g}" for s in dh.SIGMAS), tuple(rows))


def describe_fig12(q: xr.Dataset) -> str:
    """Paragraph for Fig. 12: per-size optima, mean and best worst case."""
    rec = best(q, FIG12_SIGMA)
    curves = figure12_curves(q, FIG12_SIGMA)
    per = "; ".join(f"r/l = {c.r:g} at {c.torque_ratio:g}" for c in rec.per_size
                    if np.isclose(FIG12_RADII, c.r).any())
    above = curves["mean"].where(curves["torque_ratio"] > AVERAGE_GOOD_ABOVE, drop=True)
    return (f"Fig. 12 plots, for sigma/l = {FIG12_SIGMA:g}, the best-target quality of each size "
            f"normalised to its maximum. Optima: {per}. The mean over "
            f"{curves['r'].size} sizes peaks at tau_r/k_r = {rec.average_torque_ratio:g} "
            f"({rec.average_quality:.2f}) and stays between {float(above.min()):.2f} and "
            f"{float(above.max()):.2f} above tau_r/k_r = {AVERAGE_GOOD_ABOVE:g}; the minimum over sizes (best worst "
            f"case) peaks at tau_r/k_r = {rec.worst_case_torque_ratio:g}, where every size reaches "
            f"{rec.worst_case_quality:.0%} of its own maximum.")


def describe_fig13(q_travel: xr.Dataset, q_none: xr.Dataset) -> str:
    """Paragraph for Fig. 13: maximum Q and its location with and without travel."""
    parts = []
    for name, qd in (("with travel", q_travel), ("without travel", q_none)):
        m = _argmax(qd["Q"].sel(r=FIG10_RADIUS, sigma=FIG10_SIGMA).transpose("torque_ratio", "x_t"))
        parts.append(f"{name} the maximum Q is {m['value']:.3g} at tau_r/k_r = "
                     f"{m['torque_ratio']:g}, x_t/l = {m['x_t']:g}")
    return (f"Fig. 13 compares Q for r/l = {FIG10_RADIUS:g}, sigma/l = {FIG10_SIGMA:g} with a "
            f"forward travel y/l = {q_travel.attrs['travel']:g} after contact (scenario 1a) and "
            f"without (scenario 1): " + "; ".join(parts) + ".")


def describe_gallery(ds: xr.Dataset) -> str:
    """Paragraph for the gallery: the grasps drawn."""
    cases = "; ".join(f"{c.outcome.name.lower()} (r/l = {c.r:g}, x_c/l = {c.x_c:g}, "
                      f"tau_r/k_r = {c.torque_ratio:g})" for c in pick_cases(ds))
    return ("The gallery draws, at the end of the grasp sequence, the median grid point of each "
            f"outcome found in the scenario 1 sweep: {cases}. Red arrows are contact forces on "
            "the object, the black arrow the unbalanced force.")


def claims_table(claims: Sequence[ClaimResult]) -> Table:
    """The claims table: id, the paper's words, our numbers, verdict."""
    return Table(("claim", "paper's wording", "our number(s)", "verdict"),
                 tuple((c.id, f'"{c.paper_wording}"', c.measured, verdict(c.holds)) for c in claims))


def range_rule_tables(results: Results) -> tuple[Table, Table]:
    """Headline results and claim verdicts under each range rule (OPEN-QUESTIONS 7)."""
    rules = tuple(results.quality)
    rows = []
    for s in dh.SIGMAS:
        recs = [best(results.quality[rule]["1"], s) for rule in rules]
        rows.append((f"best torque ratio, normalised average, sigma/l = {s:g}",) + tuple(
            f"{r.fixed_target_torque_ratio:g} (x_t/l = {r.fixed_target:g})" for r in recs))
    recs = [best(results.quality[rule]["1"], FIG12_SIGMA) for rule in rules]
    rows.append((f"Fig. 12 best worst case, sigma/l = {FIG12_SIGMA:g}",) + tuple(
        f"{r.worst_case_torque_ratio:g} ({r.worst_case_quality:.0%})" for r in recs))
    rows.append(("median x_cmax over (r, tau_r/k_r), scenario 1",) + tuple(
        f"{float(results.sweeps['1'][v].median()):.3g}" for v in ("x_cmax", "x_cmax_strict")))
    rows.append(("claims that hold",) + tuple(
        f"{sum(c.holds for c in results.claims[rule])} of {len(results.claims[rule])}"
        for rule in rules))
    headline = Table(("result",) + tuple(f"{rule} rule" for rule in rules), tuple(rows))
    per_claim = Table(
        ("claim",) + tuple(f"{rule} rule" for rule in rules) + ("strict rule: our number(s)",),
        tuple((cs[0].id,) + tuple(verdict(c.holds) for c in cs) + (cs[-1].measured,)
              for cs in zip(*(results.claims[rule] for rule in rules), strict=True)))
    return headline, per_claim


#: What each model-option variant of :data:`underact.paper.pipeline.VARIANTS` changes.
VARIANT_NOTES = {
    "wrap": "side_contact = wrap: link 4 touching along its side before link 3 is assumed to "
            "roll into contact without loading the object (OPEN-QUESTIONS 4)",
    "paper-two-link": "distal_force = paper: the two-link balance as printed, F_N2 = tau2/a2 and "
                      "no a2 F_N2 moment about joint 1 (OPEN-QUESTIONS 9)",
}


def variant_table(results: Results) -> Table:
    """Claim verdicts under the default model and under each model-option variant."""
    names = tuple(results.variants)
    rows = []
    for k, c in enumerate(results.claims["envelope"]):
        cells = [c.id, verdict(c.holds)]
        for name in names:
            v = results.variants[name][k]
            cells.append(f"{verdict(v.holds)}: {v.measured}")
        rows.append(tuple(cells))
    return Table(("claim", "default") + names, tuple(rows))


def blocks(results: Results, figures: Mapping[str, Sequence[Path]]) -> list[Block]:
    """The whole report, in order."""
    s1, s2 = results.sweeps["1"], results.sweeps["2"]
    q = results.quality["envelope"]
    g = s1["x_c"].values, s1["torque_ratio"].values
    claims = results.claims["envelope"]
    headline, per_claim = range_rule_tables(results)
    out: list[Block] = [
        Heading("underact reproduce: Dollar & Howe (2011), Figures 9-14 and Section 3 claims", 1),
        Paragraph(f"{dh.CITATION} Computed with underact {__version__}"
                  f"{' in quick mode (coarse grids)' if results.quick else ''}: "
                  f"r/l = {_fmt(s1['r'].values)}; x_c/l = {g[0][0]:g}..{g[0][-1]:g} in "
                  f"{g[0].size} steps; tau_r/k_r = {g[1][0]:g}..{g[1][-1]:g} in {g[1].size} steps; "
                  f"sigma/l = {_fmt(dh.SIGMAS)}; x_t/l = {dh.TARGETS[0]:g}..{dh.TARGETS[-1]:g}. "
                  "Unless stated otherwise the successful range uses the envelope rule: "
                  "force-limited grasps count inside x_cmax (OPEN-QUESTIONS 7)."
                  + (f" Model options: {results.options}." if results.options else "")),
        Heading("Figures"),
        Image("fig09", "Fig. 9: maximum unbalanced force, scenario 1"),
        Paragraph(describe_force_map(s1, "Fig. 9")),
        Image("fig10", "Fig. 10: force quality and range quality"),
        Paragraph(describe_fig10(q["1"])),
        Image("fig11", "Fig. 11: overall quality Q"),
        Paragraph("Fig. 11 shows Q per size and spread, each panel on its own scale, and the "
                  "normalised average over all sizes (last row). The optimum of each panel:"),
        fig11_table(q["1"]),
        Image("fig12", "Fig. 12: normalised best-target quality"),
        Paragraph(describe_fig12(q["1"])),
        Image("fig13", "Fig. 13: quality with and without forward travel"),
        Paragraph(describe_fig13(q["1a"], q["1"])),
        Image("fig14", "Fig. 14: maximum unbalanced force, scenario 2"),
        Paragraph(describe_force_map(s2, "Fig. 14")),
        Image("gallery", "Gallery: single grasps at their final state"),
        Paragraph(describe_gallery(s1)),
        Heading("Claims of Section 3"),
        Paragraph(f"{sum(c.holds for c in claims)} of {len(claims)} claims hold (envelope rule)."),
        claims_table(claims),
        Heading("Tolerances", 3),
        Table(("claim", "what the verdict requires"),
              tuple((c.id, str(c.details["tolerance"])) for c in claims)),
        Heading("Range rule: how much OPEN-QUESTIONS 7 moves the results"),
        Paragraph("Envelope rule: a grasp that envelops the object but exceeds the force limit "
                  "(black in Figs. 9, 14) counts inside the successful range. Strict rule: only "
                  "grasps within the force limit count."),
        headline,
        per_claim,
    ]
    if results.variants:
        out += [
            Heading("Model options: how much the other readings move the claims"),
            Paragraph("Each claim checked again (envelope rule) with one model option changed; "
                      "docs/model.md argues for the defaults. "
                      + "; ".join(f"{n}: {VARIANT_NOTES.get(n, n)}" for n in results.variants) + ". "
                      + "Claims that hold: default "
                      + f"{sum(c.holds for c in claims)} of {len(claims)}, "
                      + ", ".join(f"{n} {sum(c.holds for c in v)} of {len(v)}"
                                  for n, v in results.variants.items()) + "."),
            variant_table(results),
        ]
    return [b for b in out if not isinstance(b, Image) or b.stem in figures]


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def to_markdown(content: Sequence[Block]) -> str:
    """Render blocks as Markdown; figures link the PNG files beside the report."""
    lines: list[str] = []
    for b in content:
        if isinstance(b, Heading):
            lines += ["#" * b.level + " " + b.text, ""]
        elif isinstance(b, Paragraph):
            lines += [b.text, ""]
        elif isinstance(b, Image):
            lines += [f"![{b.caption}]({b.stem}.png)", "", f"*{b.caption}* ([SVG]({b.stem}.svg))", ""]
        else:
            lines += ["| " + " | ".join(map(_md_cell, b.header)) + " |",
                      "|" + "---|" * len(b.header)]
            lines += ["| " + " | ".join(map(_md_cell, row)) + " |" for row in b.rows]
            lines.append("")
    return "\n".join(lines)


_CSS = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.45;color:#222}"
        "table{border-collapse:collapse;margin:1em 0;font-size:0.9em}"
        "td,th{border:1px solid #bbb;padding:4px 8px;vertical-align:top;text-align:left}"
        "th{background:#eee}img{max-width:100%}figure{margin:1.5em 0}"
        "td.holds{background:#e3f4e3}td.fails{background:#f8e1e1}")


def to_html(content: Sequence[Block], directory: Path) -> str:
    """Render blocks as a standalone HTML page with the PNG figures embedded."""
    body = []
    for b in content:
        if isinstance(b, Heading):
            body.append(f"<h{b.level}>{html.escape(b.text)}</h{b.level}>")
        elif isinstance(b, Paragraph):
            body.append(f"<p>{html.escape(b.text)}</p>")
        elif isinstance(b, Image):
            data = base64.b64encode((directory / f"{b.stem}.png").read_bytes()).decode("ascii")
            body.append(f'<figure><img alt="{html.escape(b.caption)}" '
                        f'src="data:image/png;base64,{data}"><figcaption>'
                        f"{html.escape(b.caption)}</figcaption></figure>")
        else:
            head = "".join(f"<th>{html.escape(h)}</th>" for h in b.header)
            rows = "".join(
                "<tr>" + "".join(_html_cell(c) for c in row) + "</tr>" for row in b.rows)
            body.append(f"<table><tr>{head}</tr>{rows}</table>")
    return ("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>underact reproduce</title>"
            f"<style>{_CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n")


def _html_cell(text: str) -> str:
    cls = {verdict(True): " class='holds'", verdict(False): " class='fails'"}.get(text, "")
    return f"<td{cls}>{html.escape(text)}</td>"


def write_report(results: Results, figures: Mapping[str, Sequence[Path]],
                 out: Path) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``.

    Parameters
    ----------
    results : the sweeps, quality measures and claim verdicts.
    figures : figure stem -> files written (PNG files must exist in ``out``).
    out : output folder.

    Returns
    -------
    (Path, Path)
        The Markdown and HTML reports.
    """
    content = blocks(results, figures)
    md, page = out / "report.md", out / "report.html"
    write_text(to_markdown(content), md)
    write_text(to_html(content, out), page)
    return md, page
