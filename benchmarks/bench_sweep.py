"""Throughput and memory of :func:`underact.sweep.sweep` on the paper's default grid.

Runs each (scenario, jobs) case in a fresh Python process, so start-up costs
(process pool, JIT caches) are counted and peak memory is that case's own, and
prints a table::

    python benchmarks/bench_sweep.py                 # both mechanics, scenarios 1, 1a, 2, 2b; 1 and all cores
    python benchmarks/bench_sweep.py --mechanics contacts --scenarios 1 --jobs 1,2
    python benchmarks/bench_sweep.py --mechanics contacts,contacts:creep --jobs 1   # each contact law

A mechanics ``contacts:LAW`` is the contact engine under that contact law
(``skin``, the default, or ``creep``).

``wall s`` is the time of the fastest of ``--repeat`` ``sweep()`` calls
(process pool start, grid evaluation and Dataset assembly), after an untimed
two-grasp sweep has done the one-time lazy imports and JIT-cache loads.
``cpu s`` is the least CPU time of those calls (user + system, this process
and its workers) and ``cpu rate`` the grasps per CPU second: on a shared
machine they move less than wall time. ``peak MiB`` is the peak resident
memory of the main process plus that of the largest worker times the number
of workers: an upper bound, as forked workers share the pages of the libraries.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

from machine import Speed
from table import Table

#: Scenario 1a is benchmarked with the forward travel of Fig. 13.
CASES = {"1": 0.0, "1a": 0.09, "2": 0.0, "2b": 0.0}


def _cpu() -> float:
    """CPU time [s] of this process and its finished workers (user + system)."""
    own, workers = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + workers.ru_utime + workers.ru_stime


def run_case(mechanics: str, scenario: str, jobs: int, repeat: int) -> dict[str, float]:
    """Sweep the default grid ``repeat`` times; the fastest run (runs in the child process)."""
    from underact.parameters import dollar_howe_2011 as dh
    from underact.sweep import sweep

    mechanics, _, law = mechanics.partition(":")
    options = {"contact_law": law} if law else {}
    sweep(0.5, [0.0, 0.1], 1.0, scenario=scenario, mechanics=mechanics,
          backend="serial", **options)  # lazy imports, JIT caches
    walls, cpus = [], []
    for _ in range(repeat):
        start, cpu = time.perf_counter(), _cpu()
        ds = sweep(dh.RADII, dh.offsets(), dh.TORQUE_RATIOS, scenario=scenario,
                   mechanics=mechanics, travel=CASES[scenario], jobs=jobs, progress=False, **options)
        walls.append(time.perf_counter() - start)
        cpus.append(_cpu() - cpu)
    main = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    worker = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return {"grasps": int(ds["outcome"].size), "wall": min(walls), "cpu": min(cpus),
            "peak": main + (jobs * worker if jobs > 1 else 0.0)}


def measure(mechanics: str, scenario: str, jobs: int, repeat: int) -> dict[str, float]:
    """Run :func:`run_case` in a fresh interpreter and return its measurements."""
    out = subprocess.run([sys.executable, __file__, "--case", mechanics, scenario, str(jobs),
                          str(repeat)],
                         check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def main() -> None:
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mechanics", default="paper,contacts")
    parser.add_argument("--scenarios", default=",".join(CASES))
    parser.add_argument("--jobs", default=",".join(dict.fromkeys(["1", str(cores)])))
    parser.add_argument("--repeat", type=int, default=3, help="runs per case; the fastest counts")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument("--case", nargs=4, metavar=("MECHANICS", "SCENARIO", "JOBS", "REPEAT"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        print(json.dumps(run_case(args.case[0], args.case[1], int(args.case[2]), int(args.case[3]))))
        return
    table = Table([("mechanics", 14, "s"), ("scenario", 8, "s"), ("jobs", 4, "d"),
                   ("grasps", 8, ",d"), ("wall s", 7, ".2f"), ("grasps/s", 10, ",.0f"),
                   ("per core", 10, ",.0f"), ("cpu s", 6, ".2f"), ("cpu rate", 10, ",.0f"),
                   ("peak MiB", 8, ".0f")], markdown=args.markdown)
    table.header()
    with Speed() as speed:
        for mechanics in args.mechanics.split(","):
            for scenario in args.scenarios.split(","):
                for jobs in (int(j) for j in args.jobs.split(",")):
                    m = measure(mechanics, scenario, jobs, args.repeat)
                    rate = m["grasps"] / m["wall"]
                    table.row(mechanics, scenario, jobs, m["grasps"], m["wall"], rate, rate / jobs,
                              m["cpu"], m["grasps"] / m["cpu"], m["peak"])
    print(speed.line())


if __name__ == "__main__":
    main()
