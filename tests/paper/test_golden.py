"""Golden tests: the headline results are pinned, and the documents say them.

``docs/results/headline.json`` is written by the full ``underact reproduce``
(claim verdicts under each mechanics, the range at the largest size, the best
torque ratios of Fig. 11's normalised average) and ``headline-quick.json`` by
``--quick``. A change of the model that moves them fails here until both files,
the report in ``docs/results`` and the numbers the README and docs/model.md
state are regenerated in the same commit.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from underact.paper.report import HEADLINE_FILE

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "results"


def pinned(name: str) -> dict:
    return json.loads((RESULTS / name).read_text())


def _drop_version(headline: dict) -> dict:
    return {k: v for k, v in headline.items() if k != "underact_version"}


def test_quick_run_gives_the_pinned_headline(quick_run):
    fresh = json.loads((quick_run.out / HEADLINE_FILE).read_text())
    assert _drop_version(fresh) == _drop_version(pinned("headline-quick.json"))


def _says(text: str, words: str, n: int, total: int) -> bool:
    """Whether one sentence of ``text`` names ``words`` and ``n of the total`` (either order)."""
    count = rf"\b{n} of the {total}\b"
    return bool(re.search(rf"{words}[^.]*{count}|{count}[^.]*{words}", text))


def test_documents_state_the_pinned_numbers():
    """README, docs/results/report.md and docs/model.md say the full run's claim counts, under
    the paper's chain and under the contact engine with each contact law."""
    head = pinned(HEADLINE_FILE)
    readme, report, model = (" ".join(p.read_text().split()) for p in (
        ROOT / "README.md", RESULTS / "report.md", ROOT / "docs" / "model.md"))
    total = len(head["paper"]["claims"])
    for mechanics, words in (("paper", "paper's chain"), ("contacts", "contact engine"),
                             ("contacts-creep", "creep"), ("contacts-robust", "friction-robust")):
        n = head[mechanics]["claims_hold"]
        assert _says(readme, words, n, total), (mechanics, n)
        assert _says(model, words, n, total), (mechanics, n)
    assert f"{head['paper']['claims_hold']} of {total} claims hold" in report
    best = head["paper"]["best_torque_ratio"]
    assert f"({best['1.5']:g}, {best['0.5']:g}, {best['0.1']:g} for" in readme
    creep = head["contacts-creep"]["best_torque_ratio"]
    assert f"({creep['1.5']:g}, {creep['0.5']:g}, {creep['0.1']:g})" in readme


@pytest.mark.slow
def test_full_run_gives_the_pinned_headline(tmp_path):
    from underact.paper.pipeline import reproduce

    run = reproduce(tmp_path)
    fresh = json.loads((run.out / HEADLINE_FILE).read_text())
    assert _drop_version(fresh) == _drop_version(pinned(HEADLINE_FILE))
