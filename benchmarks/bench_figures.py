"""CPU time of drawing each figure and animation of ``underact reproduce``.

Runs the drawing tasks of the pipeline (:func:`underact.paper.pipeline.render_figure`
for every figure, the contact engine's force maps included, and
:func:`underact.paper.pipeline.render_animation` for every gallery grasp) one after
the other in this process, from the paper grids' sweeps, and prints a table of the
fastest and the mean CPU time of each over the repeats (garbage collections
of the older objects come now and then: the mean counts them, the fastest mostly not)::

    python benchmarks/bench_figures.py                  # sweeps in a temporary folder
    python benchmarks/bench_figures.py --cache DIR      # sweeps cached in DIR (reused)
    python benchmarks/bench_figures.py --repeat 5 --files OUT

The sweeps are computed first (or read from ``--cache``) and are not timed. A
figure task draws the figure and writes it as PNG and SVG; an animation task
writes one GIF. ``--files`` keeps the files of the last repeat in ``OUT``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import xarray as xr


def tasks(cache: Path, out: Path) -> list[tuple[str, Callable[[], object]]]:
    """The pipeline's drawing tasks, each a name and a call that draws into ``out``."""
    from underact.paper import pipeline as P

    def load(options: dict[str, str], suffix: str = "") -> dict[str, xr.Dataset]:
        found: dict[str, xr.Dataset] = {}
        for request in P.requests(False, options, suffix=suffix):
            found.update(P.split_scenarios(P.run_sweep(request, cache)[0]))
        return found

    options = dict(P.PAPER_OPTIONS)
    sweeps = load(options)
    quality = P.analyse(sweeps, rules=("envelope",))[0]["envelope"]
    cases = P.pick_cases(sweeps["1"])
    grasps = [P.simulate_case(case, sweeps["1"], options) for case in cases]
    inputs = P.FigureInputs(sweeps, quality, options, grasps)
    found: list[tuple[str, Callable[[], object]]] = [
        (stem, partial(P.render_figure, stem, inputs, out)) for stem in P.FIGURES]
    for name, stems in P.VARIANT_FIGURES.items():
        varied = {**options, **P.VARIANTS[name]}
        varied_sweeps = load(varied, f"-{name}")
        varied_quality = P.analyse(varied_sweeps, rules=("envelope",))[0]["envelope"]
        variant = P.FigureInputs(varied_sweeps, varied_quality, varied)
        found += [(f"{stem}-{name}", partial(P.render_figure, f"{stem}-{name}", variant, out))
                  for stem in stems]
    found += [(P.animation_file(out, case.outcome).stem, partial(P.render_animation, case, grasp, out))
              for case, grasp in zip(cases, grasps, strict=True)]
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, help="folder of the sweep caches (kept)")
    parser.add_argument("--repeat", type=int, default=3, help="runs; the fastest is shown")
    parser.add_argument("--files", type=Path, help="folder for the files drawn (kept)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cache = args.cache or Path(tmp) / "sweeps"
        out = args.files or Path(tmp) / "figures"
        cache.mkdir(parents=True, exist_ok=True)
        todo = tasks(cache, out)
        times: dict[str, list[float]] = {name: [] for name, _ in todo}
        for _ in range(args.repeat):
            for name, task in todo:
                start = time.process_time()
                task()
                times[name].append(time.process_time() - start)
    best = {name: min(t) for name, t in times.items()}
    mean = {name: sum(t) / len(t) for name, t in times.items()}
    print(f"{'task':<24} {'best s':>7} {'mean s':>7}")
    for name in times:
        print(f"{name:<24} {best[name]:>7.3f} {mean[name]:>7.3f}")
    for label, names in (("figures", [n for n in times if not n.startswith("grasp-")]),
                         ("animations", [n for n in times if n.startswith("grasp-")]),
                         ("all drawing", list(times))):
        print(f"{label:<24} {sum(best[n] for n in names):>7.3f} {sum(mean[n] for n in names):>7.3f}")


if __name__ == "__main__":
    main()
