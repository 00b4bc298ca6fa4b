"""Compile time of the Numba kernels, per command, on a fresh cache.

Each command runs twice in a new interpreter with its own empty compile cache
(``NUMBA_CACHE_DIR`` a fresh temporary folder): the first run compiles what the
command calls and caches it, the second loads it. The difference of the two wall
times is the command's compile time, and the difference of their CPU times the compile's
CPU time (which the machine's other load changes less); the table also gives the kernels
the first run cached (Numba's index files), their compiled versions (one per distinct
argument types a kernel was called with: its data files) and whether it printed the
compile notice::

    python benchmarks/bench_compile.py
    python benchmarks/bench_compile.py --only grasp,sweep --markdown

Commands run one after the other (the machine's other cores stay free for what else
runs), from a temporary folder that holds the files they write.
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

#: The commands measured, each a name and its arguments; ``best`` and ``quality`` read
#: the file that ``sweep`` writes before them.
COMMANDS: list[tuple[str, list[str]]] = [
    ("grasp", ["grasp", "--radius", "0.5", "--xc", "0.3", "--torque-ratio", "1.6"]),
    ("grasp --mechanics paper", ["grasp", "--radius", "0.5", "--xc", "0.3", "--torque-ratio", "1.6",
                                 "--mechanics", "paper"]),
    ("sweep", ["sweep", "--scenario", "1", "-r", "0.3,0.9", "--torque-ratio", "0.5:2:0.5",
               "--xc-step", "0.05", "-q", "-o", "small.nc"]),
    ("sweep --mechanics paper", ["sweep", "--scenario", "1", "--mechanics", "paper", "-r", "0.3,0.9",
                                 "--torque-ratio", "0.5:2:0.5", "--xc-step", "0.05", "-q",
                                 "-o", "small-paper.nc"]),
    ("quality", ["quality", "small.nc", "--sigma", "1.5,0.1", "-o", "small-q.nc"]),
    ("best", ["best", "small.nc", "--sigma", "1.5"]),
    ("design", ["design", "--radius", "0.4:0.8:0.1", "--sigma", "0.3", "--link-length", "0.05",
                "--force-budget", "2", "--out", "my-hand", "-q"]),
    ("reproduce --quick", ["reproduce", "--quick", "-q", "-o", "quick-results"]),
]

#: Commands whose files others read, with the commands that read them: run when a reader is
#: measured, whatever ``--only`` says.
NEEDED = {"sweep": {"quality", "best"}}


def run(args: list[str], cache: Path, cwd: Path) -> tuple[float, float, str]:
    """Wall time [s], CPU time [s] (the process and its workers) and stderr of
    ``underact args`` with compile cache ``cache``."""
    env = {k: v for k, v in os.environ.items() if k != "UNDERACT_CACHE_DIR"}
    env["NUMBA_CACHE_DIR"] = str(cache)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "underact", *args], cwd=cwd, env=env,
                          capture_output=True, text=True)
    seconds = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"underact {' '.join(args)} failed ({done.returncode}): {done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return seconds, cpu, done.stderr


#: Folders a command writes that must not exist when it runs again.
OUTPUT_FOLDERS = ("my-hand",)


def _clear_outputs(work: Path) -> None:
    for name in OUTPUT_FOLDERS:
        shutil.rmtree(work / name, ignore_errors=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", help="Comma-separated command names of the table (default: all).")
    parser.add_argument("--markdown", action="store_true", help="Print the table as Markdown rows.")
    args = parser.parse_args()
    wanted = set(args.only.split(",")) if args.only else None
    table = Table([("command", 24, "<s"), ("cold s", 7, ".1f"), ("warm s", 7, ".1f"),
                   ("compile s", 9, ".1f"), ("compile cpu s", 13, ".1f"), ("kernels", 7, "d"),
                   ("versions", 8, "d"), ("notice", 6, "s")],
                  markdown=args.markdown)
    with tempfile.TemporaryDirectory() as tmp, Speed() as speed:
        work = Path(tmp)
        table.header()
        for name, command in COMMANDS:
            if wanted is not None and name not in wanted and not (wanted & NEEDED.get(name, set())):
                continue
            cache = work / f"cache-{len(list(work.glob('cache-*')))}"
            cold, cold_cpu, err = run(command, cache, work)
            _clear_outputs(work)
            warm, warm_cpu, _ = run(command, cache, work)
            if wanted is not None and name not in wanted:
                continue  # run only for the file a later command reads
            kernels = len(list(cache.rglob("*.nbi")))
            versions = len(list(cache.rglob("*.nbc")))
            shown = "yes" if "compiling the kernels" in err else "no"
            table.row(name, cold, warm, cold - warm, cold_cpu - warm_cpu, kernels, versions, shown)
    print(speed.line())


if __name__ == "__main__":
    main()
