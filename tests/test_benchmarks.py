"""The benchmark scripts measure what their tables say: the machine line under each table,
and the model each column runs (no timing here: benchmarks are scripts, not tests)."""

from __future__ import annotations

import importlib
import re
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture
def bench(monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    """Import a script of ``benchmarks/`` as its own run would (its folder on the path)."""
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    loaded: list[str] = []

    def load(name: str) -> Any:
        sys.modules.pop(name, None)
        loaded.append(name)
        return importlib.import_module(name)

    yield load
    for name in ("machine", *loaded):  # the scripts' top-level names leave with the path
        sys.modules.pop(name, None)


def test_the_probe_runs_its_fixed_loop(bench):
    """The probe's loop is the logistic map x <- 3.9 x (1 - x) from 0.5, a fixed amount of work:
    0.975, 3.9 * 0.975 * 0.025 = 0.0950625, 3.9 * 0.0950625 * 0.9049375 = 0.3354999...; its time
    is the fastest of the repeats, a positive wall time."""
    machine = bench("machine")
    assert machine._loop(3) == pytest.approx(0.33549992226562525, rel=1e-15)
    assert 0.0 < machine.probe(repeat=2) < 60.0


def test_machine_line_names_the_machine_its_probes_and_steal(bench):
    machine = bench("machine")
    with machine.Speed() as speed:
        pass
    line = speed.line()
    assert re.fullmatch(r"machine: .+, \d+ cores(, \d+ GiB)?; probe \d+ ms before, \d+ ms after"
                        r"(; steal \d+\.\d %)?", line), line
    if speed.steal is not None:
        assert 0.0 <= speed.steal <= 1.0


def test_kernel_benchmark_sweeps_the_paper_chain(bench, monkeypatch):
    """``bench_kernel``'s sweep columns compare the chain's kernels: every sweep they time runs
    ``mechanics="paper"`` (the sweep's default is the contact engine, 20x slower)."""
    import underact.sweep

    calls: list[dict[str, Any]] = []
    monkeypatch.setattr(underact.sweep, "sweep", lambda *a, **kw: calls.append(kw))
    bench("bench_kernel").sweep_rate("1", 1, "fused", 2)
    assert len(calls) == 3  # the warm-up and two timed repeats
    assert all(kw.get("mechanics") == "paper" for kw in calls)


def test_table_prints_aligned_or_markdown_rows(bench, capsys):
    """Rows follow each column's spec (thousands separators, decimals, strings as given);
    Markdown rows are the README's; a row with a value missing is refused."""
    table = bench("table").Table
    columns = [("step", 6, "<s"), ("grasps/s", 10, ",.0f"), ("eff", 5, ".2f")]
    aligned = table(columns)
    aligned.header()
    aligned.row("sweep", 975512.4, "-")
    md = table(columns, markdown=True)
    md.header()
    md.row("sweep", 975512.4, 0.786)
    assert capsys.readouterr().out.splitlines() == [
        "step     grasps/s   eff",
        "sweep     975,512     -",
        "| step | grasps/s | eff |",
        "|---|---|---|",
        "| sweep | 975,512 | 0.79 |",
    ]
    with pytest.raises(ValueError, match="2 values for 3 columns"):
        md.row("sweep", 1.0)
