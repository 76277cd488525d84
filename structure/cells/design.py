"""Cell material and cell design: what a cell is made of and the gas state it is set to.

Each cell is a hyperelastic sphere modelled as a cube of 12 beam elements (thesis §3.3.2,
docs/modelling.md#cell-properties-from-the-gas-state).  Its design fixes the wall (material,
thickness at the reference radius, hence the constant wall volume ``V_s = 4π r_ref² t_ref``,
Eq. 3-26) and the set gas state (pressure, temperature, gas constant), through which the
ideal gas law ``m = p V / (R_s T)`` (Eq. 3-1) turns a gas mass into a volume; the beam
properties that follow from it are :mod:`structure.cells.properties`.  The Mylar balloon
(two flat discs sewn along their rims, Eq. 3-2/3-3) relates a cut disc to its inflated
radius.  Everything is SI (m, kg, s, Pa, K).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ellipe, ellipk

from ..errors import InvalidInput

AIR_GAS_CONSTANT = 287.05
"""Specific gas constant of dry air, J/(kg K)."""

DEFAULT_RIGID_FACTOR = 100.0
"""Stiffness multiplier of rigid cells (dimensionless)."""

MYLAR_BALLOON_VOLUME = 2.0 * math.pi / 3.0 * float(ellipk(0.5)) / math.sqrt(2.0)
"""Volume of a Mylar balloon of equatorial radius ``r`` over ``r³``:
``V = (2π/3) (K(1/√2)/√2) r³ ≈ 2.7458 r³`` (Paulsen 1994; Mladenov & Oprea 2003; ``K`` of
modulus ``1/√2``), the fixed-surface shape of a film cell (:mod:`structure.cells.properties`)."""


def require_positive(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise InvalidInput unless it is finite and > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInput(f"{name} must be a positive number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise InvalidInput(f"{name} must be positive and finite, got {value!r}")
    return v


def gas_mass_for_volume(pressure: float, volume: ArrayLike, gas_constant: float,
                        temperature: float) -> NDArray[np.float64]:
    """Ideal-gas mass ``m = p V / (R_s T)``, kg, filling ``volume`` (m³) at ``pressure``
    (Pa) and ``temperature`` (K) with specific gas constant ``gas_constant``
    (J/(kg K)) (thesis Eq. 3-1).

    >>> round(float(gas_mass_for_volume(100.0, 5e-4, 287.05, 293.0)) * 1e7, 3)
    5.945
    """
    mass: NDArray[np.float64] = pressure * np.asarray(volume, dtype=float) / (gas_constant * temperature)
    return mass


@dataclass(frozen=True)
class CellMaterial:
    """Isotropic wall material of the cells.

    Attributes
    ----------
    youngs_modulus : float
        ``E_mat``, Pa.
    shear_modulus : float
        ``G_mat``, Pa.
    density : float
        ``rho_mat``, kg/m³.
    thermal_expansion : float
        Coefficient of thermal expansion ``C_TE``, 1/K (Eq. 3-42); default 0.
    """

    youngs_modulus: float
    shear_modulus: float
    density: float
    thermal_expansion: float = 0.0

    def __post_init__(self) -> None:
        for name in ("youngs_modulus", "shear_modulus", "density"):
            object.__setattr__(self, name, require_positive(name, getattr(self, name)))
        cte = float(self.thermal_expansion)
        if not math.isfinite(cte):
            raise InvalidInput(f"thermal_expansion must be finite, got {self.thermal_expansion!r}")
        object.__setattr__(self, "thermal_expansion", cte)

    @classmethod
    def from_poisson(cls, youngs_modulus: float, poisson_ratio: float, density: float,
                     thermal_expansion: float = 0.0) -> CellMaterial:
        """Material from ``E`` (Pa), Poisson ratio ``nu`` (−1 < nu ≤ 0.5) and density (kg/m³).

        ``G = E / (2 (1 + nu))``.
        """
        nu = float(poisson_ratio)
        if not (-1.0 < nu <= 0.5):
            raise InvalidInput(f"poisson_ratio must lie in (-1, 0.5], got {poisson_ratio!r}")
        e = require_positive("youngs_modulus", youngs_modulus)
        return cls(e, e / (2.0 * (1.0 + nu)), density, thermal_expansion)


@dataclass(frozen=True)
class CellDesign:
    """Design of one cell type (thesis §3.3.2, docs/modelling.md#cell-properties-from-the-gas-state).

    Attributes
    ----------
    material : CellMaterial
    wall_thickness : float
        ``t_ref``, m: wall thickness at the reference inner radius.
    reference_radius : float
        ``r_ref``, m: the inflated design inner radius.
    pressure : float
        Set (differential) pressure ``p``, Pa, held about constant by the
        hyperelastic wall while the volume grows.
    temperature : float
        Gas temperature ``T``, K.
    gas_constant : float
        Specific gas constant ``R_s``, J/(kg K); 287.05 for air.
    beam_area : float or None
        Beam cross-section area ``A``, m², constant (thesis §3.3.2); ``None``
        gives ``(π/2)·r_ref·t_ref``, a quarter of the wall's mid-plane cut.
    rupture_radius : float
        ``r_max``, m: inner radius above which the cell ruptures (default 0.25 m).
    """

    material: CellMaterial
    wall_thickness: float
    reference_radius: float
    pressure: float
    temperature: float
    gas_constant: float = AIR_GAS_CONSTANT
    beam_area: float | None = None
    rupture_radius: float = 0.25

    def __post_init__(self) -> None:
        if not isinstance(self.material, CellMaterial):
            raise InvalidInput(f"material must be a CellMaterial, got {type(self.material).__name__}")
        for name in ("wall_thickness", "reference_radius", "pressure", "temperature",
                     "gas_constant", "rupture_radius"):
            object.__setattr__(self, name, require_positive(name, getattr(self, name)))
        if self.beam_area is None:
            area = 0.5 * math.pi * self.reference_radius * self.wall_thickness
        else:
            area = require_positive("beam_area", self.beam_area)
        object.__setattr__(self, "beam_area", area)

    def wall_volume(self) -> float:
        """Wall (structural) volume ``V_s = 4π r_ref² t_ref``, m³, constant (Eq. 3-26)."""
        return 4.0 * math.pi * self.reference_radius ** 2 * self.wall_thickness

    def gas_mass_for_volume(self, volume: ArrayLike) -> NDArray[np.float64]:
        """Gas mass ``m = p V / (R_s T)``, kg, filling ``volume`` (m³) at the set state (Eq. 3-1)."""
        return gas_mass_for_volume(self.pressure, volume, self.gas_constant, self.temperature)

    def gas_mass_for_radius(self, radius: ArrayLike) -> NDArray[np.float64]:
        """Gas mass, kg, giving the inner radius ``radius`` (m): ``p (4/3 π r³)/(R_s T)``
        (Eq. 3-1, 3-25)."""
        r = np.asarray(radius, dtype=float)
        return self.gas_mass_for_volume(4.0 / 3.0 * math.pi * r ** 3)

    @cached_property
    def reference_gas_mass(self) -> float:
        """Gas mass filling the reference radius, kg (:meth:`gas_mass_for_radius` of ``r_ref``)."""
        return float(self.gas_mass_for_radius(self.reference_radius))

    def film_full_volume(self) -> float:
        """Gas volume of a film cell at its fixed-surface shape, m³: the unstretched Mylar
        balloon of equatorial radius ``r_ref``, ``V_d = 2.7458 r_ref³``
        (:data:`MYLAR_BALLOON_VOLUME`; docs/modelling.md#fixed-surface-film-cells)."""
        return MYLAR_BALLOON_VOLUME * self.reference_radius ** 3

    def film_stretch(self) -> float:
        """Radial strain of a taut film cell per pascal, 1/Pa: the equibiaxial membrane strain
        of a thin sphere, ``ε = (1 − ν) p r_ref / (2 E t_ref)`` (Timoshenko & Woinowsky-Krieger,
        *Theory of Plates and Shells*, §14.1), with ``ν = E/(2G) − 1`` of the wall material."""
        nu = self.material.youngs_modulus / (2.0 * self.material.shear_modulus) - 1.0
        return (1.0 - nu) * self.reference_radius / (2.0 * self.material.youngs_modulus * self.wall_thickness)

    def stowed_edge_length(self) -> float:
        """Edge length of an empty cell (a solid ball of the wall volume), m:
        ``2 (3 V_s / 4π)^(1/3)``."""
        edge: float = 2.0 * (3.0 * self.wall_volume() / (4.0 * math.pi)) ** (1.0 / 3.0)
        return edge


def mylar_balloon(a: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Inflated radius and thickness of a Mylar balloon made of two flat discs of radius ``a`` (m).

    Two inextensible discs sewn along their rims inflate to the surface of
    revolution that maximises the volume for the given meridian length ``a``
    (Paulsen 1994; Mladenov & Oprea, "The Mylar balloon revisited", Amer. Math.
    Monthly 110 (2003) 761-784).  With ``K``, ``E`` the complete elliptic integrals
    of modulus ``k = 1/√2`` (parameter ``m = k² = 1/2``, scipy's convention):

    ``r = √2 a / K``  (r/a ≈ 0.76276),
    ``τ = 2√2 r (E − K/2)``  (τ/r ≈ 1.19814, τ the thickness on the axis).

    These are the thesis's Eq. 3-2/3-3 relations (its printed 1.3110 is a/r, and
    its worked 14.5 cm numbers do not follow from them;
    docs/modelling.md#cell-properties-from-the-gas-state).

    Returns
    -------
    (r, tau) : equatorial radius and axial thickness, m (arrays if ``a`` is).
    """
    disc = np.asarray(a, dtype=float)
    if np.any(~np.isfinite(disc) | (disc <= 0.0)):
        raise InvalidInput(f"disc radius must be positive and finite, got {disc!r}")
    k_int = ellipk(0.5)
    e_int = ellipe(0.5)
    r = math.sqrt(2.0) * disc / k_int
    tau = 2.0 * math.sqrt(2.0) * r * (e_int - 0.5 * k_int)
    return r, tau
