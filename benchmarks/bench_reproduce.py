"""Wall and CPU time of ``underact reproduce``, step by step.

Runs :func:`underact.paper.pipeline.reproduce` into a fresh temporary folder
(no sweep cache to reuse) in a fresh interpreter, after an untimed ``--quick``
run in another fresh folder has filled the JIT cache, and prints a table::

    python benchmarks/bench_reproduce.py              # the full run, the fastest of 2
    python benchmarks/bench_reproduce.py --quick --repeat 3

Rows: each step the progress bar counts, with the time from the start of the
run to its end (``at s``) and its own time in the main process (``step s``;
figures drawn by worker processes finish while other steps run, so their
steps take no time of their own here), then the import of the package, the
whole run, the whole process (interpreter start, import, run and exit: what
the command takes), and the CPU time of the process and its workers
(``cpu s``). The run is the one of the README's first command (the process
set up as the console script sets it up: :func:`underact.cli.set_process_defaults`).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from machine import Speed
from table import Table


def run_case(out: str, quick: bool) -> dict[str, Any]:
    """One timed run into ``out`` (runs in the child process)."""
    from underact.cli import set_process_defaults

    set_process_defaults()  # as the console script, before NumPy loads
    start = time.perf_counter()
    from underact.paper import pipeline

    imported = time.perf_counter() - start
    steps: list[tuple[str, float, float]] = []
    origin = time.perf_counter()

    @contextmanager
    def timed_step(bar: Any, name: str) -> Any:
        begin = time.perf_counter()
        yield
        now = time.perf_counter()
        steps.append((name, now - origin, now - begin))

    pipeline._step = timed_step  # the pipeline's progress steps, timed
    result = pipeline.reproduce(Path(out), quick=quick)
    cpu = sum(getattr(resource.getrusage(who), f) for who in (resource.RUSAGE_SELF,
                                                               resource.RUSAGE_CHILDREN)
              for f in ("ru_utime", "ru_stime"))
    return {"import": imported, "run": result.seconds, "cpu": cpu, "steps": steps}


def measure(quick: bool) -> dict[str, Any]:
    """:func:`run_case` in a fresh interpreter and a fresh folder; ``process``: that
    interpreter's wall time, from its start to its exit."""
    with tempfile.TemporaryDirectory() as out:
        args = [sys.executable, __file__, "--case", out] + (["--quick"] if quick else [])
        start = time.perf_counter()
        done = subprocess.run(args, check=True, capture_output=True, text=True)
        process = time.perf_counter() - start
    return {**json.loads(done.stdout), "process": process}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="time the --quick run")
    parser.add_argument("--repeat", type=int, default=2, help="runs; the fastest is shown")
    parser.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    parser.add_argument("--case", metavar="OUT", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        print(json.dumps(run_case(args.case, args.quick)))
        return
    measure(quick=True)  # fills the JIT cache: compilation is not the run's time
    with Speed() as speed:
        runs = [measure(args.quick) for _ in range(args.repeat)]
    best = min(runs, key=lambda m: m["run"])
    table = Table([("step", 28, "<s"), ("at s", 7, ".2f"), ("step s", 7, ".2f")],
                  markdown=args.markdown)
    table.header()
    for name, at, own in best["steps"]:
        if own >= 0.005:
            table.row(name, at, own)
    table.row("import underact", "", best["import"])
    table.row("reproduce" + (" --quick" if args.quick else ""), "", best["run"])
    table.row("whole process", "", best["process"])
    table.row("cpu s (with workers)", "", best["cpu"])
    print("runs: " + ", ".join(f"{m['run']:.2f}" for m in runs) + " s; whole processes: "
          + ", ".join(f"{m['process']:.2f}" for m in runs) + " s")
    print(speed.line())


if __name__ == "__main__":
    main()
