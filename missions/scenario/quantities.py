"""Physical quantities in scenario files.

A quantity is either a string with units, parsed by :mod:`astropy.units`
(``"15 cm"``, ``"200 uN/m2"``, ``"4e10 kg"``, ``"1 au"``, ``"20 deg_C"``), or
a plain number, which is taken to be in SI units already. Every quantity is
returned as a plain ``float`` in the SI unit of its physical kind.
"""

import math

from missions.scenario.errors import ScenarioError

#: Physical kinds a scenario field can ask for: name -> (SI unit, description,
#: example written with units). The SI unit string is astropy syntax.
KINDS = {
    "length": ("m", "a length", "15 cm"),
    "area": ("m2", "an area", "9 m2"),
    "mass": ("kg", "a mass", "4e10 kg"),
    "time": ("s", "a time", "0.05 s"),
    "speed": ("m/s", "a speed", "7.6 km/s"),
    "acceleration": ("m/s2", "an acceleration", "9.80665 m/s2"),
    "force": ("N", "a force", "2 mN"),
    "impulse": ("N s", "an impulse", "1e-4 N s"),
    "pressure": ("Pa", "a pressure", "200 uN/m2"),
    "density": ("kg/m3", "a density", "1390 kg/m3"),
    "temperature": ("K", "a temperature", "293 K"),
    "temperature_difference": ("K", "a temperature difference", "10 K"),
    "specific_gas_constant": ("J/(kg K)", "a specific gas constant", "287.05 J/(kg K)"),
    "rate": ("1/s", "a rate", "1e-6 / s"),
    "thermal_expansion": ("1/K", "a thermal expansion coefficient", "2e-5 / K"),
    "angle": ("rad", "an angle", "51.6 deg"),
    "dimensionless": ("", "a dimensionless number", "0.3"),
}


def si_unit_label(kind):
    """The SI unit of ``kind`` as written in the docs (``"1"`` for dimensionless)."""
    return KINDS[kind][0] or "1"


def _unit(kind):
    import astropy.units as u

    return u.dimensionless_unscaled if kind == "dimensionless" else u.Unit(KINDS[kind][0])


def _expected(kind):
    unit, what, example = KINDS[kind]
    if kind == "dimensionless":
        return f"expected {what} (e.g. {example})"
    return f"expected {what}: a string with units such as '{example}' or a plain number in {unit}"


def parse_quantity(value, kind, *, file="<value>", field=()):
    """Convert a scenario quantity to a float in the SI unit of ``kind``.

    Parameters
    ----------
    value : str, int or float
        ``"15 cm"`` or a plain number (SI).
    kind : str
        One of :data:`KINDS` (``"length"``, ``"pressure"``, ...).
    file, field :
        Where the value came from, for the error message.

    Returns
    -------
    float
        The value in SI units (m, kg, s, Pa, K, ...).

    Raises
    ------
    ScenarioError
        For a value of the wrong type, an unknown unit, a unit of the wrong
        physical kind, or a value that is not finite.
    """
    if kind not in KINDS:
        raise KeyError(f"unknown physical kind {kind!r}; valid kinds: {', '.join(KINDS)}")
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ScenarioError(file, field, f"{_expected(kind)}; found {value!r}")
    if isinstance(value, str):
        si = _parse_string(value, kind, file, field)
    else:
        si = float(value)
    if not math.isfinite(si):
        raise ScenarioError(file, field, f"{_expected(kind)}; found {value!r}, which is not finite")
    return si


def _parse_string(text, kind, file, field):
    import astropy.units as u

    try:
        quantity = u.Quantity(text.strip())
    except (TypeError, ValueError) as error:
        raise ScenarioError(
            file, field, f"{_expected(kind)}; found {text!r}, which is not a number with "
            f"units ({error})") from None
    if not quantity.isscalar:
        raise ScenarioError(file, field, f"{_expected(kind)}; found {text!r}, not a single value")
    if kind != "dimensionless" and quantity.unit == u.dimensionless_unscaled:
        raise ScenarioError(
            file, field, f"{_expected(kind)}; found {text!r} without a unit (write "
            f"'{text.strip()} {KINDS[kind][0]}' or the plain number {text.strip()})")
    equivalencies = u.temperature() if kind == "temperature" else []
    try:
        return float(quantity.to_value(_unit(kind), equivalencies=equivalencies))
    except u.UnitConversionError:
        found = quantity.unit.physical_type
        raise ScenarioError(
            file, field, f"{_expected(kind)}; found {text!r} (physical type: {found})") from None


def parse_vector(value, kind, length=None, *, file="<value>", field=()):
    """Convert a list of quantities to a tuple of SI floats.

    Each element is parsed with :func:`parse_quantity`; a ``length`` (e.g. 3
    for a position) is enforced when given. Errors name the element
    (``orbit.position[1]``).
    """
    if not isinstance(value, (list, tuple)):
        size = f"{length} " if length else ""
        raise ScenarioError(
            file, field, f"expected a list of {size}quantities ({KINDS[kind][1]} each); "
            f"found {value!r}")
    if length is not None and len(value) != length:
        raise ScenarioError(
            file, field, f"expected a list of {length} quantities; found {len(value)}: {value!r}")
    parts = tuple(field) if isinstance(field, (tuple, list)) else (field,)
    return tuple(parse_quantity(item, kind, file=file, field=parts + (index,))
                 for index, item in enumerate(value))
