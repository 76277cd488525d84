"""Physical constants of the orbit kernel (SI), declared once as literals.

They are the values astropy gives (``astropy.constants``; checked equal, bit for bit,
in ``tests/test_lazy_imports.py``) written out here so that importing the orbit
vocabularies (body names, integrators, shadow models), as every scene does, needs neither
astropy nor ERFA (docs/performance.md#import-time-and-the-parallel-kernel):

- ``G`` = 6.67430e-11 m³ kg⁻¹ s⁻²: CODATA 2018 (Tiesinga et al. 2021, Rev. Mod. Phys. 93,
  025010), unchanged in CODATA 2022 (astropy's ``G``),
- ``SPEED_OF_LIGHT`` = 299 792 458 m/s: exact by the definition of the metre (SI 2019),
- ``AU`` = 149 597 870 700 m: exact by IAU 2012 Resolution B2.
"""

from __future__ import annotations

#: Newtonian constant of gravitation (m³ kg⁻¹ s⁻²), CODATA 2018 = 2022 (astropy's value).
G = 6.6743e-11
#: Speed of light in vacuum (m/s), exact (SI).
SPEED_OF_LIGHT = 299792458.0
#: Astronomical unit (m), exact (IAU 2012 Resolution B2).
AU = 149597870700.0
