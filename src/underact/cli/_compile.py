"""The line a command prints when Numba starts compiling its kernels.

The kernels are compiled when first called and cached on disk (under the folder that
:mod:`underact.core` names), so a command compiles only on its first run after an
install or a change of the kernels, and only the kernels it calls. That first run can
take minutes with no output of its own; a listener on Numba's compile event prints one
line on stderr when the first compilation starts (a kernel loaded from the cache is no
compile event, so a warm run prints nothing).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from numba.core import event

#: Compile time of a command's first run on a fresh cache [s], by command and mechanics
#: (``--mechanics``, the command's default if not given), from ``benchmarks/bench_compile.py``
#: on the project's 2-core machine: the compile's CPU time where measured (the engine's
#: 33 kernels about 90 s, the chain's 18 kernels 5.4 s), which is its wall time on an idle core,
#: else the wall time (``reproduce --quick``, 424 s with the cores busy). Numba compiles a
#: kernel when it is first called, so a command compiles only what it runs.
COMPILE_SECONDS = {("grasp", "contacts"): 90, ("grasp", "paper"): 6, ("sweep", "contacts"): 90,
                   ("sweep", "paper"): 15, ("design", "contacts"): 60,
                   ("reproduce", "paper"): 420}
#: A command's mechanics when it names none: the engine, except ``reproduce``.
DEFAULT_MECHANICS = {"reproduce": "paper"}


def notice(command: str | None, mechanics: str | None = None) -> str:
    """The line printed before the kernels of ``command`` compile under ``mechanics``
    (commands not in :data:`COMPILE_SECONDS` run the contact engine as ``grasp`` does)."""
    name = command or "grasp"
    key = (name, mechanics or DEFAULT_MECHANICS.get(name, "contacts"))
    seconds = COMPILE_SECONDS.get(key, COMPILE_SECONDS["grasp", "paper" if key[1] == "paper" else "contacts"])
    minutes = f"{seconds / 60:.0f} min" if seconds >= 120 else f"{seconds} s"
    return (f"underact: compiling the kernels, first run only, about {minutes} "
            "(longer on a busy machine; cached for the next runs)")


def command_of(argv: Sequence[str]) -> tuple[str | None, str | None]:
    """The command named in ``argv`` (the arguments after the program's name) and the value
    of its ``--mechanics``, each None if not given (a comma list that names the contact
    engine counts as the engine, the longer compile)."""
    from ._app import COMMAND_MODULES

    first = next((a for a in argv if not a.startswith("-")), None)
    mechanics = None
    for i, arg in enumerate(argv):
        if arg == "--mechanics" and i + 1 < len(argv):
            mechanics = argv[i + 1]
        elif arg.startswith("--mechanics="):
            mechanics = arg.split("=", 1)[1]
    if mechanics is not None:
        mechanics = "contacts" if "contacts" in mechanics.split(",") else mechanics
    return (first if first in COMMAND_MODULES else None), mechanics


class Notice(event.Listener):
    """A listener of Numba's compile events that prints :func:`notice` once, at the first
    compile of this process (a worker forked after it inherits ``shown``)."""

    def __init__(self, command: str | None, mechanics: str | None = None) -> None:
        self.command, self.mechanics = command, mechanics
        self.shown = False

    def on_start(self, event: Any) -> None:
        if not self.shown:
            self.shown = True
            print(notice(self.command, self.mechanics), file=sys.stderr, flush=True)

    def on_end(self, event: Any) -> None:
        pass


#: The listener :func:`install` registered in this process, if any.
_installed: list[Notice] = []


def install(argv: Sequence[str] | None = None) -> Notice:
    """Print :func:`notice` on stderr when this process first compiles a kernel; returns the
    listener. ``argv`` names the command (default ``sys.argv[1:]``); a second call replaces
    the first's listener (one line per command, however many run in one interpreter)."""
    uninstall()
    listener = Notice(*command_of(sys.argv[1:] if argv is None else argv))
    event.register("numba:compile", listener)
    _installed.append(listener)
    return listener


def uninstall() -> None:
    """Remove the listener of :func:`install`, if any."""
    while _installed:
        event.unregister("numba:compile", _installed.pop())
