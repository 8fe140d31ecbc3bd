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


#: location parts that name the branch of a union (a sweep spec's kinds of parameter), not a key
BRANCH_TAGS = frozenset({"values", "uniform", "normal", "truncnormal"})


def validation_message(err: object, prefix: str = "", unknown: str = "unknown key", root: str = "") -> str:
    """One line for a pydantic ``ValidationError``: ``prefix: where: what`` (for a ConfigError).

    The first unknown key is named if there is one (a typo explains the other errors), else
    the first error, with the value given (except for a mapping) and how many more errors
    there are. ``where`` is the dotted location (``root`` where it has none, the union
    branches of :data:`BRANCH_TAGS` left out); ``unknown`` is the text for an unknown key.
    Every config, spec and option that pydantic validates is reported through here.
    """
    errs = err.errors()  # type: ignore[attr-defined]
    e = next((x for x in errs if x["type"] == "extra_forbidden"), errs[0])
    loc = ".".join(str(p) for p in e["loc"] if p not in BRANCH_TAGS) or root
    if e["type"] == "extra_forbidden":
        msg, more = unknown, ""
    else:
        msg = e["msg"].removeprefix("Value error, ")
        given = e.get("input")
        if given is not None and e["type"] != "value_error" and not isinstance(given, dict):
            msg = f"{msg} (got {quote(given)})"
        more = f" (and {len(errs) - 1} more errors)" if len(errs) > 1 else ""
    parts = [x for x in (prefix, loc) if x]
    return ": ".join([*parts, f"{msg}{more}"])
