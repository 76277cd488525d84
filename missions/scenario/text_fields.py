"""Field types of the scenario's text: strings, scene names, times (docs/scenario_format.md,
"Validation").

A scenario's text ends up in file names (the scene's name names its dataset and a sweep's
run files), in terminal output (titles in ``missions list``, every error message) and in
the TOML that ``missions show`` prints.  So a name is one plain path component, a title is
one line of printable characters, and no text holds a control character (an ANSI escape
``\\x1b[...m`` would act on the terminal that prints it; ``U+2028`` would split its line).
"""

from __future__ import annotations

import datetime
from typing import Any

from missions.scenario.errors import FieldPath, ScenarioError
from missions.scenario.fields import FieldType, found_text

#: Longest scene name, characters: it names files (``NAME.nc``, a sweep's ``NAME-run-0007.nc``),
#: and a file name is at most 255 bytes on the common file systems (ext4, APFS, NTFS).
MAX_NAME_LENGTH = 100
#: Characters a scene name may not hold: path separators of POSIX and Windows.
NAME_FORBIDDEN = ("/", "\\")
#: Earliest and latest epoch accepted (UTC): the span of the dataset's time coordinate,
#: numpy ``datetime64[ns]`` (int64 nanoseconds since 1970), in whole seconds.
EPOCH_RANGE = (datetime.datetime(1677, 9, 22), datetime.datetime(2262, 4, 11))


def _control_characters(text: str, allowed: str) -> list[str]:
    """The non-printable characters of ``text`` (other than those in ``allowed``), escaped."""
    return sorted({repr(c)[1:-1] for c in text if not c.isprintable() and c not in allowed})


class Text(FieldType):
    """A non-empty string of printable characters; ``multiline`` admits newlines and tabs
    (a summary paragraph), else it is one line (a title, a path)."""

    def __init__(self, multiline: bool = False) -> None:
        self.multiline = multiline

    def accepts(self, value: object) -> bool:
        return isinstance(value, str)

    def convert(self, value: Any, file: str, parts: FieldPath) -> str:
        if not isinstance(value, str) or not value.strip():
            raise ScenarioError(file, parts, f"expected a non-empty string; {found_text(value)}")
        bad = _control_characters(value, " \n\t" if self.multiline else " ")
        if bad:
            what = "printable text" if self.multiline else "one line of printable text"
            raise ScenarioError(file, parts, f"expected {what}; found the control character(s) "
                                f"{', '.join(bad)} in {value!r}")
        return value

    def describe(self) -> str:
        return "string"


class SceneName(Text):
    """A scene name: one plain path component of at most :data:`MAX_NAME_LENGTH` printable
    characters, no path separator, not starting with ``.`` (no ``.``, ``..`` or hidden
    file), no leading or trailing blanks."""

    def convert(self, value: Any, file: str, parts: FieldPath) -> str:
        text = super().convert(value, file, parts)
        expected = (f"expected a scene name: one plain file-name component of at most "
                    f"{MAX_NAME_LENGTH} characters (it names the dataset file)")
        if len(text) > MAX_NAME_LENGTH:
            raise ScenarioError(file, parts, f"{expected}; found {len(text)} characters "
                                f"({text[:20]!r}...)")
        problem = next((f"{c!r}" for c in NAME_FORBIDDEN if c in text), None)
        if problem is None and text.startswith("."):
            problem = "a leading '.'"
        if problem is None and text != text.strip():
            problem = "leading or trailing blanks"
        if problem is not None:
            raise ScenarioError(file, parts, f"{expected}, without {problem}; "
                                f"{found_text(text)}")
        return text

    def describe(self) -> str:
        return f"name (one file-name component, <= {MAX_NAME_LENGTH} characters)"


def _moment(value: object) -> datetime.datetime | None:
    """``value`` read as a time (a TOML datetime, or an ISO 8601 string), else None."""
    if isinstance(value, datetime.datetime):
        return value
    if isinstance(value, str):
        try:
            return datetime.datetime.fromisoformat(value.strip())
        except ValueError:
            return None
    return None


def is_naive_time(value: object) -> bool:
    """Whether ``value`` is a time written without a time zone (taken as UTC)."""
    moment = _moment(value)
    return moment is not None and moment.utcoffset() is None


class Timestamp(FieldType):
    """An ISO 8601 UTC time (string or TOML datetime) within :data:`EPOCH_RANGE`, returned as
    ``"YYYY-MM-DDTHH:MM:SSZ"``.

    A time without an offset is taken as UTC (the loaded scene warns of it,
    :func:`is_naive_time`); any other offset is an error.
    """

    def accepts(self, value: object) -> bool:
        return isinstance(value, (str, datetime.datetime))

    def convert(self, value: Any, file: str, parts: FieldPath) -> str:
        expected = "expected an ISO 8601 UTC time such as '2026-01-01T00:00:00Z'"
        moment = _moment(value)
        if moment is None:
            raise ScenarioError(file, parts, f"{expected}; {found_text(value)}")
        offset = moment.utcoffset()
        if offset is not None and offset != datetime.timedelta(0):
            raise ScenarioError(file, parts, f"{expected} (offset zero); {found_text(value)}")
        moment = moment.replace(tzinfo=None)
        low, high = EPOCH_RANGE
        if not low <= moment <= high:
            raise ScenarioError(file, parts, f"{expected} between {low.date()} and {high.date()}"
                                " (the span of the dataset's datetime64[ns] time coordinate); "
                                f"{found_text(value)}")
        return moment.isoformat() + "Z"

    def describe(self) -> str:
        return "ISO 8601 UTC time"
