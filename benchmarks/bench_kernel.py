"""Throughput of the paper chain on the default grid: array path against the fused kernel.

Prints one row per scenario (212,931 grasps each; 1a with the travel of
Fig. 13), in grasps per second::

    python benchmarks/bench_kernel.py                  # scenarios 1, 1a, 2, 2b
    python benchmarks/bench_kernel.py --scenarios 1 --repeat 5 --no-sweep

Columns:

* ``numpy 1c``: ``chain.evaluate(chain.plan(...))``, the array chain (before).
* ``fused 1c``: ``chain.grasp_batch(...)``, the compiled kernel, one thread (after).
* ``fused 2t``: the same with ``parallel=True`` on 2 Numba threads.
* ``cpu numpy/fused``: the one-thread columns per second of this process's
  CPU time, less sensitive than wall time to other load on a shared machine.
* ``sweep jN numpy/fused``: :func:`underact.sweep.sweep` of the paper's chain
  (``mechanics="paper"``) with ``jobs=N`` (process backend for N > 1) in a
  fresh interpreter, with the kernel replaced by the array chain (before) or
  as it is (after); the time covers the process pool, the grid and the Dataset.

Kernel columns are the best of ``--repeat`` calls after a warm-up call (JIT
caches loaded); every result is checked against the array chain first.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from typing import Any

import numpy as np
from machine import Speed
from table import Table

#: Scenario 1a is benchmarked with the forward travel of Fig. 13.
CASES = {"1": 0.0, "1a": 0.09, "2": 0.0, "2b": 0.0}


def _best(call: Any, repeat: int, clock: Any = time.perf_counter) -> float:
    """Fastest time of ``repeat`` calls [s] (wall time by default)."""
    walls = []
    for _ in range(repeat):
        start = clock()
        call()
        walls.append(clock() - start)
    return min(walls)


def kernel_rates(scenario: str, repeat: int) -> dict[str, float]:
    """Grasps per second of the array chain and the fused kernel (1 and 2 threads)."""
    import numba

    from underact.core.analytic import chain
    from underact.parameters import dollar_howe_2011 as dh

    r, x_c, rho = np.meshgrid(dh.RADII, dh.offsets(), dh.TORQUE_RATIOS, indexing="ij")
    kw = {"travel": CASES[scenario]}
    ref = chain.evaluate(chain.plan(scenario, r, x_c, rho, **kw))
    for parallel in (False, True):
        got = chain.grasp_batch(scenario, r, x_c, rho, parallel=parallel, **kw)
        if not (np.array_equal(got.outcome, ref.outcome)
                and np.allclose(got.max_force, ref.max_force, rtol=1e-12, atol=0, equal_nan=True)):
            raise AssertionError(f"scenario {scenario}: fused kernel differs from the array chain")
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(threads)
    def numpy() -> Any:
        return chain.evaluate(chain.plan(scenario, r, x_c, rho, **kw))

    def fused() -> Any:
        return chain.grasp_batch(scenario, r, x_c, rho, **kw)

    walls = {
        "numpy": _best(numpy, repeat),
        "fused": _best(fused, repeat),
        "numpy_cpu": _best(numpy, repeat, time.process_time),
        "fused_cpu": _best(fused, repeat, time.process_time),
        "fused_threads": _best(lambda: chain.grasp_batch(scenario, r, x_c, rho, parallel=True,
                                                         **kw), repeat),
    }
    return {k: r.size / v for k, v in walls.items()} | {"grasps": r.size, "threads": threads}


def sweep_rate(scenario: str, jobs: int, kernel: str, repeat: int) -> float:
    """Grasps per second of ``sweep()`` on the default grid (runs in the child process)."""
    from underact.core.analytic import chain
    from underact.parameters import dollar_howe_2011 as dh
    from underact.sweep import sweep

    if kernel == "numpy":  # before: the array chain (inherited by forked workers)
        def array_chain(scenario: str, r: Any, x_c: Any, torque_ratio: Any, **params: Any) -> Any:
            return chain.evaluate(chain.plan(scenario, r, x_c, torque_ratio, **params))

        chain.grasp_batch = array_chain  # type: ignore[assignment]
    # The paper's chain (the sweep's default mechanics is the contact engine)
    sweep(0.5, [0.0, 0.1], 1.0, scenario=scenario, mechanics="paper", backend="serial")  # JIT caches
    grid = (dh.RADII, dh.offsets(), dh.TORQUE_RATIOS)
    wall = _best(lambda: sweep(*grid, scenario=scenario, mechanics="paper", travel=CASES[scenario],
                               jobs=jobs, progress=False), repeat)
    return float(np.prod([g.size for g in grid])) / wall


def measure_sweep(scenario: str, jobs: int, kernel: str, repeat: int) -> float:
    """:func:`sweep_rate` in a fresh interpreter."""
    out = subprocess.run([sys.executable, __file__, "--case", scenario, str(jobs), kernel,
                          str(repeat)], check=True, capture_output=True, text=True)
    return float(json.loads(out.stdout))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", default=",".join(CASES))
    parser.add_argument("--repeat", type=int, default=3, help="runs per case; the fastest counts")
    parser.add_argument("--no-sweep", action="store_true", help="kernel columns only")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument("--case", nargs=4, metavar=("SCENARIO", "JOBS", "KERNEL", "REPEAT"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        print(json.dumps(sweep_rate(args.case[0], int(args.case[1]), args.case[2],
                                    int(args.case[3]))))
        return
    sweeps = [] if args.no_sweep else [(j, k) for j in (1, 2) for k in ("numpy", "fused")]
    table = Table([("scenario", 8, "s"), ("grasps", 8, ",d"), ("numpy 1c", 10, ",.0f"),
                   ("fused 1c", 10, ",.0f"), ("fused 2t", 10, ",.0f"), ("cpu numpy", 10, ",.0f"),
                   ("cpu fused", 10, ",.0f")]
                  + [(f"sweep j{j} {k}", 15, ",.0f") for j, k in sweeps] + [("speed-up", 8, ".1f")],
                  markdown=args.markdown)
    table.header()
    with Speed() as speed:
        for scenario in args.scenarios.split(","):
            k = kernel_rates(scenario, args.repeat)
            rates = [measure_sweep(scenario, jobs, kernel, args.repeat) for jobs, kernel in sweeps]
            table.row(scenario, k["grasps"], k["numpy"], k["fused"], k["fused_threads"],
                      k["numpy_cpu"], k["fused_cpu"], *rates, k["fused"] / k["numpy"])
    print(speed.line())


if __name__ == "__main__":
    main()
