"""Measure the per-grasp costs behind the grid-size estimate of :mod:`underact.validation`.

Runs a serial sweep of the paper's scenario-1 grid and prints, next to the
constants ``SECONDS_PER_GRASP`` and ``BYTES_PER_GRASP`` the estimate uses,
the measured time per grasp and the bytes per grasp of the result::

    python benchmarks/bench_validation_costs.py
"""

from __future__ import annotations

import time

from underact import validation
from underact.parameters import dollar_howe_2011 as dh
from underact.sweep import sweep


def main() -> None:
    sweep(0.5, [0.0, 0.1], 1.0, jobs=1, progress=False)  # imports and JIT caches
    start = time.perf_counter()
    ds = sweep(dh.RADII, dh.offsets(), dh.TORQUE_RATIOS, jobs=1, progress=False)
    seconds = time.perf_counter() - start
    grasps = ds["outcome"].size
    stored = sum(ds[v].nbytes for v in ("success", "outcome", "max_force")) / grasps
    print(f"{'quantity':<24}{'measured':>12}{'constant':>12}")
    print(f"{'seconds per grasp':<24}{seconds / grasps:>12.3g}{validation.SECONDS_PER_GRASP:>12.3g}")
    print(f"{'bytes per grasp':<24}{stored + 9:>12.3g}{validation.BYTES_PER_GRASP:>12.3g}")
    print(f"({grasps:,} grasps, scenario 1, serial; bytes: stored variables plus the 9-byte "
          "evaluation buffers)")


if __name__ == "__main__":
    main()
