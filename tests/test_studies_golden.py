"""The two studies of docs/design.md ("Two questions the paper leaves open"), pinned: the full
runs must print the tables the page shows, row for row (slow: about three minutes)."""

from __future__ import annotations

from pathlib import Path

import pytest

from underact.studies import asymmetry_study, shape_study

PAGE = Path(__file__).resolve().parents[1] / "docs" / "design.md"


def table_rows(markdown: str) -> list[str]:
    return [line.strip() for line in markdown.splitlines()
            if line.startswith("|") and not set(line) <= set("|-: ")]


@pytest.mark.slow
@pytest.mark.parametrize("study", [asymmetry_study, shape_study], ids=["asymmetry", "shapes"])
def test_study_tables_are_the_pages(study):
    page = PAGE.read_text()
    rows = table_rows(study().to_markdown())
    assert rows
    missing = [row for row in rows if row not in page]
    assert not missing, missing
