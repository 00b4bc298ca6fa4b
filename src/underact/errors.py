"""Exceptions raised by underact."""

from __future__ import annotations


class UnderactError(Exception):
    """Base class of underact's errors."""


class InvalidParameterError(UnderactError, ValueError):
    """A parameter is outside its allowed range; the message names both."""

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"{name} = {value!r} is invalid: must be {allowed}")


class ResultFileError(UnderactError):
    """A result file is missing, damaged, partial or not underact's; the message names it."""

    def __init__(self, path: object, problem: str) -> None:
        self.path, self.problem = path, problem
        super().__init__(f"{path}: {problem}")


class Interrupted(KeyboardInterrupt):
    """A run stopped by SIGINT or SIGTERM; ``str()`` is the one line to show the user."""
