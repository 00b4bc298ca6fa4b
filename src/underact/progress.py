"""Progress of long work on stderr: a tqdm bar on a terminal, plain lines elsewhere.

A bar redrawn in place reads well on a terminal and badly in a log file or a CI
job's output (carriage returns, or nothing at all when disabled there). Off a
terminal, :class:`LogLines` writes a plain line now and then instead: none for
work that ends within :data:`INTERVAL` seconds, so short runs stay silent.
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

from tqdm.auto import tqdm

#: Seconds between two lines of :class:`LogLines`.
INTERVAL = 10.0


class LogLines:
    """The part of tqdm's interface used here, as a line on ``file`` at most every
    :data:`INTERVAL` seconds: ``underact: DESC N/TOTAL UNITs (NAME), T s``; when closed, a
    last line if any was written.

    Parameters
    ----------
    total : the amount of work, in ``unit``.
    desc : what the work is (``sweep``, ``reproduce``).
    unit : the unit of ``total`` (``grasp``, ``step``).
    file : where the lines go (default stderr).
    """

    def __init__(self, total: int, desc: str, unit: str, file: TextIO | None = None) -> None:
        self.total, self.desc, self.unit = total, desc, unit
        self.file = file if file is not None else sys.stderr
        self.n = 0
        self.postfix = ""
        self.start = self.last = time.monotonic()
        self.written = False

    def _line(self) -> str:
        what = f" ({self.postfix})" if self.postfix else ""
        return (f"underact: {self.desc} {self.n:,}/{self.total:,} {self.unit}s{what}, "
                f"{time.monotonic() - self.start:.0f} s")

    def _write(self) -> None:
        print(self._line(), file=self.file, flush=True)
        self.last, self.written = time.monotonic(), True

    def update(self, n: float = 1) -> None:
        """Count ``n`` more units done; write a line if :data:`INTERVAL` has passed."""
        self.n += int(n)
        if time.monotonic() - self.last >= INTERVAL:
            self._write()

    def set_postfix_str(self, text: str) -> None:
        """Name the part of the work under way (shown on the next line)."""
        self.postfix = text

    def refresh(self) -> None:
        """Nothing to redraw: a line is written only as time passes."""

    def close(self) -> None:
        """The last line, ``done``, if the work was long enough to write any."""
        if self.written:
            self.postfix = "done"
            self._write()
            self.written = False

    def __enter__(self) -> LogLines:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def progress_bar(total: int, desc: str, unit: str, show: bool | None,
                 **options: Any) -> tqdm | LogLines:
    """A progress display of ``total`` units of work on stderr.

    Parameters
    ----------
    total, desc, unit : as :class:`LogLines`.
    show : True a tqdm bar, False nothing, None (the default of the commands) a tqdm bar
        on a terminal and :class:`LogLines` elsewhere.
    **options : further options of the tqdm bar (``unit_scale``).
    """
    if show is None and not sys.stderr.isatty():
        return LogLines(total, desc, unit)
    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, disable=show is False, **options)
