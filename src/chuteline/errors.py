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
