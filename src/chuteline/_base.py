"""Shared pydantic base for parameter models: frozen, unknown keys forbidden, numbers finite.

A number field refuses NaN and infinity (``allow_inf_nan=False``) and a boolean (YAML ``true``
would otherwise read as 1), also inside lists, so a parameter file or an override cannot pass
``.nan``, ``.inf`` or ``true`` where a number is meant.
"""

from __future__ import annotations

import typing
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationInfo, field_validator

BASE_CONFIG = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)


def _takes_bool(annotation: Any) -> bool:
    """Whether a field's type admits a boolean (bool itself, Any, or a union holding one)."""
    if annotation is bool or annotation is Any:
        return True
    return any(_takes_bool(a) for a in typing.get_args(annotation) if not isinstance(a, (str, int)))


def _holds_bool(value: Any) -> bool:
    if isinstance(value, bool):
        return True
    if isinstance(value, (list, tuple)):
        return any(_holds_bool(v) for v in value)
    return False


def refuse_booleans(cls: type[BaseModel], value: Any, info: ValidationInfo) -> Any:
    """Before-validator body: a boolean where the field wants a number is an error."""
    field = cls.model_fields.get(info.field_name or "")
    if field is not None and _holds_bool(value) and not _takes_bool(field.annotation):
        raise ValueError(f"a number is required, not a boolean ({value!r})")
    return value


class Params(BaseModel):
    """Base of every parameter model: immutable, unknown keys are errors, numbers finite, no booleans."""

    model_config = BASE_CONFIG

    @field_validator("*", mode="before")
    @classmethod
    def _no_booleans(cls, value: Any, info: ValidationInfo) -> Any:
        return refuse_booleans(cls, value, info)


class SpecBase(BaseModel):
    """Base of the sweep, calibration and optimisation specs: as :class:`Params`, defaults unchecked."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _no_booleans(cls, value: Any, info: ValidationInfo) -> Any:
        return refuse_booleans(cls, value, info)


def non_finite(value: Any) -> bool:
    """Whether ``value`` (a number, or lists and mappings of them) holds a NaN or an infinity."""
    if isinstance(value, float):
        return value != value or value in (float("inf"), float("-inf"))
    if isinstance(value, (list, tuple)):
        return any(non_finite(v) for v in value)
    if isinstance(value, dict):
        return any(non_finite(v) for v in value.values())
    return False
