"""User-facing errors.

Every error a user can cause (bad config, bad CLI input, an unstable run) is raised as a
:class:`ChutelineError` subclass whose message is one line naming the field and, where it
applies, the allowed range. The CLI prints that line and exits with code 2.
"""

from __future__ import annotations


class ChutelineError(Exception):
    """Base class of errors caused by user input; the message is one line."""


class ConfigError(ChutelineError):
    """A parameter file or override is invalid (unknown key, wrong type, out of range)."""


class SimulationError(ChutelineError):
    """A run could not produce a trustworthy result (instability, too many events)."""


def quote(value: object, limit: int = 60) -> str:
    """``repr(value)`` cut to ``limit`` characters, for quoting user input in a one-line error."""
    text = repr(value)
    if len(text) > limit:
        text = text[: limit - 3] + "..."
    return text.replace("\n", " ")


class ResourceError(ChutelineError):
    """The work asked for would exceed this machine's memory or a stated work limit."""


class OutputError(ChutelineError):
    """An output path cannot be written as asked (a conflict, a lock held, no permission)."""


def one_line(msg: str, limit: int = 500) -> str:
    """An error message as one line of at most ``limit`` characters (what the CLI prints)."""
    text = " ".join(str(msg).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
