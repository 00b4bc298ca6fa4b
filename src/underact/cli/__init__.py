"""Command-line interface: ``underact COMMAND``.

Each command lives in its own module and registers itself on :data:`app`.
"""

from __future__ import annotations

# Importing the command modules registers their commands on ``app``.
from . import grasp as _grasp  # noqa: F401
from ._app import app, main

for _name in ("sweep", "reproduce", "crosscheck"):
    try:
        __import__(f"{__name__}.{_name}")
    except ModuleNotFoundError as _exc:  # a command module not written yet
        if _exc.name != f"{__name__}.{_name}":
            raise

__all__ = ["app", "main"]
