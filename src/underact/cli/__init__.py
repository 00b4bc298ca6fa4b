"""Command-line interface: ``underact COMMAND``.

Each command lives in its own module and registers itself on :data:`app`
when imported.
"""

from __future__ import annotations

from . import crosscheck, explore, export_mjcf, grasp, reproduce, sweep  # noqa: F401
from ._app import app, main

__all__ = ["app", "main"]
