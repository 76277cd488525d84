"""Cell properties from the gas state (thesis §3.3.2, docs/modelling.md#cell-properties-from-the-gas-state).

A cell's gas mass ``m`` (kg) sets, through the ideal gas law at the design's set pressure
``p`` and temperature ``T``, its gas volume ``V = m R_s T / p`` (Eq. 3-25) and hence every
beam property of its 12 elements: the inner radius ``r = (3V/4π)^(1/3)``, the outer radius
``r_o = (r³ + 3V_s/4π)^(1/3)`` of the wall volume ``V_s``, the rest length ``L0 = 2 r_o``
(Eq. 3-28), the second moments ``I = (π/64)(r_o⁴ − r⁴) + A r²`` (Eq. 3-34) and ``J = 2I``
(Eq. 3-35), the smeared moduli ``E, G = V_s/(V + V_s) E_mat, G_mat`` (Eq. 3-36/3-37), the
cell mass ``m_cell = ρ V_s + m`` (Eq. 3-24) and the wall-force diagnostic
``F = (π/2) p r²`` (Eq. 3-39).  The cell kinds (:mod:`structure.kinds`) change the
effective state: a rigid cell keeps its inflated design state with stiffened moduli, a
broken one holds no gas, a film cell cannot grow its surface past its Mylar-balloon shape
(docs/modelling.md#fixed-surface-film-cells: its pressure then follows the ideal gas).  A
cell whose inner radius passes the rupture radius ``r_max`` ruptures (:func:`check_rupture`).

All functions are vectorised over cells; everything is SI (m, kg, s, Pa, K).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NoReturn

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from ..errors import CellRuptured, InvalidInput
from ..kinds import BROKEN, FILM, FLEXIBLE, RIGID, kind_codes
from .design import DEFAULT_RIGID_FACTOR, MYLAR_BALLOON_VOLUME, CellDesign, require_positive

FloatArray = NDArray[np.float64]

_NEGATIVE_MASS_ROUNDOFF = 1e-9
"""Negative gas masses down to this fraction of the design's reference gas mass are
round-off of a drained cell and are read as 0; below it they are an error."""


@dataclass(frozen=True)
class CellProperties:
    """Per-cell properties from the gas state; every field is an array, one entry per cell.

    Attributes
    ----------
    gas_mass : effective gas mass ``m_gas``, kg (0 for broken cells, the design
        mass for rigid cells).
    volume : gas volume ``V = m R_s T / p``, m³ (Eq. 3-25).
    radius : inner radius ``r = (3V/4π)^(1/3)``, m.
    outer_radius : ``r_o = (r³ + 3 V_s/4π)^(1/3)``, m (exact thick shell).
    wall_thickness : ``t = r_o − r``, m (Eq. 3-27 in the thin-wall limit).
    rest_length : beam rest length ``L0 = 2 r_o``, m (Eq. 3-28 with the outer radius).
    area : beam cross-section area ``A``, m².
    inertia_y, inertia_z : ``(π/64)(r_o⁴ − r⁴) + A r²``, m⁴ (Eq. 3-34).
    torsion_constant : ``J = I_y + I_z``, m⁴ (Eq. 3-35).
    youngs_modulus : ``E = V_s/(V + V_s) E_mat``, Pa (Eq. 3-36), times the rigid factor for
        rigid cells.
    shear_modulus : ``G = V_s/(V + V_s) G_mat``, Pa (Eq. 3-37), likewise.
    cell_mass : ``m_cell = rho_mat V_s + m_gas``, kg (Eq. 3-24).
    element_mass : ``m_cell / 12``, kg, carried by each of the cell's 12 elements (Eq. 3-24).
    pressure : set pressure, Pa.
    temperature : gas temperature, K.
    wall_force : wall-pressure diagnostic ``F_node = 3/8 m_gas R_s T / r``, N
        (Eq. 3-39).  With ``m R_s T = p V`` it equals ``(π/2) p r²``, which is how it
        is evaluated: continuous, and 0 at ``m_gas = 0`` where ``r = 0``.  It is a
        diagnostic only: the gas acts on the structure through ``rest_length``.
    kind : kind codes (:data:`structure.kinds.FLEXIBLE`, ``RIGID``, ``BROKEN``, ``ACTUATOR``,
        ``FILM``).
    """

    gas_mass: FloatArray
    volume: FloatArray
    radius: FloatArray
    outer_radius: FloatArray
    wall_thickness: FloatArray
    rest_length: FloatArray
    area: FloatArray
    inertia_y: FloatArray
    inertia_z: FloatArray
    torsion_constant: FloatArray
    youngs_modulus: FloatArray
    shear_modulus: FloatArray
    cell_mass: FloatArray
    element_mass: FloatArray
    pressure: FloatArray
    temperature: FloatArray
    wall_force: FloatArray
    kind: NDArray[np.int8]


def cell_properties(m_gas: ArrayLike, design: CellDesign, temperature: ArrayLike | None = None,
                    kind: ArrayLike | None = None, rigid_factor: float = DEFAULT_RIGID_FACTOR,
                    rigid_gas_mass: ArrayLike | None = None) -> CellProperties:
    """Beam properties of every cell from its gas mass (thesis §3.3.2, the module docstring).

    Parameters
    ----------
    m_gas : array_like, (c,)
        Gas mass per cell, kg, ≥ 0.  Continuous and finite down to 0 (the
        stowed cell, a solid ball of the wall material).  Negatives within
        round-off (1e-9 of the design's reference gas mass) read as 0; larger
        ones raise :class:`InvalidInput`.
    design : CellDesign
    temperature : array_like, (c,), optional
        Per-cell gas temperature, K; default the design temperature.
    kind : array_like, (c,), optional
        Kind codes or names.  ``RIGID`` cells keep the geometry and mass of the
        inflated design state (gas mass ``rigid_gas_mass``, design temperature,
        whatever ``m_gas`` says) and have ``E``, ``G`` multiplied by
        ``rigid_factor``; ``BROKEN`` cells hold no gas (``m_gas`` read as 0);
        ``FLEXIBLE`` and ``ACTUATOR`` cells follow ``m_gas``; ``FILM`` cells follow it by the
        fixed-surface law (:func:`film_state`, :func:`film_modulus`).
    rigid_factor : float
        Stiffness multiplier of rigid cells (default 100).
    rigid_gas_mass : float or array_like, optional
        Gas mass of the rigid cells' inflated design state, kg; default the mass
        filling the reference radius, ``design.gas_mass_for_radius(r_ref)``.

    Returns
    -------
    CellProperties
    """
    if not isinstance(design, CellDesign):
        raise InvalidInput(f"design must be a CellDesign, got {type(design).__name__}")
    m = np.asarray(m_gas, dtype=float)
    if m.ndim != 1:
        m = np.array(m, ndmin=1)
        if m.ndim != 1:
            raise InvalidInput(f"m_gas must be a 1-D array over cells, got shape {m.shape}")
    n = m.shape[0]
    temp = np.array([design.temperature]) if temperature is None else _one_or_per_cell(temperature, n)
    if isinstance(kind, np.ndarray) and kind.dtype.kind in "iu" and kind.shape == (n,):
        codes_in = kind                   # integer codes, checked by the kernel (every CellArray step)
    else:
        codes_in = kind_codes(kind, n)
    try:
        factor = float(rigid_factor)
    except (TypeError, ValueError):
        factor = math.nan                 # refused below if a cell is rigid
    m_rigid = np.array([design.reference_gas_mass]) if rigid_gas_mass is None else \
        _one_or_per_cell(rigid_gas_mass, n)
    block = np.empty((len(_KERNEL_FIELDS), n))
    codes = np.empty(n, dtype=np.int8)
    material = design.material
    assert design.beam_area is not None       # CellDesign fills in the default area
    valid = _cell_state_kernel(m, temp, codes_in, m_rigid, factor, design.temperature,
                               -_NEGATIVE_MASS_ROUNDOFF * design.reference_gas_mass, design.gas_constant,
                               design.pressure, design.wall_volume(), design.beam_area,
                               material.youngs_modulus, material.shear_modulus, material.density,
                               design.reference_radius, design.film_stretch(), block, codes)
    if not valid:
        _refuse_cell_state(m, temp, kind, rigid_factor, m_rigid, design)
    return CellProperties(kind=codes, **dict(zip(_KERNEL_FIELDS, block, strict=False)))


def _one_or_per_cell(value: ArrayLike, n: int) -> FloatArray:
    """``value`` (float, or array_like broadcast to ``(n,)``) as a contiguous 1-D float array of
    one or ``n`` entries."""
    arr = np.asarray(value, dtype=float)
    return arr.reshape(1) if arr.ndim == 0 else np.ascontiguousarray(np.broadcast_to(arr, (n,)))


def _refuse_cell_state(m: FloatArray, temp: FloatArray, kind: ArrayLike | None, rigid_factor: float,
                       m_rigid: FloatArray, design: CellDesign) -> NoReturn:
    """Raise the :class:`InvalidInput` that names what :func:`_cell_state_kernel` refused: the
    gas masses, the temperatures, the kind codes, the rigid factor, the rigid gas masses (the
    first that is wrong, in this order)."""
    bad = np.flatnonzero(~np.isfinite(m) | (m < -_NEGATIVE_MASS_ROUNDOFF * design.reference_gas_mass))
    if bad.size:
        raise InvalidInput(f"gas mass must be finite and >= 0 kg; cells {bad[:5].tolist()} "
                           f"have {m[bad[:5]].tolist()} kg")
    if not np.all(np.isfinite(temp) & (temp > 0.0)):
        raise InvalidInput("temperature must be positive and finite for every cell")
    rigid = kind_codes(kind, m.shape[0]) == RIGID
    if rigid.any():                   # (the rigid inputs are checked only where a cell is rigid)
        require_positive("rigid_factor", rigid_factor)
    rigid_mass = np.broadcast_to(m_rigid, m.shape)[rigid]
    if not np.all(np.isfinite(rigid_mass) & (rigid_mass >= 0.0)):
        raise InvalidInput("rigid_gas_mass must be finite and >= 0 kg")
    raise AssertionError("the cell-state kernel refused valid input")  # pragma: no cover


#: The fields of :class:`CellProperties` that :func:`_cell_state_kernel` computes, in its row order.
_KERNEL_FIELDS = ("gas_mass", "temperature", "volume", "radius", "outer_radius", "wall_thickness",
                  "rest_length", "area", "inertia_y", "inertia_z", "torsion_constant", "youngs_modulus",
                  "shear_modulus", "cell_mass", "element_mass", "pressure", "wall_force")


@njit(cache=True, error_model="numpy")
def _cell_state_kernel(m_gas: FloatArray, temperature: FloatArray, kind: NDArray[np.integer],
                       rigid_mass: FloatArray, rigid_factor: float, design_temperature: float,
                       lowest: float, gas_constant: float, pressure: float, wall_volume: float,
                       beam_area: float, e_mat: float, g_mat: float, density: float,
                       film_radius: float, film_stretch: float, out: FloatArray,
                       codes: NDArray[np.int8]) -> bool:
    """The properties of the cells into the rows of ``out`` (:data:`_KERNEL_FIELDS`, SI) and their
    kind codes into ``codes``, one pass per cell; ``False`` at the first input it refuses (a gas
    mass below ``lowest`` or not finite, a temperature not positive and finite, a kind code
    outside 0..4, and on a rigid cell a rigid factor or gas mass that is not valid), which
    :func:`_refuse_cell_state` then names.  ``temperature`` and ``rigid_mass`` hold one value
    for every cell or one per cell.

    The effective state of a cell: gas mass ``m = max(m_gas, 0)`` at ``temperature`` with
    stiffness factor 1; a rigid cell takes ``rigid_mass`` at ``design_temperature`` with
    ``rigid_factor``; a broken one holds no gas.  Then ``V = m R_s T / p`` (Eq. 3-25),
    ``r = (3V/4π)^(1/3)``, ``r_o = (r³ + 3V_s/4π)^(1/3)``,
    ``L0 = 2 r_o`` (Eq. 3-28), ``I = (π/64)(r_o⁴ − r⁴) + A r²`` (Eq. 3-34), ``J = 2I``
    (Eq. 3-35), ``E, G = V_s/(V + V_s) E_mat, G_mat`` (Eq. 3-36/3-37), ``m_cell = ρ V_s + m``
    (Eq. 3-24), ``F = (π/2) p r²`` (Eq. 3-39).  A film cell takes its volume, radius and
    pressure from :func:`film_state` (``film_radius`` = ``r_ref``, ``film_stretch`` the strain
    per pascal) and adds the membrane's pressure stiffness to ``E`` (:func:`film_modulus`).
    A compiled loop, in place of some forty NumPy array operations at every step while the
    gas changes (see docs/performance.md).
    A cell in the effective state of the one before it (the cells of one inflation) takes
    its column (the same numbers: the same operations on the same inputs), without the cube
    roots."""
    four_pi = 4.0 * math.pi
    shell = 3.0 * wall_volume / four_pi
    wall_mass = density * wall_volume
    per_cell_t = temperature.shape[0] > 1
    per_cell_rigid = rigid_mass.shape[0] > 1
    last_m = last_t = last_f = math.nan
    last_code = -1
    for c in range(m_gas.shape[0]):
        code = kind[c]
        m = m_gas[c]
        t = temperature[c] if per_cell_t else temperature[0]
        if not (FLEXIBLE <= code <= FILM and m >= lowest and math.isfinite(m)
                and t > 0.0 and math.isfinite(t)):
            return False
        m = max(m, 0.0)
        f = 1.0
        if code == RIGID:
            m = rigid_mass[c] if per_cell_rigid else rigid_mass[0]
            if not (rigid_factor > 0.0 and math.isfinite(rigid_factor) and m >= 0.0 and math.isfinite(m)):
                return False
            t, f = design_temperature, rigid_factor
        elif code == BROKEN:
            m = 0.0
        codes[c] = code
        if m == last_m and t == last_t and f == last_f and (code == FILM) == (last_code == FILM):
            for k in range(out.shape[0]):
                out[k, c] = out[k, c - 1]
            continue
        last_m, last_t, last_f, last_code = m, t, f, code
        if code == FILM:
            volume, radius, p = film_state(m * gas_constant * t, pressure, film_radius, film_stretch)
        else:
            volume = m * gas_constant * t / pressure
            radius = np.cbrt(3.0 * volume / four_pi)
            p = pressure
        outer = np.cbrt(radius ** 3 + shell)
        inertia = math.pi / 64.0 * (outer ** 4 - radius ** 4) + beam_area * (radius * radius)
        fraction = wall_volume / (volume + wall_volume)
        if code == FILM:
            e_cell = film_modulus(fraction, e_mat, p, radius, 2.0 * outer, beam_area)
            g_cell = e_cell * (g_mat / e_mat)
        else:
            e_cell = fraction * e_mat * f
            g_cell = fraction * g_mat * f
        cell_mass = wall_mass + m
        out[0, c] = m
        out[1, c] = t
        out[2, c] = volume
        out[3, c] = radius
        out[4, c] = outer
        out[5, c] = outer - radius
        out[6, c] = 2.0 * outer
        out[7, c] = beam_area
        out[8, c] = inertia
        out[9, c] = inertia
        out[10, c] = 2.0 * inertia
        out[11, c] = e_cell
        out[12, c] = g_cell
        out[13, c] = cell_mass
        out[14, c] = cell_mass / 12.0
        out[15, c] = p
        out[16, c] = 0.5 * math.pi * p * (radius * radius)
    return True


@njit(cache=True, error_model="numpy")
def film_state(gas_energy: float, unfolding_pressure: float, full_radius: float,
               stretch: float) -> tuple[float, float, float]:
    """Volume (m³), equatorial radius (m) and pressure (Pa) of a fixed-surface film cell holding
    gas of ``m R_s T`` = ``gas_energy`` (J) (docs/modelling.md#fixed-surface-film-cells).

    Slack (below its fixed-surface shape) the film carries no stress and the gas sits at the
    unfolding pressure ``p_0`` (the design's set pressure): ``V = m R_s T / p_0`` and the
    Mylar-balloon radius ``r = (V / κ)^(1/3)``, ``κ`` = :data:`~structure.cells.design.MYLAR_BALLOON_VOLUME`.
    Taut (at its shape, stretched by the membrane strain ``ε = s p``, ``s`` = ``stretch``
    1/Pa): ``r = r_d (1 + s p)``, ``V = κ r³`` and the ideal gas ``p V = m R_s T``, i.e. the root
    of ``p (1 + s p)³ = m R_s T / (κ r_d³)`` (Newton from ``p = m R_s T / (κ r_d³)``, above the
    root: the left side is convex and increasing, so the iterates fall monotonically onto it).
    The two meet at ``p = p_0``, ``r = r_d (1 + s p_0)``: continuous in the gas mass.

    >>> v, r, p = film_state(0.1, 100.0, 0.05, 1e-6)   # taut: 0.1 J in a 5 cm balloon
    >>> round(p, 1), round(p * v, 12)
    (291.1, 0.1)
    """
    kappa = MYLAR_BALLOON_VOLUME
    slack_volume = gas_energy / unfolding_pressure
    taut = full_radius * (1.0 + stretch * unfolding_pressure)
    if slack_volume <= kappa * taut ** 3:
        return slack_volume, np.cbrt(slack_volume / kappa), unfolding_pressure
    q = gas_energy / (kappa * full_radius ** 3)
    p = q
    for _ in range(50):
        grow = 1.0 + stretch * p
        step = (p * grow ** 3 - q) / (grow * grow * (1.0 + 4.0 * stretch * p))
        p -= step
        if step <= 1e-15 * p:
            break
    radius = full_radius * (1.0 + stretch * p)
    return kappa * radius ** 3, radius, p


@njit(cache=True)
def film_modulus(fraction: float, e_mat: float, pressure: float, radius: float, rest_length: float,
                 beam_area: float) -> float:
    """Edge Young's modulus of a film cell, Pa: the smeared wall of Eq. 3-36, ``f E_mat``, plus
    the membrane's pressure stiffness ``k_p = 2π p r`` (an inflated membrane pressed flat by
    ``δ`` carries the pressure on its contact patch ``2π r δ``: Feng & Yang, J. Appl. Mech. 40
    (1973) 209) as the modulus of the edge beam, ``k_p L0 / A``
    (docs/modelling.md#fixed-surface-film-cells)."""
    return fraction * e_mat + 2.0 * math.pi * pressure * radius * rest_length / beam_area


def ruptured_cells(props: CellProperties, limit: float) -> NDArray[np.intp]:
    """Indices of the cells whose inner radius exceeds ``limit`` (m)."""
    limit = require_positive("rupture limit", limit)
    return np.flatnonzero(np.asarray(props.radius) > limit)


def check_rupture(props: CellProperties, limit: float, time_s: float | None = None) -> None:
    """Raise :class:`CellRuptured` if any cell's inner radius ``r`` exceeds ``limit`` = ``r_max`` (m).

    ``time_s`` (s) is carried into the exception for the report.
    """
    cells = ruptured_cells(props, limit)
    if cells.size:
        raise CellRuptured(cells, np.asarray(props.radius)[cells], limit, time_s)


