"""The machine a benchmark ran on, and how fast it was running at the time.

A shared virtual machine's speed drifts (here by up to 1.5-2x from minute to
minute): a benchmark's table means little without the machine's speed at the
moment it ran. Each benchmark script prints, under its table::

    machine: Intel(R) Xeon(R) Processor, 2 cores, 24 GiB; probe 45 ms before, 48 ms after; steal 0.0 %

- ``probe``: the fastest of five runs of a fixed pure-Python loop (no NumPy, no
  compiled code, nothing of underact's), timed before and after the benchmark. It
  only depends on the machine, so two tables can be compared by their probes: a
  table taken with a probe 1.5x longer was taken on a machine 1.5x slower.
- ``steal``: the share of the CPU time the hypervisor gave to other guests during
  the benchmark (Linux's ``/proc/stat``; absent elsewhere).

Used by the scripts of this folder (run as ``python benchmarks/bench_*.py``)::

    from machine import Speed
    with Speed() as speed:
        ...  # the benchmark
    print(speed.line())
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path
from types import TracebackType

#: Iterations of the probe's loop (43-53 ms on the project's machine at its usual speed).
PROBE_LOOP = 1_000_000


def _loop(n: int) -> float:
    """The probe's work: a fixed floating-point recurrence, ``n`` steps."""
    x = 0.5
    for _ in range(n):
        x = 3.9 * x * (1.0 - x)
    return x


def probe(repeat: int = 5) -> float:
    """The fastest of ``repeat`` runs of the probe's loop [s]."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        _loop(PROBE_LOOP)
        best = min(best, time.perf_counter() - start)
    return best


def _cpu_ticks() -> tuple[int, int] | None:
    """(steal, total) clock ticks of all CPUs since boot, or None without ``/proc/stat``."""
    try:
        fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]
    except OSError:
        return None
    ticks = [int(f) for f in fields[:8]]  # user nice system idle iowait irq softirq steal
    return (ticks[7], sum(ticks)) if len(ticks) == 8 else None


def describe() -> str:
    """CPU model, cores available to this process and memory, in one line."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    memory = ""
    try:
        kib = int(Path("/proc/meminfo").read_text().split("\n", 1)[0].split()[1])
        memory = f", {kib / 2**20:.0f} GiB"
    except (OSError, IndexError, ValueError):
        pass
    return f"{model}, {cores} cores{memory}"


class Speed:
    """Probe the machine before and after a block and count the steal time between."""

    def __enter__(self) -> Speed:
        self.before = probe()
        self._ticks = _cpu_ticks()
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        ticks = _cpu_ticks()
        self.steal = None
        if ticks is not None and self._ticks is not None and ticks[1] > self._ticks[1]:
            self.steal = (ticks[0] - self._ticks[0]) / (ticks[1] - self._ticks[1])
        self.after = probe()

    def line(self) -> str:
        """The line a benchmark prints under its table."""
        steal = "" if self.steal is None else f"; steal {100 * self.steal:.1f} %"
        return (f"machine: {describe()}; probe {1000 * self.before:.0f} ms before, "
                f"{1000 * self.after:.0f} ms after{steal}")
