"""underact: design compliant, underactuated robot hands.

Implements the quasi-static grasp model of Dollar & Howe (2011), its sweeps
over torque ratio, object size and position, and its quality measures.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("underact")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

from .core.options import SCENARIOS
from .core.outcomes import Outcome

__all__ = ["__version__", "Outcome", "SCENARIOS"]
