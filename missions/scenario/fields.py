"""Field types of the scenario file: each validates one value on its own and
converts it to plain data in SI units.

A :class:`Table` is a set of named :class:`Field` s (type, default as it would
be written in a scenario file, documentation); :class:`Variants` picks a table
by a ``kind`` key; :class:`Quantity` reads a physical quantity with its unit
(:mod:`missions.scenario.quantities`).  Wrong types, unknown keys, wrong
choices and missing required fields are one-line
:class:`~missions.scenario.errors.ScenarioError` s that name the file and the
dotted field path.  The scenario's own tables are in
:mod:`missions.scenario.tables`; the types of text (strings, scene names, times) are in
:mod:`missions.scenario.text_fields`.
"""

from __future__ import annotations

import datetime
import difflib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NoReturn

from missions.scenario.errors import FieldPath, ScenarioError, format_field
from missions.scenario.quantities import KINDS, parse_quantity, si_unit_label


def found_text(value: object) -> str:
    if isinstance(value, (datetime.datetime, datetime.date, datetime.time)):
        return f"found {value.isoformat()}"
    return f"found {value!r}"


def _python_type(value: object) -> str:
    names = {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
             list: "a list", dict: "a table"}
    return names.get(type(value), type(value).__name__)


class FieldType:
    """A field type of the scenario schema: the three methods below, one per job."""

    def accepts(self, value: object) -> bool:
        """Whether the TOML type of ``value`` fits (:class:`Either` picks by it)."""
        raise NotImplementedError

    def convert(self, value: Any, file: str, parts: FieldPath) -> Any:
        """``value`` checked and converted to plain data in SI units; else a ScenarioError."""
        raise NotImplementedError

    def describe(self) -> str:
        """The type as messages and docs name it."""
        raise NotImplementedError


class Quantity(FieldType):
    """A physical quantity of ``kind`` (see :data:`missions.scenario.quantities.KINDS`), SI float.

    ``minimum``/``maximum`` bound the SI value; ``exclusive`` makes the minimum
    strict (``positive`` quantities); ``why`` is the reason for the bounds, given with a
    refusal.
    """

    def __init__(self, kind: str, minimum: float | None = None, maximum: float | None = None,
                 exclusive: bool = False, why: str = "") -> None:
        self.kind, self.minimum, self.maximum, self.exclusive = kind, minimum, maximum, exclusive
        self.why = why

    def accepts(self, value: object) -> bool:
        return isinstance(value, (int, float, str)) and not isinstance(value, bool)

    def convert(self, value: Any, file: str, parts: FieldPath) -> float:
        si = parse_quantity(value, self.kind, file=file, field=parts)
        too_low = self.minimum is not None and (
            si <= self.minimum if self.exclusive else si < self.minimum)
        if too_low or (self.maximum is not None and si > self.maximum):
            unit = si_unit_label(self.kind)
            shown = "" if isinstance(value, (int, float)) else f" = {si:g} {unit}"
            why = f" ({self.why})" if self.why else ""
            raise ScenarioError(file, parts, f"expected {KINDS[self.kind][1]} {self._bounds()}"
                                f"{'' if unit == '1' else ' ' + unit}{why}; {found_text(value)}"
                                f"{shown}")
        return si

    def _bounds(self) -> str:
        bounds = []
        if self.minimum is not None:
            bounds.append(f"{'>' if self.exclusive else '>='} {self.minimum:g}")
        if self.maximum is not None:
            bounds.append(f"<= {self.maximum:g}")
        return " and ".join(bounds)

    def describe(self) -> str:
        text = self.kind.replace("_", " ")
        if self.kind != "dimensionless":
            text += f" [{si_unit_label(self.kind)}]"
        return f"{text}, {self._bounds()}" if self._bounds() else text


class Integer(FieldType):
    """An integer, with optional inclusive bounds."""

    def __init__(self, minimum: int | None = None, maximum: int | None = None) -> None:
        self.minimum, self.maximum = minimum, maximum

    def accepts(self, value: object) -> bool:
        return isinstance(value, int) and not isinstance(value, bool)

    def convert(self, value: Any, file: str, parts: FieldPath) -> int:
        if not isinstance(value, int) or isinstance(value, bool):
            raise ScenarioError(file, parts, f"expected {self.describe()}; {found_text(value)}")
        if (self.minimum is not None and value < self.minimum) or (
                self.maximum is not None and value > self.maximum):
            raise ScenarioError(file, parts, f"expected {self.describe()}; {found_text(value)}")
        return value

    def describe(self) -> str:
        if self.minimum is not None and self.maximum is not None:
            return f"integer {self.minimum}..{self.maximum}"
        if self.minimum is not None:
            return f"integer >= {self.minimum}"
        return "integer"


class Boolean(FieldType):
    """``true`` or ``false``."""

    def accepts(self, value: object) -> bool:
        return isinstance(value, bool)

    def convert(self, value: Any, file: str, parts: FieldPath) -> bool:
        if not isinstance(value, bool):
            raise ScenarioError(file, parts, f"expected true or false; {found_text(value)}")
        return value

    def describe(self) -> str:
        return "boolean"


class Choice(FieldType):
    """One of a fixed set of strings.

    :meth:`declared_in` reads the set from the module that implements it only
    when a value is checked (or the docs are rendered), so that a scene which
    does not use a model never imports it (e.g. the atmosphere models).
    """

    def __init__(self, *choices: str) -> None:
        self._choices = choices
        self._source: tuple[str, str, str, tuple[str, ...]] | None = None

    @classmethod
    def declared_in(cls, module: str, name: str, prefix: str = "",
                    extra: Sequence[str] = ()) -> Choice:
        """The choices ``extra + tuple(prefix + c for c in module.name)``, imported on first use."""
        choice = cls()
        choice._source = (module, name, prefix, tuple(extra))
        return choice

    @property
    def choices(self) -> tuple[str, ...]:
        if self._source is not None:
            import importlib

            module, name, prefix, extra = self._source
            declared = getattr(importlib.import_module(module), name)
            self._choices, self._source = (*extra, *(prefix + c for c in declared)), None
        return self._choices

    def accepts(self, value: object) -> bool:
        return isinstance(value, str)

    def convert(self, value: Any, file: str, parts: FieldPath) -> str:
        if not isinstance(value, str) or value not in self.choices:
            listed = ", ".join(repr(c) for c in self.choices)
            hint = difflib.get_close_matches(str(value), self.choices, n=1)
            did_you_mean = f" (did you mean {hint[0]!r}?)" if hint else ""
            raise ScenarioError(file, parts, f"expected one of {listed}; {found_text(value)}"
                                f"{did_you_mean}")
        return value

    def describe(self) -> str:
        return " or ".join(f'"{c}"' for c in self.choices)


class Vector(FieldType):
    """A list of quantities of one ``kind`` (``length`` elements if given), tuple of SI floats."""

    def __init__(self, kind: str, length: int | None = None) -> None:
        self.element = Quantity(kind)
        self.kind, self.length = kind, length

    def accepts(self, value: object) -> bool:
        return isinstance(value, list)

    def convert(self, value: Any, file: str, parts: FieldPath) -> tuple[float, ...]:
        if not isinstance(value, list) or (self.length is not None and len(value) != self.length):
            size = f"{self.length} " if self.length else ""
            raise ScenarioError(file, parts, f"expected a list of {size}"
                                f"{KINDS[self.kind][1].split(' ', 1)[1]} values; {found_text(value)}")
        return tuple(self.element.convert(item, file, (*parts, i)) for i, item in enumerate(value))

    def describe(self) -> str:
        size = f"{self.length} × " if self.length else "list of "
        return f"{size}{Quantity(self.kind).describe()}"


class IntList(FieldType):
    """A list of integers >= ``minimum`` (``length`` of them if given), tuple of ints."""

    def __init__(self, length: int | None = None, minimum: int = 0) -> None:
        self.length, self.minimum = length, minimum

    def accepts(self, value: object) -> bool:
        return isinstance(value, list)

    def convert(self, value: Any, file: str, parts: FieldPath) -> tuple[int, ...]:
        ok = isinstance(value, list) and (self.length is None or len(value) == self.length) and all(
            isinstance(v, int) and not isinstance(v, bool) and v >= self.minimum for v in value)
        if not ok:
            raise ScenarioError(file, parts, f"expected {self.describe()}; {found_text(value)}")
        return tuple(value)

    def describe(self) -> str:
        size = f"list of {self.length}" if self.length else "list of"
        return f"{size} integers >= {self.minimum}"


class ListOf(FieldType):
    """A list whose elements are validated by ``item`` (e.g. ``[[schedule]]`` tables); a list."""

    def __init__(self, item: FieldType) -> None:
        self.item = item

    def accepts(self, value: object) -> bool:
        return isinstance(value, list)

    def convert(self, value: Any, file: str, parts: FieldPath) -> list[Any]:
        if not isinstance(value, list):
            raise ScenarioError(file, parts, f"expected a list of {self.item.describe()}; "
                                f"{found_text(value)}")
        return [self.item.convert(entry, file, (*parts, i)) for i, entry in enumerate(value)]

    def describe(self) -> str:
        return f"list of {self.item.describe()}"


class Either(FieldType):
    """The first of several types whose TOML type matches the value."""

    def __init__(self, *alternatives: FieldType) -> None:
        self.alternatives = alternatives

    def accepts(self, value: object) -> bool:
        return any(a.accepts(value) for a in self.alternatives)

    def convert(self, value: Any, file: str, parts: FieldPath) -> Any:
        for alternative in self.alternatives:
            if alternative.accepts(value):
                return alternative.convert(value, file, parts)
        raise ScenarioError(file, parts, f"expected {self.describe()}; {found_text(value)}")

    def describe(self) -> str:
        return " or ".join(a.describe() for a in self.alternatives)


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


#: Marks a field without a default that must be given.
REQUIRED = _Required()


@dataclass(frozen=True)
class Field:
    """One key of a table: its type, its default (as written in a scenario file;
    :data:`REQUIRED` if it must be given, ``None`` if it is simply optional) and
    its documentation (the docs name the unit through the type)."""

    type: FieldType
    default: object = None
    doc: str = ""


def _section(parts: FieldPath) -> str:
    return f"in [{format_field(parts)}]" if parts else "at the top level"


def _unknown_key(file: str, parts: FieldPath, key: str, valid: list[str], context: str) -> NoReturn:
    hint = difflib.get_close_matches(str(key), valid, n=1)
    did_you_mean = f"did you mean {hint[0]!r}? " if hint else ""
    raise ScenarioError(file, (*parts, key), f"unknown key {key!r} {context}; {did_you_mean}"
                        f"valid keys: {', '.join(valid)}")


def _fill(fields: dict[str, Field], value: dict[str, Any], file: str,
          parts: FieldPath) -> dict[str, Any]:
    out = {}
    for name, field in fields.items():
        if name in value:
            out[name] = field.type.convert(value[name], file, (*parts, name))
        elif field.default is REQUIRED:
            raise ScenarioError(file, (*parts, name),
                                f"missing required field (expected {field.type.describe()})")
        elif field.default is None:
            out[name] = None
        else:
            out[name] = field.type.convert(field.default, file, (*parts, name))
    return out


class Table(FieldType):
    """A TOML table with a fixed set of keys; returns a dict with every key present."""

    def __init__(self, title: str, fields: dict[str, Field], doc: str = "") -> None:
        self.title, self.fields, self.doc = title, fields, doc

    def accepts(self, value: object) -> bool:
        return isinstance(value, dict)

    def convert(self, value: Any, file: str, parts: FieldPath) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise ScenarioError(file, parts, f"expected a table ({self.title}); "
                                f"found {_python_type(value)} {value!r}")
        for key in value:
            if key not in self.fields:
                _unknown_key(file, parts, key, list(self.fields), _section(parts))
        return _fill(self.fields, value, file, parts)

    def describe(self) -> str:
        return f"table ({self.title})"


class Variants(FieldType):
    """A table whose allowed keys depend on its ``kind`` key (schedule entries, patterns)."""

    def __init__(self, title: str, variants: dict[str, dict[str, Field]], doc: str = "") -> None:
        self.title, self.variants, self.doc = title, variants, doc

    def accepts(self, value: object) -> bool:
        return isinstance(value, dict)

    def convert(self, value: Any, file: str, parts: FieldPath) -> dict[str, Any]:
        kinds = ", ".join(repr(k) for k in self.variants)
        if not isinstance(value, dict):
            raise ScenarioError(file, parts, f"expected a table ({self.title}) with kind = one "
                                f"of {kinds}; found {_python_type(value)} {value!r}")
        if "kind" not in value:
            raise ScenarioError(file, (*parts, "kind"),
                                f"missing required field (expected one of {kinds})")
        kind = Choice(*self.variants).convert(value["kind"], file, (*parts, "kind"))
        fields = self.variants[kind]
        for key in value:
            if key != "kind" and key not in fields:
                _unknown_key(file, parts, key, ["kind", *fields], f"for kind = {kind!r}")
        return {"kind": kind, **_fill(fields, value, file, parts)}

    def describe(self) -> str:
        return f"table ({self.title})"
