"""The swept fields of a grid sweep: ``--over KEY=V1|V2|...`` parsed, checked and typed.

Each ``--over`` is one axis of the grid and one dimension of the combined dataset,
named as a valid identifier (``solver.tolerance`` → ``solver_tolerance``, the dotted
name in ``attrs["field"]``). Its values are read as ``--set`` reads them
(:func:`missions.scenario.overrides.parse_override`) and typed by the scenario schema
(:mod:`missions.scenario.tables`): a quantity becomes its SI number with a ``units``
attribute (:func:`missions.scenario.quantities.parse_quantity`), an integer a number, a
boolean a boolean; anything else (a choice, a table, values of mixed types) stays the
text as written. A field swept twice, a swept field that contains or lies inside another
swept, ``--set`` or ``--random`` field, and a value given twice are refused.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from missions.scenario import fields as schema
from missions.scenario.errors import FieldPath, ScenarioError
from missions.scenario.overrides import parse_override


@dataclass(frozen=True)
class Axis:
    """One swept field: its dotted name, the values as written and as typed."""

    field: str                  #: the dotted key as given, ``"solver.tolerance"``
    texts: tuple[str, ...]      #: the values as written, ``("1 mm", "0.1 mm")``
    values: np.ndarray          #: SI numbers, booleans, or the texts
    units: str | None           #: SI unit of numeric values (``"1"`` for a pure number)

    @property
    def name(self) -> str:
        """The dimension's name: the dotted key as an identifier."""
        return identifier(self.field)

    def coordinate(self) -> tuple[str, np.ndarray, dict[str, Any]]:
        """The dimension coordinate ``(name, values, attrs)`` of the combined dataset."""
        attrs: dict[str, Any] = {"field": self.field, "long_name": f"swept value of {self.field}"}
        if self.units is not None:
            attrs["units"] = self.units
        if self.values.dtype == object:
            attrs["comment"] = "the values as written after --over"
        return self.name, self.values, attrs


def identifier(key: str) -> str:
    """A dotted scenario key as a valid identifier: ``schedule.0.amount`` → ``schedule_0_amount``."""
    return re.sub(r"\W", "_", key)


def parse_over(text: str) -> tuple[str, list[str]]:
    """``"KEY=V1|V2"`` → ``("KEY", ["V1", "V2"])``."""
    key, sep, values = text.partition("=")
    if not sep or not key.strip() or not values:
        raise ScenarioError("--over", (), f"expected KEY=V1|V2|...; found {text!r}")
    return key.strip(), [v.strip() for v in values.split("|")]


def _overlap(a: FieldPath, b: FieldPath) -> bool:
    """Whether one field is, contains or lies inside the other."""
    return a[:len(b)] == b[:len(a)]


def check_fields(overs: Sequence[str], overrides: Sequence[str], sets_by_random: Sequence[str]) -> None:
    """Refuse a field swept twice, or swept and also set by ``--set`` or a ``--random`` field
    (the later would silently win over the earlier)."""
    swept: list[tuple[str, FieldPath]] = []
    for text in overs:
        key, _ = parse_over(text)
        parts = parse_override(f"{key}=0")[0]
        for other, other_parts in swept:
            if _overlap(parts, other_parts):
                same = "twice" if parts == other_parts else f"and so is {other}"
                raise ScenarioError("--over", key, f"is swept {same}; give each field's values "
                                    "once, as one --over KEY=V1|V2|...")
        swept.append((key, parts))
    given = [(f"--set {text}", parse_override(text)[0]) for text in overrides]
    given += [(f"--random (it sets {key})", parse_override(f"{key}=0")[0]) for key in sets_by_random]
    for key, parts in swept:
        for label, other_parts in given:
            if _overlap(parts, other_parts):
                raise ScenarioError("--over", key, f"contradicts {label}: a field is either "
                                    "swept or set, not both")
    names = [identifier(key) for key, _ in swept]
    for key, _ in swept:
        if names.count(identifier(key)) > 1:
            raise ScenarioError("--over", key, f"two swept fields share the dimension name "
                                f"{identifier(key)!r}; sweep one of them")


def _field_type(parts: FieldPath, raw: Any) -> schema.FieldType | None:
    """The schema type of the field at ``parts``, walked along the scene's merged ``raw``
    data (which picks the variant of a ``kind`` table); None if the walk fails."""
    from missions.scenario.tables import SCENARIO

    node: schema.FieldType = SCENARIO
    data = raw
    for part in parts:
        if isinstance(node, schema.Either):
            tables = [a for a in node.alternatives if isinstance(a, (schema.Table, schema.Variants))]
            if not tables:
                return None
            node = tables[0]
        if isinstance(node, schema.Table) and part in node.fields:
            node = node.fields[str(part)].type
        elif isinstance(node, schema.Variants) and isinstance(data, dict):
            fields = node.variants.get(data.get("kind", ""), {})
            if part not in fields:
                return None
            node = fields[str(part)].type
        elif isinstance(node, schema.ListOf) and isinstance(part, int):
            node = node.item
        else:
            return None
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            data = None
    return node


def _typed(kind: schema.FieldType | None, value: Any, key: str) -> tuple[Any, str | None] | None:
    """``(number or boolean, SI unit or None)`` of one value, or None to keep the text."""
    from missions.scenario.quantities import parse_quantity, si_unit_label
    from missions.scenario.tables import Amount

    if isinstance(kind, schema.Either):
        kind = next((a for a in kind.alternatives if a.accepts(value)), None)
    try:
        if isinstance(kind, schema.Quantity):
            return parse_quantity(value, kind.kind, file="--over", field=key), si_unit_label(kind.kind)
        if isinstance(kind, Amount):
            measure, amount = kind.convert(value, "--over", (key,))
            return amount, si_unit_label("mass" if measure == "mass" else "dimensionless")
        if isinstance(kind, schema.Integer):
            return int(kind.convert(value, "--over", (key,))), "1"
        if isinstance(kind, schema.Boolean) and isinstance(value, bool):
            return value, None
    except ScenarioError:     # the scene's validation names the value (plan loads each first)
        return None
    return None


def axis(text: str, raw: Any) -> Axis:
    """The :class:`Axis` of one ``--over`` of a scene whose merged data is ``raw``."""
    key, texts = parse_over(text)
    parsed = [parse_override(f"{key}={value}") for value in texts]
    kind = _field_type(parsed[0][0], raw)
    typed = [_typed(kind, value, key) for _, value in parsed]
    units = {t[1] for t in typed if t is not None}
    if all(t is not None for t in typed) and len(units) == 1:
        values = np.array([t[0] for t in typed if t is not None])
        unit = units.pop()
    else:
        values, unit = np.array(texts, dtype=object), None
    for k, value in enumerate(values):
        earlier = [j for j in range(k) if values[j] == value]
        if earlier:
            raise ScenarioError("--over", key, f"the value {texts[k]!r} is given twice (as "
                                f"{texts[earlier[0]]!r} and {texts[k]!r}); give each value once")
    return Axis(key, tuple(texts), values, unit)
