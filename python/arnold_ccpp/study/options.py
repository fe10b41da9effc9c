"""Keyword-option mappings of a study, checked against the names they accept."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import ParameterError


def _given(options: Mapping[str, Any], name: str, default: Any) -> Any:
    """``options[name]``, or ``default`` when it is missing or None."""
    x = options.get(name)
    return default if x is None else x


def _int_attr(obj: Any, name: str) -> int | None:
    """``obj.name`` if it is an integer (not a bool), else None."""
    x = getattr(obj, name, None)
    return int(x) if isinstance(x, int | np.integer) and not isinstance(x, bool) else None


def _options(
    name: str, given: Mapping[str, Any] | None, allowed: tuple[str, ...]
) -> dict[str, Any]:
    """A mapping of keyword options, its keys checked against ``allowed``."""
    if given is None:
        return {}
    if not isinstance(given, Mapping):
        raise TypeError(
            f"{name} must be a mapping of {', '.join(allowed)}, got {type(given).__name__}"
        )
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise ParameterError(f"invalid {name} keys {unknown}: expected any of {list(allowed)}")
    return dict(given)
