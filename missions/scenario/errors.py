"""Errors of the mission layer.

A :class:`ScenarioError` is what a user sees when a scenario file (or a
``--set`` override) is wrong: one line naming the file, the dotted path of the
field, what was expected and what was found.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

#: A field's place in a scenario: keys and list indices, ``("schedule", 1, "amount")``.
FieldPath = tuple[str | int, ...]


#: Whitespace a message may hold before it is joined into one line.
_WHITESPACE = frozenset(" \t\n\r\x0b\x0c")


def escape_controls(text: str) -> str:
    """``text`` with every non-printable character but plain whitespace written as its
    Python escape (``"\\x1b"``, ``"\\u2028"``), so that an ANSI sequence or a line
    separator in a value cannot act on the terminal or split the message."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c in _WHITESPACE else repr(c)[1:-1] for c in text)


def format_field(parts: Sequence[str | int]) -> str:
    """Format a field path: ``("schedule", 1, "amount")`` -> ``"schedule[1].amount"``."""
    text = ""
    for part in parts:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text


class ScenarioError(ValueError):
    """A scenario file or override that cannot be accepted.

    Parameters
    ----------
    path : str or os.PathLike
        The file (or ``--set KEY=VALUE`` override) the bad content came from.
    field : str or tuple
        The field: a dotted string, or a tuple of keys and list indices
        (``("schedule", 1, "amount")``); empty for whole-file problems.
    message : str
        What was expected and what was found.

    Notes
    -----
    ``str(error)`` is a single line: ``"{path}: {field}: {message}"``, every control
    character of the three written as its escape (:func:`escape_controls`).
    """

    def __init__(self, path: str | os.PathLike[str], field: str | Sequence[str | int],
                 message: object) -> None:
        self.path = escape_controls(str(path))
        if isinstance(field, str):
            self.parts: tuple[str | int, ...] = tuple(field.split(".")) if field else ()
            self.field = escape_controls(field)
        else:
            self.parts = tuple(field)
            self.field = escape_controls(format_field(self.parts))
        self.message = " ".join(escape_controls(str(message)).split())
        super().__init__(str(self))

    def __str__(self) -> str:
        if self.field:
            return f"{self.path}: {self.field}: {self.message}"
        return f"{self.path}: {self.message}"

    def relocated(self, path: str | os.PathLike[str]) -> ScenarioError:
        """The same error attributed to another source ``path``."""
        return ScenarioError(path, self.parts, self.message)
