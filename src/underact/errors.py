"""Exceptions raised by underact."""

from __future__ import annotations


class UnderactError(Exception):
    """Base class of underact's errors."""


class InvalidParameterError(UnderactError, ValueError):
    """A parameter is outside its allowed range; the message names both."""

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name, self.value, self.allowed = name, value, allowed
        super().__init__(f"{name} = {value!r} is invalid: must be {allowed}")
