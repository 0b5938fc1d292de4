"""The one exception type that marks bad user input.

The CLI turns a :class:`GenieInputError` into a one-line message and a non-zero exit.
Library callers can catch it to tell a wrong file, shape, index or value apart from a bug.
"""

from __future__ import annotations


class GenieInputError(ValueError):
    """Bad input from the user: a wrong file, shape name, index, value or path."""
