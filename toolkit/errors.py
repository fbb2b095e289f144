"""The one exception hierarchy of locomo.

Designer mistakes are findings, not exceptions. These are for the caller's mistakes (a path that
does not exist, a bad option) and for inputs that cannot be processed at all.
"""

from __future__ import annotations

from collections.abc import Callable


class LocomoError(Exception):
    """Base of all locomo errors; ``exit_code`` is what the CLI exits with."""

    exit_code = 2


class UsageError(LocomoError):
    """Bad arguments or configuration (exit 2)."""


class OptionError(UsageError, ValueError):
    """A value a library function does not take (exit 2). ``requirement`` is a message with the
    parameters it names as ``{name}`` fields, so that each caller spells them its own way: the
    library as its parameter names, the command line as its options (``{budget_ms}`` -> ``--budget-ms``).
    A ``ValueError`` too, for callers that check values that way."""

    def __init__(self, requirement: str, *names: str) -> None:
        self.requirement = requirement
        self.names = names
        super().__init__(self.spelled(str))

    def spelled(self, spell: Callable[[str], str]) -> str:
        """The message with each named parameter written as ``spell(name)``."""
        return self.requirement.format(**{name: spell(name) for name in self.names})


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
