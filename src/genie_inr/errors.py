"""The exception types that mark bad user input, and a result that failed its own check.

The CLI turns a :class:`GenieInputError` into a one-line message and exit 2, and a
:class:`ResultCheckError` into a one-line message and exit 3. Library callers can catch them to
tell a wrong file, shape, index or value, or a run that produced garbage, apart from a bug.
"""

from __future__ import annotations


class GenieInputError(ValueError):
    """Bad input from the user: a wrong file, shape name, index, value or path."""


class ResultCheckError(RuntimeError):
    """A run that finished and wrote its outputs, whose result failed its own check (a fit with no surface, say).

    The outputs stay, for inspection; the message says what failed and its likely cause.
    """
