"""Argument checks shared by the public API: one place that turns bad input into clear errors."""

from __future__ import annotations

import math
import numbers
import warnings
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


#: The range of the core's signed integer arguments.
_I64 = (-(2**63), 2**63 - 1)


def index(name: str, value: Any) -> int:
    """An integer (Python or NumPy; bool rejected), passed to the core, which validates its value.
    Only a value the core cannot even receive (outside the 64-bit range) is refused here."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    v = int(value)
    if not _I64[0] <= v <= _I64[1]:
        raise LimitError(f"{name} = {v} exceeds the limit of {_I64[1]} (64-bit integers)")
    return v


def number(name: str, value: Any) -> float:
    """A real number (bool rejected) as float, passed to the core, which validates its value."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    return float(value)


def float_array(name: str, value: Any, shape: str) -> np.ndarray:
    """A C-contiguous float64 array of real numbers (a copy only if needed); values and shape
    are the core's to check. ``shape`` names the expected shape in the message."""
    arr = _numeric(name, value, shape)
    return np.ascontiguousarray(arr, dtype=np.float64)


def int_array(name: str, value: Any, shape: str) -> np.ndarray:
    """A C-contiguous int64 array of integers (floats are a TypeError); values are the core's."""
    arr = _numeric(name, value, shape)
    if arr.dtype.kind not in "iu":
        raise TypeError(f"{name} must hold integers, got dtype {arr.dtype}")
    if arr.dtype.kind == "u" and arr.size and int(arr.max()) > _I64[1]:
        raise LimitError(f"{name} holds {int(arr.max())}, over the limit of {_I64[1]}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _numeric(name: str, value: Any, shape: str, *, check_shape: bool = True) -> np.ndarray:
    """``value`` as an array of real numbers; with ``check_shape`` a wrong shape (``"(k,)"`` or
    ``"(k, 2)"``) is a TypeError too."""
    if isinstance(value, str | bytes):
        raise TypeError(f"{name} must be an array of shape {shape}, got {type(value).__name__}")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise TypeError(f"{name} must be an array of shape {shape}: {exc}") from None
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"{name} must hold real numbers, got dtype {arr.dtype}")
    want = 1 if shape.endswith(",)") else 2
    if check_shape and (arr.ndim != want or (want == 2 and arr.shape[1] != 2)):
        raise TypeError(f"{name} must have shape {shape}, got {arr.shape}")
    return arr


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
    arr = _numeric(name, value, "(N, 2)", check_shape=False)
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


def deprecated(old: str, new: str, stacklevel: int = 3) -> None:
    """Warns that ``old`` is a deprecated spelling of ``new`` (a DeprecationWarning pointing at
    the caller's line)."""
    warnings.warn(f"{old} is deprecated; use {new}", DeprecationWarning, stacklevel=stacklevel)


def frozen_array(a: np.ndarray) -> np.ndarray:
    """Marks an array read-only, so frozen results stay frozen."""
    a.setflags(write=False)
    return a


class FrozenDict(dict[str, Any]):
    """A read-only dict (every mutating method raises TypeError); see :func:`deep_freeze`."""

    def _readonly(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("this mapping is read-only (a result's parameters); copy it with thaw()")

    __setitem__ = __delitem__ = _readonly  # type: ignore[assignment]
    clear = pop = popitem = setdefault = update = _readonly  # type: ignore[assignment]
    __ior__ = _readonly  # type: ignore[assignment]

    def __reduce__(self) -> Any:
        return (FrozenDict, (dict(self),))


def deep_freeze(value: Any) -> Any:
    """``value`` with every dict made a :class:`FrozenDict` and every list a tuple, recursively,
    so a result's echoed parameters cannot be edited at any depth."""
    if isinstance(value, dict):
        return FrozenDict({k: deep_freeze(x) for k, x in value.items()})
    if isinstance(value, list | tuple):
        return tuple(deep_freeze(x) for x in value)
    return value


def thaw(value: Any) -> Any:
    """A mutable deep copy of a :func:`deep_freeze` value: dicts and lists (JSON-ready)."""
    if isinstance(value, dict):
        return {k: thaw(x) for k, x in value.items()}
    if isinstance(value, list | tuple):
        return [thaw(x) for x in value]
    return value
