"""Exceptions that the command line turns into exit codes (SPEC: 2 bad input, 1 internal)."""

from __future__ import annotations


class BrepmatchError(Exception):
    """Base class of every error brepmatch raises on purpose."""


class BadInputError(BrepmatchError):
    """The user gave something unusable: a missing, unreadable or malformed file, a bad option.

    The message is one line that names the file (where there is one) and the problem; the CLI
    prints it as is and exits 2.
    """

    def __init__(self, message: str, path: str | None = None) -> None:
        self.path = path
        super().__init__(f"{path}: {message}" if path else message)
