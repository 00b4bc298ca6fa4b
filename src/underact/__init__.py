"""underact: design compliant, underactuated robot hands.

Implements the quasi-static grasp model of Dollar & Howe (2011), its sweeps
over torque ratio, object size and position, and its quality measures.
"""

from __future__ import annotations

#: typing costs milliseconds of the start-up, during which a signal cannot be handled yet.
TYPE_CHECKING = False
if TYPE_CHECKING:
    from typing import Any

#: The installed version; read from the package metadata when first asked for.
__version__: str

__all__ = ["__version__", "Outcome", "SCENARIOS"]


def _installed_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("underact")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0.0.0+unknown"


def __getattr__(name: str) -> Any:
    """``__version__``, ``Outcome`` and ``SCENARIOS``, computed or imported when first asked
    for: importing the package imports neither NumPy nor Numba nor :mod:`importlib.metadata`
    (80 ms of start-up on its own), so the console script can set up the process, its signal
    handling first, within milliseconds of the interpreter's start (:func:`underact.cli.main`)."""
    if name == "__version__":
        globals()["__version__"] = value = _installed_version()
        return value
    if name == "Outcome":
        from .core.outcomes import Outcome

        return Outcome
    if name == "SCENARIOS":
        from .core.options import SCENARIOS

        return SCENARIOS
    raise AttributeError(f"module 'underact' has no attribute {name!r}")
