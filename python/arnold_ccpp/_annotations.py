"""Evaluated annotations for ``help()`` and ``inspect.signature``.

The package's modules use ``from __future__ import annotations`` (so annotations may name types
defined later), which leaves every annotation a string: ``help(plan_coverage)`` would show
``ws: 'Workplace'``. :func:`resolve` replaces the strings of the public functions, classes and
their methods by the objects they name, once, at import.
"""

import inspect
import typing
from collections.abc import Iterable
from typing import Any


def _resolve_one(fn: Any) -> None:
    ann = getattr(fn, "__annotations__", None)
    if not ann or not any(isinstance(a, str) for a in ann.values()):
        return
    try:
        hints = typing.get_type_hints(fn)
    except Exception:  # a name only importable for type checkers: keep the strings
        return
    # get_type_hints turns a bare None into NoneType; show it as written
    fn.__annotations__ = {
        k: None if hints.get(k) is type(None) else hints.get(k, a) for k, a in ann.items()
    }


def resolve(objects: Iterable[Any]) -> None:
    """Evaluates the annotations of each function, and of each class's methods (its generated
    ``__init__`` included), in place."""
    for obj in objects:
        if inspect.isclass(obj):
            for member in vars(obj).values():
                target = member.fget if isinstance(member, property) else member
                target = getattr(target, "__func__", target)  # staticmethod, classmethod
                if inspect.isfunction(target):
                    _resolve_one(target)
        elif inspect.isfunction(obj):
            _resolve_one(obj)
