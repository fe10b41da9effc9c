"""Argument checks shared by the public API: one place that turns bad input into clear errors."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np

from .errors import LimitError, ParameterError

#: Largest integer handed to the core (fits every usize/u64 argument).
MAX_INT = 2**62


def real(name: str, value: Any, *, positive: bool = False, minimum: float | None = None) -> float:
    """A finite real number (bool is rejected); optionally > 0 or >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ParameterError(f"invalid {name} = {v}: expected a finite number")
    if positive and v <= 0:
        raise ParameterError(f"invalid {name} = {v}: expected a finite number > 0")
    if minimum is not None and v < minimum:
        raise ParameterError(f"invalid {name} = {v}: expected a finite number >= {minimum}")
    return v


def fraction(name: str, value: Any) -> float:
    """A number in [0, 1]."""
    v = real(name, value)
    if not 0.0 <= v <= 1.0:
        raise ParameterError(f"invalid {name} = {v}: expected a number in [0, 1]")
    return v


def integer(
    name: str,
    value: Any,
    *,
    minimum: int = 0,
    maximum: int | None = None,
    raise_with: str | None = None,
) -> int:
    """An integer (Python or NumPy; bool rejected) >= ``minimum`` (and <= ``maximum``). Over
    ``maximum`` is a :class:`LimitError` whose message names ``raise_with``, the keyword that raises
    the limit, if there is one."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    v = int(value)
    if v < minimum:
        raise ParameterError(f"invalid {name} = {v}: expected an integer >= {minimum}")
    if v > (MAX_INT if maximum is None else maximum):
        hint = f"; raise it with {raise_with}= if intended" if raise_with else ""
        raise LimitError(
            f"{name} = {v} exceeds the limit of {MAX_INT if maximum is None else maximum}{hint}"
        )
    return v


def boolean(name: str, value: Any) -> bool:
    """A bool (NumPy's too); anything else is a TypeError."""
    if not isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be a bool, got {type(value).__name__}")
    return bool(value)


def choice(name: str, value: Any, options: Iterable[str]) -> str:
    """One of a few strings."""
    opts = tuple(options)
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, one of {opts}, got {type(value).__name__}")
    if value not in opts:
        accepted = ", ".join(repr(o) for o in opts)
        raise ParameterError(f"invalid {name} = {value!r}: expected one of {accepted}")
    return value


def point(name: str, value: Any) -> tuple[float, float]:
    """A pair of finite numbers."""
    if isinstance(value, str | bytes) or not isinstance(value, Iterable | np.ndarray):
        raise TypeError(f"{name} must be a pair (x, y) of numbers, got {type(value).__name__}")
    items = (
        list(np.asarray(value, dtype=object).ravel())
        if isinstance(value, np.ndarray)
        else list(value)
    )
    if len(items) != 2:
        raise ParameterError(f"invalid {name} = {value!r}: expected a pair (x, y)")
    return (real(f"{name}[0]", items[0]), real(f"{name}[1]", items[1]))


def points(name: str, value: Any, *, min_rows: int = 1) -> np.ndarray:
    """An (N, 2) array of finite numbers, returned as C-contiguous float64 (a copy only if needed)."""
    if isinstance(value, str | bytes):
        raise TypeError(f"{name} must be an array of shape (N, 2), got {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise TypeError(f"{name} must be an array of shape (N, 2): {exc}") from None
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ParameterError(f"invalid {name} with shape {arr.shape}: expected shape (N, 2)")
    if arr.shape[0] < min_rows:
        raise ParameterError(
            f"invalid {name} with {arr.shape[0]} rows: expected at least {min_rows}"
        )
    out = np.ascontiguousarray(arr, dtype=np.float64)
    bad = ~np.isfinite(out).all(axis=1)
    if bad.any():
        i = int(np.argmax(bad))
        raise ParameterError(
            f"invalid {name}: row {i} = {tuple(out[i])} is not finite; expected finite numbers"
        )
    return out


def frozen_array(a: np.ndarray) -> np.ndarray:
    """Marks an array read-only, so frozen results stay frozen."""
    a.setflags(write=False)
    return a
