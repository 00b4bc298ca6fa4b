"""One quick reproduction shared by the pipeline and golden tests."""

from __future__ import annotations

import pytest

from underact.paper.pipeline import reproduce


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory):
    return reproduce(tmp_path_factory.mktemp("results"), quick=True)
