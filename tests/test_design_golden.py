"""The worked example of docs/design.md, pinned: a change that moves the recommended design
must fail here until docs/design.md, the README and the closing numbers say the new ones.

``underact design --radius 0.4:0.8:0.1 --sigma 0.3 --coarse 128 --budget 384`` (seed 0):
five circles r/l = 0.4-0.8, sigma/l = 0.3, the default design space (torque ratio 0.2-3,
rest angles 10-60 / 10-90 deg, link ratio 0.6-1.4 free).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from underact.objectset import ObjectSet
from underact.optimize import DesignSpace, optimise

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def example():
    objects = ObjectSet.from_sizes([0.4, 0.5, 0.6, 0.7, 0.8])
    return optimise(DesignSpace(), objects, sigma=0.3, seed=0, coarse=128, refine=384 - 128)


def test_recommended_design_is_the_documented_one(example):
    d = example.best.design
    assert d["torque_ratio"] == pytest.approx(3.0, abs=5e-3)
    assert d["rest_proximal"] == pytest.approx(17.8, abs=0.05)
    assert d["rest_distal"] == pytest.approx(76.0, abs=0.05)
    assert d["link_ratio"] == pytest.approx(1.08, abs=5e-3)
    assert example.quality.value == pytest.approx(0.9015, abs=5e-5)
    assert example.paper.value == pytest.approx(0.2774, abs=5e-5)
    # never worse than any design it evaluated, nor than the paper's
    assert example.quality.value >= max(e.value for e in example.evaluations)
    assert example.quality.value >= example.paper.value


def test_documents_state_the_pinned_numbers(example):
    ratio = example.quality.value / example.paper.value
    page = (ROOT / "docs" / "design.md").read_text()
    readme = (ROOT / "README.md").read_text()
    for text in (f"**{example.quality.value:.3f}**", f"| {example.paper.value:.3f} |", "17.8° / 76.0°"):
        assert text in page, text
    assert f"{ratio:.2f} times the paper design's" in page
    assert f"{ratio:.2f} times the paper design's" in readme
