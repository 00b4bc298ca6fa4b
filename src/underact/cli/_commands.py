"""Import every command module so that each registers itself on the app."""

from __future__ import annotations

from . import crosscheck, design, explore, export_mjcf, grasp, reproduce, sweep  # noqa: F401
