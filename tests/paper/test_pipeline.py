"""``underact reproduce --quick``: every figure, the report, the claims table and the caches."""

from __future__ import annotations

import gc
import os
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from underact import __version__
from underact.cli import app
from underact.io import read_dataset, write_dataset
from underact.paper.claims import CHECKS
from underact.paper.pipeline import (
    BULK_GC_THRESHOLD,
    FIGURES,
    PAPER_OPTIONS,
    QUALITY_FIGURES,
    SWEEP_FIGURES,
    VARIANT_FIGURES,
    VARIANTS,
    FigureInputs,
    SweepRequest,
    bulk_gc,
    cached,
    figure,
    grids,
    pick_cases,
    requests,
    stamp,
)
from underact.sweep import sweep

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"



def test_every_figure_is_a_valid_png_and_svg(quick_run):
    variant_stems = [f"{stem}-{name}" for name, stems in VARIANT_FIGURES.items() for stem in stems]
    assert list(quick_run.figures) == list(FIGURES) + variant_stems
    for stem in list(FIGURES) + variant_stems:
        png, svg = (quick_run.out / f"{stem}.{ext}" for ext in ("png", "svg"))
        assert png.stat().st_size > 1000 and png.read_bytes().startswith(PNG_SIGNATURE), stem
        assert svg.stat().st_size > 1000 and b"<svg" in svg.read_bytes()[:2000], stem


def test_report_has_a_claims_row_per_claim(quick_run):
    md = quick_run.report_md.read_text()
    table = md.split("## Claims of Section 3")[1].split("###")[0]
    ids = [c.id for c in quick_run.claims]
    assert len(ids) == len(CHECKS)
    for claim in quick_run.claims:
        row = re.search(rf"^\| {re.escape(claim.id)} \| .*\| (holds|does not hold|undefined) \|$",
                        table, re.M)
        assert row, claim.id
        assert row.group(1) == claim.verdict
        assert claim.measured in row.group(0)


def test_report_states_tolerances_and_both_range_rules(quick_run):
    md = quick_run.report_md.read_text()
    assert "### Tolerances" in md and "[0.71, 1.41]" in md
    assert "| result | envelope rule | strict rule |" in md


def test_html_report_embeds_every_figure(quick_run):
    page = quick_run.report_html.read_text()
    assert page.count("data:image/png;base64,") == len(quick_run.figures)
    assert page.count("<tr>") > len(CHECKS)


def test_cache_rejected_for_other_parameters_or_version(tmp_path):
    g = grids(quick=True)
    req = SweepRequest("s", ("1",), (0.5,), tuple(g["x_c"][:5]), (1.0,))
    ds = sweep(list(req.r), list(req.x_c), list(req.torque_ratio), scenario=["1"], jobs=1,
               progress=False)
    path = write_dataset(stamp(ds, req), tmp_path / "s.nc")
    assert cached(path, req) is not None
    for other in (SweepRequest("s", ("1",), (0.5,), tuple(g["x_c"][:5]), (2.0,)),
                  SweepRequest("s", ("1",), (0.5,), tuple(g["x_c"][:5]), (1.0,), friction=1.0)):
        assert cached(path, other) is None
    other_model = read_dataset(path).assign_attrs(model_fingerprint="0" * 16)
    write_dataset(other_model, path)
    assert cached(path, req) is None
    old = stamp(read_dataset(path), req).assign_attrs(underact_version=__version__ + ".old")
    write_dataset(old, path)
    assert cached(path, req) is None
    assert cached(tmp_path / "missing.nc", req) is None


def test_quick_grids_are_coarser_than_the_paper():
    quick, full = grids(quick=True), grids(quick=False)
    assert np.diff(quick["x_c"])[0] == pytest.approx(0.01)
    assert np.diff(quick["torque_ratio"])[0] == pytest.approx(0.1)
    assert quick["x_c"].size < full["x_c"].size
    assert np.array_equal(quick["r"], full["r"])


def test_gallery_picks_the_median_point_of_each_outcome(quick_run):
    s1 = read_dataset(quick_run.out / "sweep-1-2.nc").sel(scenario="1")
    for case in pick_cases(s1):
        assert int(s1["outcome"].sel(r=case.r, x_c=case.x_c, torque_ratio=case.torque_ratio)) == case.outcome


def test_cli_quiet_run_reuses_the_caches(quick_run):
    names = [r.name for r in requests()] + [
        r.name for v in VARIANTS for r in requests(suffix=f"-{v}")]
    assert quick_run.reused == dict.fromkeys(names, False)
    result = CliRunner().invoke(app, ["reproduce", "--quick", "--quiet", "--out", str(quick_run.out)])
    assert result.exit_code == 0, result.output
    assert f"reused cached sweeps: {', '.join(names)}" in result.output
    held = sum(c.holds for c in quick_run.claims)
    assert f"{held} of {len(quick_run.claims)} claims hold" in result.output


def test_cli_rejects_zero_jobs(tmp_path):
    result = CliRunner().invoke(app, ["reproduce", "--jobs", "0", "--out", str(tmp_path)])
    assert result.exit_code == 2


def test_every_figure_is_scheduled_once():
    assert sorted(SWEEP_FIGURES + QUALITY_FIGURES) == sorted(FIGURES)


def test_quality_figures_need_the_quality(quick_run):
    sweeps = {"1": read_dataset(quick_run.out / "sweep-1-2.nc").sel(scenario="1")}
    sweeps["2"] = sweeps["1"]
    with pytest.raises(ValueError, match="needs the quality"):
        figure("fig11", FigureInputs(sweeps, None, {}))


def test_report_compares_the_model_options(quick_run):
    """Every claim appears once more in the model-options table, one column per variant
    (and one for friction-robust success, judged from the engine's two contact laws)."""
    text = quick_run.report_md.read_text()
    section = text.split("## Model options")[1]
    rows = [ln for ln in section.splitlines() if ln.startswith("| ") and not ln.startswith("| claim")]
    assert len(rows) == len(quick_run.claims)
    assert all(ln.count("|") == 2 + len(VARIANTS) + 2 for ln in rows)
    assert "| contacts-robust |" in section


def test_report_gives_every_claim_under_each_contact_law(quick_run):
    """The claims section leads the report and has a table of each claim under the chain and
    the engine's two contact laws; "same verdict" is yes exactly where the laws agree, and
    friction-robust success is its own column."""
    text = quick_run.report_md.read_text()
    assert text.index("## Claims of Section 3") < text.index("## Figures")
    section = text.split("### What the claims rest on: the contact law")[1].split("###")[0]
    rows = [ln.split(" | ") for ln in section.splitlines() if ln.startswith("| ") and not ln.startswith("| claim")]
    assert len(rows) == len(quick_run.claims)
    for row in rows:
        skin, creep, same = (row[k].split(":")[0] for k in (2, 3, 4))
        assert (same == "yes") == (skin == creep), row
    assert "nan" not in text and "{'" not in text


def test_gallery_animations_are_written_and_linked(quick_run):
    """One GIF per gallery outcome, with the gallery's frame count, linked from the report."""
    from PIL import Image

    from underact.paper.pipeline import ANIMATION_FRAMES, GALLERY_OUTCOMES

    names = [p.name for p in quick_run.animations]
    allowed = {f"grasp-{o.name.lower().replace('_', '-')}.gif" for o in GALLERY_OUTCOMES}
    assert names and len(set(names)) == len(names) and set(names) <= allowed
    md = quick_run.report_md.read_text()
    for path in quick_run.animations:
        with Image.open(path) as gif:
            assert gif.n_frames == ANIMATION_FRAMES
        assert f"]({path.name})" in md


def test_a_partial_cache_is_recomputed_not_trusted(tmp_path):
    """The issue's case: a cache without the ``scenario`` dimension but with every attribute."""
    g = grids(quick=True)
    req = SweepRequest("s", ("1",), (0.5,), tuple(g["x_c"][:5]), (1.0,))
    ds = sweep(list(req.r), list(req.x_c), list(req.torque_ratio), scenario=["1"], jobs=1,
               progress=False)
    path = write_dataset(stamp(ds, req), tmp_path / "s.nc")
    assert cached(path, req) is not None
    for damaged in (ds.isel(scenario=0, drop=True), ds.drop_vars("x_cmax"),
                    ds.isel(x_c=slice(0, 3)), ds.assign(outcome=ds["outcome"] * 0 - 7)):
        write_dataset(stamp(damaged, req), path)
        assert cached(path, req) is None
    path.write_bytes(b"")
    assert cached(path, req) is None


def _interrupted_reproduce(faults, quick_run, tmp_path, seed: int, rerun: bool) -> None:
    import random
    import shutil

    out = tmp_path / "results"
    shutil.copytree(quick_run.out, out)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.suffix in (".md", ".html", ".png")}
    delay = random.Random(seed).uniform(1.0, 12.0)
    run = faults.interrupt(["reproduce", "--quick", "--quiet", "--out", str(out)], delay, tmp_path)
    print(f"reproduce {delay:.2f} s after start: exit {run.code} {run.seconds:.2f} s later, "
          f"{run.stderr.strip()!r}")
    faults.check(run)
    base = dict(PAPER_OPTIONS)
    for req in requests(True, base) + [r for v in VARIANTS
                                       for r in requests(True, {**base, **VARIANTS[v]}, f"-{v}")]:
        assert cached(out / f"{req.name}.nc", req) is not None, req.name
    for name, data in before.items():  # intact: the earlier file, or this run's complete one
        now = (out / name).read_bytes()
        assert now == data or (name.endswith(".png") and now.startswith(PNG_SIGNATURE)) \
            or (name.endswith(".md") and "## Claims of Section 3" in now.decode()), name
    assert not [p.name for p in out.iterdir() if p.name.startswith(".")]
    if rerun:
        result = CliRunner().invoke(app, ["reproduce", "--quick", "--quiet", "--out", str(out)])
        assert result.exit_code == 0, result.output


#: Fault-injection runs of ``reproduce --quick``: default suite, and more in the slow suite.
REPRODUCE_SEEDS, REPRODUCE_SLOW_SEEDS = (9,), (10, 11, 12, 13)


@pytest.mark.parametrize("seed", REPRODUCE_SEEDS)
def test_interrupted_reproduce_keeps_the_earlier_results(faults, quick_run, tmp_path, seed):
    _interrupted_reproduce(faults, quick_run, tmp_path, seed, rerun=False)


@pytest.mark.slow
@pytest.mark.parametrize("seed", REPRODUCE_SLOW_SEEDS)
def test_interrupted_reproduce_then_rerun(faults, quick_run, tmp_path, seed):
    _interrupted_reproduce(faults, quick_run, tmp_path, seed, rerun=True)


def test_bulk_gc_leaves_the_collector_as_it_was():
    threshold, frozen = gc.get_threshold(), gc.get_freeze_count()
    with bulk_gc():
        assert gc.get_threshold()[0] >= BULK_GC_THRESHOLD
        assert gc.get_freeze_count() > 0  # the objects alive before are left out
    assert (gc.get_threshold(), gc.get_freeze_count()) == (threshold, frozen)
    gc.freeze()  # a caller's frozen objects stay frozen
    try:
        count = gc.get_freeze_count()
        with bulk_gc():
            pass
        # Unfreezing would empty the permanent generation; a frozen object whose last
        # reference goes meanwhile (another test's leftovers) leaves it, so not equality.
        assert gc.get_freeze_count() >= 0.99 * count > 0
    finally:
        gc.unfreeze()


def test_a_nested_bulk_gc_freezes_what_was_made_since_and_the_outermost_unfreezes_it():
    frozen = gc.get_freeze_count()
    with bulk_gc():
        outer = gc.get_freeze_count()
        made = [[i] for i in range(1000)]  # containers the collector tracks
        with bulk_gc():
            assert gc.get_freeze_count() >= outer + len(made)
        assert gc.get_freeze_count() >= outer + len(made)  # left to the outermost
        del made
    assert gc.get_freeze_count() == frozen


def _children(pid: int) -> list[int]:
    """Processes whose parent is ``pid``."""
    found = []
    for name in os.listdir("/proc"):
        try:
            if name.isdigit() and int(Path(f"/proc/{name}/stat").read_text().rsplit(")", 1)[1]
                                      .split()[1]) == pid:
                found.append(int(name))
        except (OSError, IndexError, ValueError):
            pass
    return found


def test_a_killed_reproduce_leaves_no_worker(tmp_path):
    """SIGKILL of ``reproduce --quick`` once its figure workers run: within 5 s no process of
    its session is left (before, the workers lived on, re-parented, for 81 s and more)."""
    import signal
    import subprocess
    import sys
    import time

    from conftest import session_processes

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    proc = subprocess.Popen([sys.executable, "-m", "underact", "reproduce", "--quick", "-q",
                             "--jobs", "2", "--out", str(tmp_path / "r")], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 300
        while len(_children(proc.pid)) < 2:
            assert proc.poll() is None and time.monotonic() < deadline, "no workers started"
            time.sleep(0.02)
        proc.kill()
        proc.wait()
        deadline = time.monotonic() + 5.0
        while (left := session_processes(proc.pid)) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert left == [], f"processes of the killed reproduce still alive: {left}"
    finally:
        for pid in session_processes(proc.pid):
            os.kill(pid, signal.SIGKILL)


def test_the_engine_grid_continues_past_the_papers_torque_ratios():
    """The paper's chain keeps the paper's torque ratios (to 3); the contact engine's sweeps
    continue with the same step to 5, in full and quick mode alike."""
    for quick in (False, True):
        paper, engine = grids(quick)["torque_ratio"], grids(quick, "contacts")["torque_ratio"]
        assert paper[-1] == pytest.approx(3.0) and engine[-1] == pytest.approx(5.0)
        assert np.allclose(engine[:paper.size], paper)
        reqs = requests(quick, {"mechanics": "contacts"})
        assert all(r.torque_ratio[-1] == pytest.approx(5.0) for r in reqs)
        assert requests(quick)[0].torque_ratio[-1] == pytest.approx(3.0)


def test_report_warns_of_optima_on_the_bound_and_traces_the_engine_maps(quick_run):
    """The report has its bound table (a row per mechanics, the grid each used) right after
    the claims, and under every engine map a paragraph naming each feature's outcome."""
    md = quick_run.report_md.read_text()
    claims_at = md.index("## Claims of Section 3")
    bound_at = md.index("### Optima on the grid's bound")
    assert claims_at < bound_at < md.index("## Figures")
    assert "| paper's chain | 0.1..3 |" in md and "| contact engine, skin law | 0.1..5 |" in md
    assert md.count("What the features of Fig.") == 4
    head = (quick_run.out / "headline.json").read_text()
    assert '"torque_ratio_grid"' in head
