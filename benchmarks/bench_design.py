"""Wall time of the README's design search and of the asymmetry study.

Each case runs in a fresh interpreter (as a user's command does: imports, JIT-cache
loads, worker start-up included), one after the other, after one untimed warm-up
command that fills the compile cache::

    python benchmarks/bench_design.py                       # both cases, --jobs 1 and all cores
    python benchmarks/bench_design.py --only design --jobs 2 --markdown

``wall s`` is the command's wall time, ``cpu s`` the CPU time of it and its
workers (user + system; on a shared machine it moves less than wall time). The
probe of the machine line says how fast the machine was running meanwhile
(:mod:`machine`): compare two tables by their probes.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import Speed
from table import Table

#: The README's design example (its spec sheet included) and the asymmetry study, each a
#: name and its command line; ``--jobs N`` is added for more than one worker.
CASES: dict[str, list[str]] = {
    "design": ["-m", "underact", "design", "--radius", "0.4:0.8:0.1", "--sigma", "0.3",
               "--link-length", "0.05", "--force-budget", "2", "--out", "my-hand", "--quiet"],
    "studies asymmetry": ["-m", "underact.studies", "asymmetry"],
}

#: A short command that loads (or compiles) every kernel the cases call.
WARM_UP = ["-m", "underact", "design", "--radius", "0.5", "--coarse", "2", "--budget", "2", "--quiet"]


def run(args: list[str], cwd: Path) -> tuple[float, float]:
    """Wall and CPU time [s] of ``python args`` (the process and its workers)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True)
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"python {' '.join(args)} failed ({done.returncode}): {done.stderr}")
    return seconds, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", help=f"Comma-separated cases (default: all): {', '.join(CASES)}.")
    parser.add_argument("--jobs", default=",".join(dict.fromkeys(["1", str(cores)])),
                        help="Comma-separated worker counts (default: 1 and all cores).")
    parser.add_argument("--markdown", action="store_true", help="Print the table as Markdown rows.")
    args = parser.parse_args()
    names = args.only.split(",") if args.only else list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        parser.error(f"--only: unknown case {', '.join(unknown)}; one of {', '.join(CASES)}")
    table = Table([("case", 18, "<s"), ("jobs", 4, "d"), ("wall s", 7, ".1f"), ("cpu s", 7, ".1f")],
                  markdown=args.markdown)
    with tempfile.TemporaryDirectory() as tmp, Speed() as speed:
        work = Path(tmp)
        run(WARM_UP, work)
        table.header()
        for name in names:
            for jobs in args.jobs.split(","):
                command = CASES[name] + (["--jobs", jobs] if jobs != "1" else [])
                wall, cpu = run(command, work)
                table.row(name, int(jobs), wall, cpu)
                shutil.rmtree(work / "my-hand", ignore_errors=True)
    print(speed.line())


if __name__ == "__main__":
    main()
