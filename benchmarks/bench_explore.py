"""Redraw time of the explorer per control change, and the time of grasp animations.

The explorer's page (:class:`underact.explore.app.Explorer`) is built into a
Bokeh document without a browser; each control is then changed back and forth
``--repeat`` times and the server-side time of each redraw is recorded:
``compute`` (validation, the grasp's simulation, the force map, which is
cached per object size and hand) and ``update`` (refreshing the plots' data
sources). Serialising the change to the browser and drawing it there come on
top (the browser test prints the end-to-end time it sees)::

    python benchmarks/bench_explore.py
    python benchmarks/bench_explore.py --repeat 20 --animations

``--animations`` also times :func:`underact.figures.animation.animate_grasp`
at the CLI's default (30 frames, figure dpi) and at the reproduce gallery's
resolution.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

#: Each control and the two values it alternates between; the map is cached
#: per value, so after the first change of a map control only the grasp is computed.
CHANGES = {
    "torque_ratio": (1.0, 1.6),
    "offset": (0.2, 0.1),
    "radius": (0.5, 0.3),
    "rest_proximal": (25.0, 30.0),
    "stiffness_ratio": (1.0, 2.0),
    "friction": (2.0, 1.0),
}


def bench_explorer(repeat: int) -> list[tuple[str, float, float, float, float]]:
    """Median compute, update and total [ms] and the largest total of each control's changes."""
    from bokeh.document import Document

    from underact.explore.app import Explorer

    page = Explorer(Document())
    rows = []
    for name, values in CHANGES.items():
        page.timings.clear()
        for k in range(repeat):
            page.inputs[name].value = values[(k + 1) % 2]
        page.inputs[name].value = values[0]
        t = page.timings
        rows.append((name, statistics.median(x.compute_ms for x in t), statistics.median(x.update_ms for x in t),
                     statistics.median(x.total_ms for x in t), max(x.total_ms for x in t)))
    for scenario in ("2", "1a", "1"):
        page.timings.clear()
        page.scenario.value = scenario
        x = page.timings[-1]
        rows.append((f"scenario -> {scenario} (map recomputed)", x.compute_ms, x.update_ms, x.total_ms, x.total_ms))
    return rows


def bench_animations() -> list[tuple[str, float]]:
    """Wall time [s] of animating one grasp at the CLI's and at the gallery's settings."""
    from underact.design import GraspObject, HandDesign
    from underact.figures.animation import animate_grasp
    from underact.paper.pipeline import ANIMATION_DPI, ANIMATION_FRAMES
    from underact.simulate import simulate

    res = simulate(HandDesign(), GraspObject(0.5, 0.2))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        animate_grasp(res, Path(tmp) / "warm.gif", frames=2, dpi=ANIMATION_DPI)
        for label, frames, dpi in (("CLI default (30 frames, 100 dpi)", 30, None),
                                   (f"gallery ({ANIMATION_FRAMES} frames, {ANIMATION_DPI} dpi)",
                                    ANIMATION_FRAMES, ANIMATION_DPI)):
            start = time.perf_counter()
            animate_grasp(res, Path(tmp) / "grasp.gif", frames=frames, dpi=dpi)
            rows.append((label, time.perf_counter() - start))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=10, help="changes per control")
    parser.add_argument("--animations", action="store_true", help="also time grasp animations")
    args = parser.parse_args()
    print("| control change | compute ms (median) | update ms (median) | total ms (median) | total ms (max) |")
    print("|---|---|---|---|---|")
    for name, c, u, t, m in bench_explorer(args.repeat):
        print(f"| {name} | {c:.1f} | {u:.1f} | {t:.1f} | {m:.1f} |")
    if args.animations:
        print("\n| animation | wall s |\n|---|---|")
        for label, seconds in bench_animations():
            print(f"| {label} | {seconds:.2f} |")


if __name__ == "__main__":
    main()
