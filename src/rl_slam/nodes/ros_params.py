"""Typed parameter loading: a frozen dataclass of defaults, filled from a parameter-server namespace."""

from __future__ import annotations

import dataclasses
import math
from typing import Any, Optional, Sequence, Type, TypeVar

import rospy

T = TypeVar("T")


class ParamError(ValueError):
    pass


def load(cls: Type[T], namespace: str, defaults: Optional[T] = None, nested: Sequence[str] = ()) -> T:
    """cls with every field read from `namespace/<field>`, taken from `defaults` (or the dataclass's own
    defaults) when unset.

    Unknown keys and ill-typed values raise ParamError naming the parameter, so a typo is never silently ignored.
    `nested` names sub-namespaces that other load() calls read.
    """
    namespace = rospy.resolve_name(namespace).rstrip("/") + "/"
    fields = {f.name: f for f in dataclasses.fields(cls)}
    given = rospy.get_param(namespace[:-1], {}) if rospy.has_param(namespace[:-1]) else {}
    if not isinstance(given, dict):
        raise ParamError(f"{namespace[:-1]} must be a dictionary of parameters, got {given!r}")
    given = {key: value for key, value in given.items() if key not in nested}
    unknown = sorted(set(given) - set(fields))
    if unknown:
        raise ParamError(f"unknown parameter {namespace}{unknown[0]} (known: {', '.join(sorted(fields))})")
    base = cls() if defaults is None else defaults
    values = {name: _coerce(namespace + name, value, type(getattr(base, name))) for name, value in given.items()}
    try:
        return dataclasses.replace(base, **values)  # type: ignore[type-var]
    except ValueError as exc:
        raise ParamError(f"{namespace[:-1]}: {exc}") from None


def _coerce(name: str, value: Any, kind: type) -> Any:
    if kind is bool:
        if not isinstance(value, bool):
            raise ParamError(f"{name} must be true or false, got {value!r}")
        return value
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParamError(f"{name} must be an integer, got {value!r}")
        return value
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ParamError(f"{name} must be a finite number, got {value!r}")
        return float(value)
    if not isinstance(value, kind):
        raise ParamError(f"{name} must be a {kind.__name__}, got {value!r}")
    return value
