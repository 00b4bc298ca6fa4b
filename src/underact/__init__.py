"""underact: design compliant, underactuated robot hands.

Implements the quasi-static grasp model of Dollar & Howe (2011), its sweeps
over torque ratio, object size and position, and its quality measures.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version
from typing import Any

try:
    __version__ = version("underact")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

__all__ = ["__version__", "Outcome", "SCENARIOS"]


def __getattr__(name: str) -> Any:
    """``Outcome`` and ``SCENARIOS``, imported when first asked for: importing the package
    imports neither NumPy nor Numba, so the console script can set up the process first
    (:func:`underact.cli.main`)."""
    if name == "Outcome":
        from .core.outcomes import Outcome

        return Outcome
    if name == "SCENARIOS":
        from .core.options import SCENARIOS

        return SCENARIOS
    raise AttributeError(f"module 'underact' has no attribute {name!r}")
