"""Import every command module so that each registers itself on the app."""

from __future__ import annotations

from . import crosscheck, grasp, reproduce, sweep  # noqa: F401
