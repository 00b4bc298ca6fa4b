"""Design-space sweeps with ``--reduce quality`` on the process backend and a localhost Dask
cluster, and the cost of resuming an interrupted sweep. Prints two tables::

    python benchmarks/bench_scale.py                  # the full 10^8-grasp design sweep
    python benchmarks/bench_scale.py --rest 2 --xc-step 0.005   # a small check (4.3e5 grasps)

The design sweep: ``--rest`` x ``--rest`` rest angles (proximal 10..35 degrees,
distal 10..50 degrees: every pair keeps the fingertips 0.9 l apart, the largest
radius), the paper's 59 torque ratios and 9 sizes, x_c from 0 to 1 in steps of
``--xc-step``: 10 x 10 x 59 x 9 x 2001 = 1.06e8 grasps at the default step
0.0005 (the issue's "x_c step 0.005" gives 201 offsets, 1.07e7 grasps). Each
case runs in a fresh interpreter (``--case``), so start-up costs count and peak
memory is its own. Both tables run the paper's chain (``mechanics="paper"``),
the issue's million-grasps-a-second model; the contact engine is about 20 times
slower (``bench_sweep.py``).

- ``wall s``: :func:`underact.sweep.sweep_to_file` with ``reduce="quality"``,
  store creation to the consolidated ``.zarr``.
- ``client MiB``: peak resident size of the calling process.
- ``worker MiB``: peak resident size of the largest worker (local processes:
  the largest child; Dask: reported by each worker).
- ``efficiency``: wall(1 worker) / (2 x wall(2 workers)) of the same backend.
- ``store KiB``: size of the result on disk.

The resume table runs a sweep of the same size through the CLI (the rest-angle
axes replaced by ``--rest`` stiffness ratios, as the CLI fixes the rest angles;
without reduction when ``--raw``), sends SIGINT when about half of its chunks
are done, resumes with ``--resume``, and compares the result with an
uninterrupted run bit for bit. ``overhead`` is (stopped + resume - whole) / whole.
Dask clusters are a ``dask scheduler`` and ``dask worker`` processes started
here on 127.0.0.1 and stopped at the end.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import Speed
from table import Table

ROOT = Path(__file__).resolve().parents[1]


def grid(rest: int, xc_step: float) -> dict[str, object]:
    import numpy as np

    from underact.parameters import dollar_howe_2011 as dh

    return {"r": dh.RADII, "x_c": dh.offsets(xc_step), "torque_ratio": dh.TORQUE_RATIOS,
            "rest_proximal": np.round(np.linspace(10, 35, rest), 6),
            "rest_distal": np.round(np.linspace(10, 50, rest), 6)}


def run_case(out: str, backend: str, jobs: int, address: str | None, rest: int,
             xc_step: float) -> dict[str, float]:
    """One design sweep in this interpreter; its measurements (runs in the child process)."""
    from underact.sweep import sweep_to_file

    g = grid(rest, xc_step)
    start = time.perf_counter()
    s = sweep_to_file(out, g.pop("r"), g.pop("x_c"), g.pop("torque_ratio"), reduce="quality", mechanics="paper",
                      backend=backend, jobs=None if address else jobs, dask_address=address, progress=False, **g)
    wall = time.perf_counter() - start
    worker = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    if backend == "dask":
        from dask.distributed import Client

        with Client(address) as client:
            rss = client.run(lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
        worker = max(rss.values())
    size = sum(f.stat().st_size for f in Path(out).rglob("*") if f.is_file()) / 1024
    return {"grasps": s.grasps, "chunks": s.chunks, "wall": wall, "worker": worker, "store": size,
            "client": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def measure(backend: str, jobs: int, address: str | None, args: argparse.Namespace,
            folder: Path) -> dict[str, float]:
    out = folder / f"{backend}-{jobs}.zarr"
    cmd = [sys.executable, __file__, "--case", str(out), backend, str(jobs), address or "-",
           "--rest", str(args.rest), "--xc-step", str(args.xc_step)]
    done = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return json.loads(done.stdout)


class DaskCluster:
    """``dask scheduler`` + ``workers`` single-thread ``dask worker`` processes on 127.0.0.1."""

    def __init__(self, workers: int, folder: Path) -> None:
        info = folder / f"scheduler-{workers}.json"
        self.procs = [self._start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                   "--port", "0", "--no-dashboard", "--scheduler-file", str(info)])]
        while not info.exists():
            time.sleep(0.1)
        self.address = json.loads(info.read_text())["address"]
        self.procs += [self._start(["distributed.cli.dask_worker", self.address, "--host",
                                    "127.0.0.1", "--nthreads", "1", "--no-dashboard",
                                    "--local-directory", str(folder)]) for _ in range(workers)]
        from dask.distributed import Client

        with Client(self.address, timeout=60) as client:
            client.wait_for_workers(workers, timeout=120)

    @staticmethod
    def _start(args: list[str]) -> subprocess.Popen[bytes]:
        return subprocess.Popen([sys.executable, "-m", *args], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)

    def close(self) -> None:
        for p in self.procs:
            os.killpg(p.pid, signal.SIGTERM)
        for p in self.procs:
            p.wait()


def design_table(args: argparse.Namespace, folder: Path) -> None:
    table = Table([("backend", 8, "s"), ("workers", 7, "d"), ("grasps", 11, ",d"),
                   ("chunks", 6, "d"), ("wall s", 8, ".1f"), ("grasps/s", 10, ",.0f"),
                   ("client MiB", 10, ".0f"), ("worker MiB", 10, ".0f"), ("efficiency", 10, ".2f"),
                   ("store KiB", 9, ",.0f")], markdown=args.markdown)
    table.header()
    for backend in args.backends.split(","):
        walls: dict[int, float] = {}
        for jobs in (1, 2):
            cluster = DaskCluster(jobs, folder) if backend == "dask" else None
            try:
                m = measure(backend, jobs, cluster.address if cluster else None, args, folder)
            finally:
                if cluster is not None:
                    cluster.close()
            walls[jobs] = m["wall"]
            eff = walls[1] / (2 * walls[2]) if jobs == 2 else "-"
            worker = m["worker"] or "-"  # one local worker runs in the client: no worker process
            table.row(backend, jobs, m["grasps"], m["chunks"], m["wall"], m["grasps"] / m["wall"],
                      m["client"], worker, eff, m["store"])


def cli(args: list[str]) -> list[str]:
    return [sys.executable, "-m", "underact", "sweep", *args]


def sweep_args(args: argparse.Namespace, out: Path) -> list[str]:
    """The CLI sweep of the resume table: sizes x offsets x torque ratios x ``--rest`` stiffness
    ratios (the CLI fixes the rest angles), on the process backend with 2 workers."""
    ratios = ",".join(f"{k:g}" for k in [0.5 + 1.5 * i / max(1, args.rest - 1) for i in range(args.rest)])
    return ["--out", str(out), "--xc-step", str(args.xc_step), "--radius", "0.1:0.9:0.1",
            "--stiffness-ratio", ratios, "--mechanics", "paper", "--quiet", "--jobs", "2",
            *([] if args.raw else ["--reduce", "quality"])]


def resume_table(args: argparse.Namespace, folder: Path) -> None:
    """Uninterrupted run, then a run stopped at about half its chunks and resumed."""
    import numpy as np

    from underact.io import read_dataset
    from underact.store import done, partial_path

    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    whole, cut = folder / "whole.zarr", folder / "cut.zarr"
    start = time.perf_counter()
    subprocess.run(cli(sweep_args(args, whole)), check=True, env=env, capture_output=True)
    t_whole = time.perf_counter() - start
    start = time.perf_counter()
    proc = subprocess.Popen(cli(sweep_args(args, cut)), env=env, stderr=subprocess.PIPE, text=True)
    partial = partial_path(cut)
    total = None
    while proc.poll() is None:
        if partial.exists() and (partial / ".underact-chunks").is_dir():
            import zarr

            total = total or int(zarr.open_group(str(partial), mode="r").attrs["underact_chunks"])
            if len(done(partial)) >= total / 2:
                proc.send_signal(signal.SIGINT)
                break
        time.sleep(0.05)
    _, err = proc.communicate()
    t_cut = time.perf_counter() - start
    kept = len(done(partial)) if partial.exists() else 0
    start = time.perf_counter()
    subprocess.run(cli([*sweep_args(args, cut), "--resume"]), check=True, env=env, capture_output=True)
    t_resume = time.perf_counter() - start
    a, b = read_dataset(whole), read_dataset(cut)
    same = all(np.array_equal(a[v].values, b[v].values, equal_nan=True) for v in a.data_vars)
    table = Table([("grasps", 11, ",d"), ("chunks", 6, "d"), ("whole s", 8, ".1f"),
                   ("stopped s", 9, ".1f"), ("kept", 5, "d"), ("resume s", 8, ".1f"),
                   ("overhead", 8, ".0%"), ("identical", 9, "s")], markdown=args.markdown)
    table.header()
    grasps = int(np.prod([a.sizes[d] for d in a.dims if d not in ("sigma", "x_t")]))
    table.row(grasps, total or 0, t_whole, t_cut, kept, t_resume,
              (t_cut + t_resume - t_whole) / t_whole, str(same))
    print(f"  interrupted run said: {err.strip()!r}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rest", type=int, default=10, help="rest angles per joint")
    parser.add_argument("--xc-step", type=float, default=0.0005, help="x_c step [l]")
    parser.add_argument("--backends", default="process,dask")
    parser.add_argument("--raw", action="store_true", help="resume table without --reduce")
    parser.add_argument("--skip", default="", help="comma list of tables to skip: design,resume")
    parser.add_argument("--markdown", action="store_true", help="print the tables as Markdown")
    parser.add_argument("--case", nargs=4, metavar=("OUT", "BACKEND", "JOBS", "ADDRESS"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        out, backend, jobs, address = args.case
        print(json.dumps(run_case(out, backend, int(jobs), None if address == "-" else address,
                                  args.rest, args.xc_step)))
        return
    folder = Path(tempfile.mkdtemp(prefix="bench-scale-"))
    try:
        print(f"# {os.cpu_count()} cores; rest {args.rest}x{args.rest}, x_c step {args.xc_step}")
        with Speed() as speed:
            if "design" not in args.skip:
                design_table(args, folder)
            if "resume" not in args.skip:
                resume_table(args, folder)
        print(speed.line())
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
