"""The reproduce report: what each figure shows, and the paper's claims checked.

The report is built once as a list of blocks (headings, paragraphs, tables,
figures) and rendered twice: ``report.md`` links the PNG files beside it,
``report.html`` embeds them as base64. Every number in it is read from the
sweep and quality Datasets or the claim verdicts.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .. import __version__
from ..core.outcomes import Outcome, is_enveloped
from ..io import write_text
from ..parameters import dollar_howe_2011 as dh
from ..parameters.dollar_howe_2011 import (
    FIG10_RADIUS,
    FIG10_SIGMA,
    FIG11_RADII,
    FIG12_RADII,
    FIG12_SIGMA,
)
from ..quality import best, figure12_curves
from .claims import AVERAGE_GOOD_ABOVE, FAILS, HOLDS, UNDEFINED, ClaimResult, _edge
from .claims import _num as _n
from .features import STRIPE_CELLS, map_features
from .results import Results, pick_cases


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


@dataclass(frozen=True)
class Links:
    """A sentence followed by links to files beside the report: (label, file name) pairs."""

    text: str
    links: tuple[tuple[str, str], ...]


Block = Heading | Paragraph | Table | Image | Links


def verdict(claim: ClaimResult) -> str:
    """The report's wording of a verdict: holds, does not hold or undefined."""
    return claim.verdict


def tally(claims: Sequence[ClaimResult]) -> str:
    """``"9 of 14 claims hold"``, with the undefined ones counted apart."""
    undefined = sum(not c.defined for c in claims)
    text = f"{sum(c.holds for c in claims)} of {len(claims)} claims hold"
    return text + (f", {undefined} undefined (computed from nothing, e.g. 0/0)" if undefined else "")


def _fmt(values: Iterable[float]) -> str:
    return ", ".join(f"{v:g}" for v in values)


def _argmax(q: xr.DataArray) -> dict[str, float]:
    """Coordinates and value of the maximum of a finite-valued array."""
    flat = int(np.nanargmax(q.values))
    index = np.unravel_index(flat, q.shape)
    return {**{str(d): float(q[d].values[i]) for d, i in zip(q.dims, index, strict=True)},
            "value": float(q.values[index])}


def _length(value: object) -> str:
    """A range x_cmax [l] in the report's words: "none" where the centre fails (NaN)."""
    v = float(value)  # type: ignore[arg-type]
    return f"{v:.3g}" if np.isfinite(v) else "none"


def describe_force_map(ds: xr.Dataset, figure: str) -> str:
    """Paragraph for Fig. 9 or 14: ranges, force-limited share and in-limit forces."""
    code = ds["outcome"]
    env = xr.apply_ufunc(is_enveloped, code)
    limited = (code == Outcome.FORCE_LIMIT).sum() / env.sum() if int(env.sum()) else np.nan
    ok = ds["max_force"].where(code == Outcome.SUCCESS)
    tr = ds["torque_ratio"].values
    ranges = "; ".join(
        f"r/l = {float(r):g}: {_length(ds['x_cmax'].sel(r=r)[0])} to {_length(ds['x_cmax'].sel(r=r)[-1])}"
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


def _counts(outcomes: Mapping[str, int], most: int = 3) -> str:
    """``"no envelope (368), fold (72), not converged (8)"``: the most frequent outcomes and their counts."""
    items = list(outcomes.items())
    text = ", ".join(f"{name} ({n})" for name, n in items[:most])
    rest = sum(n for _, n in items[most:])
    return text + (f", other ({rest})" if rest else "")


def _span(lo: float, hi: float) -> str:
    return f"{lo:g}" if lo == hi else f"{lo:g} to {hi:g}"


def describe_features(ds: xr.Dataset, figure: str) -> str:
    """Each feature of a force map traced to its outcomes (:func:`underact.paper.features.map_features`):
    pockets, islands and stripes, with their numbers."""
    pocket, island, stripe = map_features(ds)
    limit = float(ds.attrs["force_limit"])
    radii = lambda f: ", ".join(f"{r:g}" for r in f.radii)  # noqa: E731
    parts = [f"What the features of {figure} are (lower row: the outcome of every grasp)."]
    g = pocket.largest
    if g is None:
        parts.append("No pocket: the range never lies below the range of a larger torque ratio.")
    else:
        force = (f"their median maximum force {g.median_force:.3g} is {'over' if g.median_force > limit else 'within'} "
                 f"the limit {limit:g}, without envelopment" if np.isfinite(g.median_force) else "no force")
        dip = (f"; x_cmax falls there to {g.range_low:.3g}, from {g.range_after:.3g} at the next torque ratio"
               if np.isfinite(g.range_low) and np.isfinite(g.range_after) else "")
        parts.append(
            f"Pockets (hatched cells below the range a larger torque ratio still reaches, into which "
            f"the range line dives): {pocket.cells} grid points at r/l = {radii(pocket)}, ending as "
            f"{_counts(pocket.outcomes)}. The largest, at r/l = {g.r:g}, tau_r/k_r = "
            f"{_span(*g.torque_ratio)}, x_c/l = {_span(*g.x_c)} ({g.cells} points), ends as "
            f"{_counts(g.outcomes)}: {force}{dip}.")
    g = island.largest
    if g is None:
        parts.append("No island: no grasp envelops above the boundary.")
    else:
        parts.append(
            f"Islands (enveloping grasps above the boundary, cut off from the range): {island.cells} grid "
            f"points at r/l = {radii(island)}, {_counts(island.outcomes)} (black where force limit). "
            f"The largest, at r/l = {g.r:g}, tau_r/k_r = {_span(*g.torque_ratio)}, x_c/l = "
            f"{_span(*g.x_c)} ({g.cells} points, {_counts(g.outcomes)}, median maximum force "
            f"{g.median_force:.3g}), is cut off from the range by grasps that end as {_counts(g.gap_outcomes)}.")
    if stripe.cells:
        parts.append(
            f"Stripes (islands at most {STRIPE_CELLS} x_c steps thick): {stripe.runs} runs, "
            f"{stripe.cells} grid points at r/l = {radii(stripe)} ({_counts(stripe.outcomes)}), "
            f"alternating along x_c with {_counts(stripe.neighbours)}: neighbouring object positions "
            "end differently.")
    else:
        parts.append("No stripes.")
    return " ".join(parts)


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
        f"tau_r/k_r = {_n(c.fixed_target_torque_ratio)}, x_t/l = {_n(c.fixed_target)} "
        f"({_n(c.fixed_target_quality, '.3f')})" for c in recs))
    return Table(("panel",) + tuple(f"sigma/l = {s:g}" for s in dh.SIGMAS), tuple(rows))


def describe_fig12(q: xr.Dataset) -> str:
    """Paragraph for Fig. 12: per-size optima, mean and best worst case."""
    rec = best(q, FIG12_SIGMA)
    curves = figure12_curves(q, FIG12_SIGMA)
    per = "; ".join(f"r/l = {c.r:g} at {_n(c.torque_ratio)}" for c in rec.per_size
                    if np.isclose(FIG12_RADII, c.r).any())
    above = curves["mean"].where(curves["torque_ratio"] > AVERAGE_GOOD_ABOVE, drop=True)
    return (f"Fig. 12 plots, for sigma/l = {FIG12_SIGMA:g}, the best-target quality of each size "
            f"normalised to its maximum. Optima: {per}. The mean over "
            f"{curves['r'].size} sizes peaks at tau_r/k_r = {_n(rec.average_torque_ratio)} "
            f"({_n(rec.average_quality, '.2f')}) and stays between {float(above.min()):.2f} and "
            f"{float(above.max()):.2f} above tau_r/k_r = {AVERAGE_GOOD_ABOVE:g}; the minimum over sizes (best worst "
            f"case) peaks at tau_r/k_r = {_n(rec.worst_case_torque_ratio)}, where every size reaches "
            f"{_n(rec.worst_case_quality, '.0%')} of its own maximum.")


def describe_fig13(q_travel: xr.Dataset, q_none: xr.Dataset) -> str:
    """Paragraph for Fig. 13: maximum Q and its location with and without travel."""
    parts = []
    for name, qd in (("with travel", q_travel), ("without travel", q_none)):
        field = qd["Q"].sel(r=FIG10_RADIUS, sigma=FIG10_SIGMA).transpose("torque_ratio", "x_t")
        m = _argmax(field)
        if not m["value"] > 0:
            parts.append(f"{name} Q is 0 everywhere (no grasp range from the centre at any torque ratio)")
            continue
        parts.append(f"{name} the maximum Q is {m['value']:.3g} at tau_r/k_r = "
                     f"{m['torque_ratio']:g}{_edge(m['torque_ratio'], qd)}, x_t/l = {m['x_t']:g}")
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


def _bounds(q: xr.Dataset) -> tuple[float, float]:
    ratios = q["torque_ratio"].values
    return float(ratios.min()), float(ratios.max())


def _at_bound(value: float | None, q: xr.Dataset) -> bool:
    lo, hi = _bounds(q)
    return value is not None and bool(np.isfinite(value)) and q["torque_ratio"].size > 1 and bool(
        np.isclose(value, lo) or np.isclose(value, hi))


def bound_optima(quality: Mapping[str, xr.Dataset]) -> tuple[int, int, list[str]]:
    """The optimum torque ratios of one mechanics that lie on its grid's bound.

    Over scenarios 1, 2 and 1a and every sigma: the normalised average's optimum
    (Fig. 11 (d)), the mean and minimum curves' optima (Fig. 12) and each size's.

    Returns
    -------
    (int, int, list of str)
        How many optima lie on a bound, how many there are, and per scenario and
        sigma the ones on a bound in words.
    """
    on, total, words = 0, 0, []
    for scenario in ("1", "2", "1a"):
        if scenario not in quality:
            continue
        q = quality[scenario]
        for sigma in (float(v) for v in q["sigma"].values):
            rec = best(q, sigma)
            named = [("normalised average", rec.fixed_target_torque_ratio),
                     ("mean curve", rec.average_torque_ratio),
                     ("best worst case", rec.worst_case_torque_ratio)] if scenario != "1a" else []
            named += [(f"r/l = {c.r:g}", c.torque_ratio) for c in rec.per_size]
            defined = [(name, v) for name, v in named if v is not None]
            hits = [f"{name} at {v:g}" for name, v in defined if _at_bound(v, q)]
            on, total = on + len(hits), total + len(defined)
            if hits:
                words.append(f"scenario {scenario}, sigma/l = {sigma:g}: " + ", ".join(hits))
    return on, total, words


def rising_at_bound(q: xr.Dataset) -> str:
    """For the sizes whose optimum lies on the largest torque ratio of a grid that extends
    past the paper's figures: how much their best Q at that bound exceeds the best at the
    paper's largest torque ratio (poor sensing, scenario 1)."""
    lo, hi = _bounds(q)
    paper = dh.PAPER_TORQUE_RATIO_MAX
    if hi <= paper * (1 + 1e-9):
        return ""
    peak = q["Q"].sel(sigma=max(dh.SIGMAS)).max("x_t")
    parts = []
    for c in best(q, max(dh.SIGMAS)).per_size:
        if c.torque_ratio is not None and np.isclose(c.torque_ratio, hi):
            at_paper = float(peak.sel(r=c.r).sel(torque_ratio=paper, method="nearest"))
            ratio = float(peak.sel(r=c.r).sel(torque_ratio=hi)) / at_paper if at_paper > 0 else np.inf
            parts.append(f"{ratio:.2f} times that at {paper:g} for r/l = {c.r:g}" if np.isfinite(ratio)
                         else f"positive for r/l = {c.r:g}, which has no Q at {paper:g}")
    if not parts:
        return ""
    average = best(q, max(dh.SIGMAS)).fixed_target_torque_ratio
    return (f" In scenario 1 at sigma/l = {max(dh.SIGMAS):g} the best Q at tau_r/k_r = {hi:g} is "
            + ", ".join(parts) + ": Q still rises at the grid's end, so the normalised average, "
            "which divides each size by its own maximum, and its optimum (here "
            f"{_n(average)}) move with where the grid ends.")


def bound_blocks(results: Results) -> list[Block]:
    """Which optima lie on the grid's bound, under each mechanics: the warning of the report."""
    named = {"paper's chain": results.quality["envelope"]}
    for law, name in LAW_VARIANTS.items():
        if name in results.variant_quality:
            named[f"contact engine, {law} law" if law != "robust" else
                  "contact engine, friction-robust success"] = results.variant_quality[name]
    rows, notes = [], []
    for label, quality in named.items():
        on, total, words = bound_optima(quality)
        lo, hi = _bounds(quality["1"])
        rows.append((label, f"{lo:g}..{hi:g}", f"{on} of {total}", "; ".join(words) or "none"))
        note = rising_at_bound(quality["1"])
        if note:
            notes.append(f"{label}:{note}")
    on_any = sum(int(row[2].split()[0]) for row in rows)
    lead = ("Warning: some optima lie on the bound of their torque-ratio grid, where the true "
            "optimum may lie beyond it; the claims' numbers say \"on the grid's bound\" there and "
            "the figures mark them. " if on_any else "No optimum lies on the bound of its grid. ")
    return [Heading("Optima on the grid's bound", 3),
            Paragraph(lead + "The paper's chain keeps the paper's torque ratios (to "
                      f"{dh.PAPER_TORQUE_RATIO_MAX:g}); the contact engine's grid continues past them, "
                      "because its optima lay on that bound; the table says how many still do. "
                      "Claims about trends over the paper's "
                      f"figures (1, 2, 6c, 8, 9) are judged over tau_r/k_r <= {dh.PAPER_TORQUE_RATIO_MAX:g} "
                      "under every grid." + (" " + " ".join(notes) if notes else "")),
            Table(("mechanics", "tau_r/k_r grid", "optima on a bound", "which"), tuple(rows))]


def claims_table(claims: Sequence[ClaimResult]) -> Table:
    """The claims table: id, the paper's words, our numbers, verdict."""
    return Table(("claim", "paper's wording", "our number(s)", "verdict"),
                 tuple((c.id, f'"{c.paper_wording}"', c.measured, verdict(c)) for c in claims))


def range_rule_tables(results: Results) -> tuple[Table, Table]:
    """Headline results and claim verdicts under each range rule (docs/model.md, OQ 7)."""
    rules = tuple(results.quality)
    rows = []
    for s in dh.SIGMAS:
        recs = [best(results.quality[rule]["1"], s) for rule in rules]
        rows.append((f"best torque ratio, normalised average, sigma/l = {s:g}",) + tuple(
            f"{_n(r.fixed_target_torque_ratio)} (x_t/l = {_n(r.fixed_target)})" for r in recs))
    recs = [best(results.quality[rule]["1"], FIG12_SIGMA) for rule in rules]
    rows.append((f"Fig. 12 best worst case, sigma/l = {FIG12_SIGMA:g}",) + tuple(
        f"{_n(r.worst_case_torque_ratio)} ({_n(r.worst_case_quality, '.0%')})" for r in recs))
    rows.append(("median x_cmax over (r, tau_r/k_r), scenario 1",) + tuple(
        f"{float(results.sweeps['1'][v].median()):.3g}" for v in ("x_cmax", "x_cmax_strict")))
    rows.append(("claims that hold",) + tuple(tally(results.claims[rule]) for rule in rules))
    headline = Table(("result",) + tuple(f"{rule} rule" for rule in rules), tuple(rows))
    per_claim = Table(
        ("claim",) + tuple(f"{rule} rule" for rule in rules) + ("strict rule: our number(s)",),
        tuple((cs[0].id,) + tuple(verdict(c) for c in cs) + (cs[-1].measured,)
              for cs in zip(*(results.claims[rule] for rule in rules), strict=True)))
    return headline, per_claim


#: What each model-option variant of :data:`underact.paper.pipeline.VARIANTS` changes.
VARIANT_NOTES = {
    "wrap": "side_contact = wrap: link 4 touching along its side before link 3 is assumed to "
            "roll into contact without loading the object (docs/model.md, OQ 4)",
    "paper-two-link": "distal_force = paper: the two-link balance as printed, F_N2 = tau2/a2 and "
                      "no a2 F_N2 moment about joint 1 (docs/model.md, OQ 9)",
    "contacts": "mechanics = contacts, contact_law = skin: the contact engine follows every grasp "
                "through whatever contacts happen, to the first envelopment, with the paper's elastic "
                "skin, which sticks inside its friction cone (docs/model.md)",
    "contacts-creep": "mechanics = contacts, contact_law = creep: the same engine with no tangential "
                      "contact force, the quasi-static limit of regularised (creeping) friction, as "
                      "MuJoCo's soft contacts (docs/model.md, The contact law)",
    "contacts-robust": "friction-robust success: a grasp counts as a success only if it succeeds "
                       "under both contact laws, so it does not rest on friction holding",
}
#: The contact engine's variants, by contact law, in the order the report compares them.
LAW_VARIANTS = {"skin": "contacts", "creep": "contacts-creep", "robust": "contacts-robust"}


def outcome_transitions(paper: xr.Dataset, engine: xr.Dataset) -> Table:
    """How the contact engine ends each grasp, by the paper chain's outcome (counts at the
    paper chain's grid points)."""
    # the engine's grid continues past the paper's torque ratios: compare where both are
    engine = engine.sel(torque_ratio=paper["torque_ratio"].values, method="nearest")
    a = paper["outcome"].transpose(*engine["outcome"].dims).values.ravel()
    b = engine["outcome"].values.ravel()
    present = [o for o in Outcome if np.any(b == o)]
    rows = []
    for o in Outcome:
        hit = a == o
        if hit.any():
            rows.append((o.name.lower(), str(int(hit.sum())))
                        + tuple(str(int(np.sum(hit & (b == e)))) for e in present))
    return Table(("paper chain", "grasps") + tuple(f"engine: {e.name.lower()}" for e in present),
                 tuple(rows))


def engine_blocks(results: Results) -> list[Block]:
    """The contact engine's Figs. 9 and 14 under each contact law and how it ends the chain's grasps."""
    if "contacts" not in results.variant_sweeps:
        return []
    out: list[Block] = [
        Heading("The contact engine"),
        Paragraph("The same sweeps under mechanics = contacts: the engine follows each grasp "
                  "through whatever contacts happen (side contacts of link 4, lift-off of link 3, "
                  "first contacts on a distal link) to the first moment its contacts envelop the "
                  "object, where the paper's chain stops at the first contact outside its "
                  "sequence. It does so under each tangential contact law: skin (the paper's "
                  "elastic skin, sticking inside its friction cone) and creep (no tangential "
                  "force). The figures above are the paper's chain; the claims under each law "
                  "are in the table of the claims section."),
    ]
    for law in ("skin", "creep"):
        name = LAW_VARIANTS[law]
        sweeps = results.variant_sweeps.get(name)
        if not sweeps:
            continue
        for scenario, fig, stem in (("1", "Fig. 9", "fig09"), ("2", "Fig. 14", "fig14")):
            what = (f"{fig} under the contact engine, {law} law (scenario {scenario}); lower row: "
                    "the outcome of every grasp")
            label = f"{fig} (contact engine, {law} law)"
            out += [Image(f"{stem}-{name}", what),
                    Paragraph(describe_force_map(sweeps[scenario], label)
                              + " " + describe_friction(sweeps[scenario], law)),
                    Paragraph(describe_features(sweeps[scenario], label)),
                    Paragraph(f"Scenario {scenario}, {law} law: how the engine ends the grasps, by "
                              "the paper chain's outcome (grid points of the paper chain's sweep)."),
                    outcome_transitions(results.sweeps[scenario], sweeps[scenario])]
        quality = results.variant_quality.get(name)
        if quality:
            out += [Image(f"fig12-{name}", f"Fig. 12 under the contact engine, {law} law"),
                    Paragraph(describe_fig12(quality["1"]).replace("Fig. 12", f"Fig. 12 ({law} law)", 1)),
                    Image(f"fig13-{name}", f"Fig. 13 under the contact engine, {law} law"),
                    Paragraph(describe_fig13(quality["1a"], quality["1"]).replace(
                        "Fig. 13", f"Fig. 13 ({law} law)", 1))]
    return out


def describe_friction(ds: xr.Dataset, law: str) -> str:
    """What the successes of an engine sweep rest on: their friction demand."""
    ok = ds["success"].values
    if law == "creep":
        return f"Under the creep law no grasp needs friction; {int(ok.sum())} grasps succeed."
    if "friction_demand" not in ds or not ok.any():
        return ""
    demand = ds["friction_demand"].values[ok]
    mu = float(ds.attrs.get("friction", dh.FRICTION))
    slid = int(np.sum(demand >= mu * (1 - 1e-9)))
    return (f"Friction demand of the {int(ok.sum())} successes (largest |F_T|/F_N along the "
            f"path): median {float(np.median(demand)):.2g}, 90th percentile "
            f"{float(np.quantile(demand, 0.9)):.2g}; {int(np.sum(demand > 0.5))} need more than 0.5 "
            f"and {slid} slid at mu = {mu:g} (their path depends on the friction).")


def law_table(results: Results) -> Table | None:
    """Each claim under the paper's chain and under the contact engine with each contact law."""
    if not all(name in results.variants for name in LAW_VARIANTS.values()):
        return None
    rows = []
    for k, c in enumerate(results.claims["envelope"]):
        skin, creep, both = (results.variants[LAW_VARIANTS[law]][k] for law in ("skin", "creep", "robust"))
        agree = "yes" if skin.verdict == creep.verdict else "no: rests on the contact law"
        rows.append((c.id, f"{verdict(c)}: {c.measured}", f"{verdict(skin)}: {skin.measured}",
                     f"{verdict(creep)}: {creep.measured}", agree, f"{verdict(both)}: {both.measured}"))
    return Table(("claim", "paper's chain", "engine, skin law", "engine, creep law",
                  "same verdict under both laws", "engine, friction-robust success"), tuple(rows))


def law_blocks(results: Results) -> list[Block]:
    """The claims under each contact law of the engine, and which of them rest on it."""
    table = law_table(results)
    if table is None:
        return []
    same = sum(row[4] == "yes" for row in table.rows)
    tallies = "; ".join(f"{law} law: {tally(results.variants[name])}" for law, name in LAW_VARIANTS.items())
    return [Heading("What the claims rest on: the contact law", 3),
            Paragraph("The contact engine under each tangential contact law (docs/model.md, The "
                      "contact law): skin, the paper's elastic skin that sticks inside its friction "
                      "cone, and creep, no tangential force, the quasi-static limit of the "
                      "regularised friction of physics engines such as MuJoCo. Neither is the "
                      "truth: a rubber pad has tangential stiffness, and an engine's creep is a "
                      "regularisation. A verdict that differs between the two rests on friction "
                      "holding at a finger's second contact; friction-robust success counts only "
                      f"grasps that succeed under both. Under the engine: {tallies}; {same} of "
                      f"{len(table.rows)} claims have the same verdict under both laws."),
            table]


def variant_table(results: Results) -> Table:
    """Claim verdicts under the default model and under each model-option variant."""
    names = tuple(results.variants)
    rows = []
    for k, c in enumerate(results.claims["envelope"]):
        cells = [c.id, verdict(c)]
        for name in names:
            v = results.variants[name][k]
            cells.append(f"{verdict(v)}: {v.measured}")
        rows.append(tuple(cells))
    return Table(("claim", "default") + names, tuple(rows))


def _options_text(options: Mapping[str, object]) -> str:
    """The model options of the paper's figures and claims, in words."""
    if not options:
        return ""
    words = {"mechanics": {"paper": "the paper's chain", "contacts": "the contact engine"}}
    parts = [words.get(k, {}).get(str(v), f"{k} = {v}") for k, v in options.items()]
    return " The figures and claims above the contact engine's section use " + ", ".join(parts) + "."


def _engine_grid_text(results: Results) -> str:
    """The contact engine's torque ratios, where they differ from the paper chain's."""
    paper = results.sweeps["1"]["torque_ratio"].values
    for name in LAW_VARIANTS.values():
        sweeps = results.variant_sweeps.get(name)
        if sweeps and not np.array_equal(sweeps["1"]["torque_ratio"].values, paper):
            tr = sweeps["1"]["torque_ratio"].values
            return (f" The contact engine's sweeps run over tau_r/k_r = {tr[0]:g}..{tr[-1]:g} in "
                    f"{tr.size} steps (see Optima on the grid's bound).")
    return ""


def blocks(results: Results, figures: Mapping[str, Sequence[Path]],
           animations: Sequence[Path] = ()) -> list[Block]:
    """The whole report, in order (``animations``: the gallery's GIFs, linked after it)."""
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
                  "force-limited grasps count inside x_cmax (docs/model.md, OQ 7)."
                  + _options_text(results.options) + _engine_grid_text(results)),
        Heading("Claims of Section 3"),
        Paragraph(f"{tally(claims)} (envelope rule). A claim is undefined when the model's data "
                  "cannot test it: a ratio 0/0, no grasp to compare, or no size with a "
                  "successful grasp to recommend from."),
        claims_table(claims),
        *bound_blocks(results),
        *law_blocks(results),
        Heading("Tolerances", 3),
        Table(("claim", "what the verdict requires"),
              tuple((c.id, str(c.details["tolerance"])) for c in claims)),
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
        Links("Animations of these grasps closing (forces growing, events labelled)",
              tuple((p.stem.removeprefix("grasp-").replace("-", " "), p.name) for p in animations)),
        Heading("Range rule: how much the reading of OQ 7 moves the results"),
        Paragraph("Envelope rule: a grasp that envelops the object but exceeds the force limit "
                  "(black in Figs. 9, 14) counts inside the successful range. Strict rule: only "
                  "grasps within the force limit count."),
        headline,
        per_claim,
    ]
    out += engine_blocks(results)
    if results.variants:
        out += [
            Heading("Model options: how much the other readings move the claims"),
            Paragraph("Each claim checked again (envelope rule) with one model option changed; "
                      "docs/model.md argues for the defaults. "
                      + "; ".join(f"{n}: {VARIANT_NOTES.get(n, n)}" for n in results.variants) + ". "
                      + f"Default: {tally(claims)}; "
                      + "; ".join(f"{n}: {tally(v)}" for n, v in results.variants.items()) + "."),
            variant_table(results),
        ]
    return [b for b in out if (not isinstance(b, Image) or b.stem in figures)
            and (not isinstance(b, Links) or b.links)]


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
        elif isinstance(b, Links):
            lines += [f"{b.text}: " + ", ".join(f"[{label}]({name})" for label, name in b.links) + ".", ""]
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
        "td.holds{background:#e3f4e3}td.fails{background:#f8e1e1}td.undefined{background:#eee}")


def to_html(content: Sequence[Block], directory: Path) -> str:
    """Render blocks as a standalone HTML page with the PNG figures embedded."""
    body = []
    for b in content:
        if isinstance(b, Heading):
            body.append(f"<h{b.level}>{html.escape(b.text)}</h{b.level}>")
        elif isinstance(b, Paragraph):
            body.append(f"<p>{html.escape(b.text)}</p>")
        elif isinstance(b, Links):
            body.append(f"<p>{html.escape(b.text)}: " + ", ".join(
                f'<a href="{html.escape(name)}">{html.escape(label)}</a>' for label, name in b.links) + ".</p>")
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
    cls = {HOLDS: " class='holds'", FAILS: " class='fails'", UNDEFINED: " class='undefined'"}.get(
        text.split(":")[0], "")
    return f"<td{cls}>{html.escape(text)}</td>"


def write_report(results: Results, figures: Mapping[str, Sequence[Path]],
                 out: Path, animations: Sequence[Path] = ()) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``.

    Parameters
    ----------
    results : the sweeps, quality measures and claim verdicts.
    figures : figure stem -> files written (PNG files must exist in ``out``).
    out : output folder.
    animations : GIFs of the gallery's grasps in ``out``, linked after the gallery.

    Returns
    -------
    (Path, Path)
        The Markdown and HTML reports.
    """
    content = blocks(results, figures, animations)
    md, page = out / "report.md", out / "report.html"
    write_text(to_markdown(content), md)
    write_text(to_html(content, out), page)
    write_text(json.dumps(headline(results), indent=1, sort_keys=True) + "\n", out / HEADLINE_FILE)
    return md, page


#: The headline results of a run, pinned by the golden tests (docs/results/).
HEADLINE_FILE = "headline.json"
#: Claims whose numbers the headline keeps: tau_r/k_r ~ 1 for poor sensing, the best
#: worst case, and one actuator against two.
HEADLINE_CLAIMS = ("4a", "6d", "10")


def _mechanics_headline(claims: Sequence[ClaimResult], sweeps: Mapping[str, xr.Dataset],
                        quality: Mapping[str, xr.Dataset]) -> dict[str, object]:
    """Claim verdicts, the r/l = 0.9 range and the best torque ratios of one mechanics."""
    largest = float(sweeps["1"]["r"].values[-1])
    x_cmax = sweeps["1"]["x_cmax"].sel(r=largest).values
    recs = {f"{s:g}": best(quality["1"], s) for s in dh.SIGMAS}
    on, total, _ = bound_optima(quality)
    return {
        "claims": {c.id: c.verdict for c in claims},
        "claims_hold": sum(c.verdict == "holds" for c in claims),
        f"x_cmax_r{largest:g}": [None if not np.isfinite(v) else round(float(v), 4) for v in x_cmax],
        "best_torque_ratio": {s: r.fixed_target_torque_ratio for s, r in recs.items()},
        "best_torque_ratio_on_bound": {s: _at_bound(r.fixed_target_torque_ratio, quality["1"])
                                       for s, r in recs.items()},
        "torque_ratio_grid": list(_bounds(quality["1"])),
        "optima_on_bound": f"{on} of {total}",
        # the headline claims' numbers: the optimum for poor sensing, the best worst case,
        # one actuator against two
        "measured": {c.id: c.measured for c in claims if c.id in HEADLINE_CLAIMS},
    }


def headline(results: Results) -> dict[str, object]:
    """The headline results under each mechanics (paper chain; contact engine when run)."""
    out: dict[str, object] = {
        "underact_version": __version__, "quick": results.quick,
        "paper": _mechanics_headline(results.claims["envelope"], results.sweeps,
                                     results.quality["envelope"]),
    }
    for name in LAW_VARIANTS.values():
        if name in results.variant_sweeps:
            out[name] = _mechanics_headline(results.variants[name], results.variant_sweeps[name],
                                            results.variant_quality[name])
    return out
