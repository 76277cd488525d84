"""The cell kinds (thesis §3.2.3, docs/modelling.md#lattice-numbering): one
integer code per cell, declared once here for the lattice that labels the cells
and for the cell physics that reads the labels.

>>> KINDS[RIGID]
'rigid'
>>> kind_codes(["flexible", "broken"], 2).tolist()
[0, 2]
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInput

FLEXIBLE = 0
"""Kind code of a gas-filled cell (the default)."""
RIGID = 1
"""Kind code of a skeleton cell: inflated-design geometry, stiffness times a factor."""
BROKEN = 2
"""Kind code of a cell that holds no gas: it stays a stowed (solid) cell."""
ACTUATOR = 3
"""Kind code of a flexible cell that also carries a uniaxial actuator
(docs/modelling.md#gas-and-actuation)."""
FILM = 4
"""Kind code of a fixed-surface film cell (Mylar, Kapton: two discs welded at the rim): slack
until it reaches its Mylar-balloon shape, then held there by the stiff film
(docs/modelling.md#fixed-surface-film-cells)."""
#: Kind name → code.
KIND_CODES = {"flexible": FLEXIBLE, "rigid": RIGID, "broken": BROKEN, "actuator": ACTUATOR,
              "film": FILM}
#: The cell kinds, in code order (``KINDS[code]`` is the name).
KINDS = tuple(KIND_CODES)


def kind_codes(kinds: ArrayLike | None, n_cells: int) -> NDArray[np.int8]:
    """Kind codes as an ``(n_cells,)`` int array from codes or names (``None`` → all flexible)."""
    if kinds is None:
        return np.full(n_cells, FLEXIBLE, dtype=np.int8)
    if (isinstance(kinds, np.ndarray) and kinds.dtype.kind in "iu" and kinds.shape == (n_cells,)
            and n_cells and kinds.min() >= FLEXIBLE and kinds.max() <= FILM):
        return kinds.astype(np.int8)        # valid codes already (every CellArray step asks)
    arr = np.asarray(kinds)
    if arr.dtype.kind in "US":
        unknown = sorted(set(arr.ravel().tolist()) - set(KIND_CODES))
        if unknown:
            raise InvalidInput(f"unknown cell kind(s) {unknown}; valid kinds: {sorted(KIND_CODES)}")
        arr = np.vectorize(KIND_CODES.__getitem__, otypes=[np.int8])(arr)
    arr = np.broadcast_to(np.asarray(arr, dtype=np.int64), (n_cells,))
    bad = (arr < FLEXIBLE) | (arr > FILM)
    if bad.any():
        raise InvalidInput(f"cell kind codes must be {FLEXIBLE}..{FILM} ({KIND_CODES}); "
                           f"cells {np.flatnonzero(bad)[:5].tolist()} have {arr[bad][:5].tolist()}")
    return arr.astype(np.int8)
