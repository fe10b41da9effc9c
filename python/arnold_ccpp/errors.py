"""The package's exceptions.

Every error the package raises on purpose is an :class:`ArnoldError`. Bad parameter values are a
:class:`ParameterError`, which is also a :class:`ValueError`, so ``except ValueError`` works as in
NumPy. Wrong types raise the built-in :class:`TypeError`.
"""

from __future__ import annotations


class ArnoldError(Exception):
    """Base class of the package's exceptions."""


class ParameterError(ArnoldError, ValueError):
    """A parameter value outside what is accepted; the message names it, its value and the range."""


class LimitError(ParameterError):
    """A request whose output or working memory would exceed a stated limit (raise it explicitly)."""


class EmptyCandidatesError(ParameterError):
    """A candidate set with no records was given to the planner."""


class NonFiniteError(ArnoldError, ArithmeticError):
    """The integration produced a non-finite state."""


__all__ = [
    "ArnoldError",
    "EmptyCandidatesError",
    "LimitError",
    "NonFiniteError",
    "ParameterError",
]
