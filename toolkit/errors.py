"""The one exception hierarchy of locomo.

Designer mistakes are findings, not exceptions. These are for the caller's mistakes (a path that
does not exist, a bad option) and for inputs that cannot be processed at all.
"""

from __future__ import annotations


class LocomoError(Exception):
    """Base of all locomo errors; ``exit_code`` is what the CLI exits with."""

    exit_code = 2


class UsageError(LocomoError):
    """Bad arguments or configuration (exit 2)."""


class InputError(LocomoError):
    """An input file that cannot be read or used (exit 2)."""


class FindingsError(LocomoError):
    """The job cannot go on because the input has findings (exit 1); they are attached."""

    exit_code = 1

    def __init__(self, message: str, findings: list | None = None) -> None:
        super().__init__(message)
        self.findings = findings or []


class NavigationError(LocomoError):
    """No path: a start or goal off the walkable area, or no route between them (exit 1)."""

    exit_code = 1


class OutputError(LocomoError):
    """Standard output cannot be written (a full disk, closed, a device error): exit 2, not success."""
