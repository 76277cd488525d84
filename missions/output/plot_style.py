"""The one plotting style of ``missions report`` and the study figures (issue 23 §2).

- :data:`RC`: matplotlib settings applied around every report figure
  (:func:`applied`): no offset notation (``axes.formatter.useoffset``: an axis reads
  ``6.771e6`` in full instead of ``+6.771e6`` and small ticks), scientific notation outside
  10⁻³…10⁴, a light grid, constrained layout;
- :func:`constant_to`: whether a series is constant to within what the run resolves, the
  dataset's stated accuracy (``solver_settings.tolerance_m`` for lengths) or
  :data:`RELATIVE_ROUND_OFF` of its magnitude; a panel of such a series says
  "constant to X" (:func:`plot_or_note`) instead of plotting round-off as a signal;
- :func:`fit_3d_labels`: a 3D panel drawn so that its z label is not clipped.

Every figure labels each axis with its quantity and unit in parentheses, SI as in
docs/variables.md (``wall time (s)``, ``focus power (W)``).
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes

#: Relative spread below which a series is round-off, not signal (about 5000 ulp of
#: a double, IEEE 754 ε = 2.2e-16).
RELATIVE_ROUND_OFF = 1e-12

#: matplotlib rcParams of every report figure (module docstring).
RC: dict[Any, Any] = {   # keys: matplotlib.typing.RcKeyType
    "axes.formatter.useoffset": False,
    "axes.formatter.limits": (-3, 4),
    "axes.formatter.use_mathtext": True,
    "axes.grid": True,
    "axes.grid.which": "both",
    "grid.alpha": 0.3,
    "legend.fontsize": "small",
    "figure.constrained_layout.use": True,
    "savefig.facecolor": "white",
}


@contextmanager
def applied() -> Iterator[None]:
    """Figures created and saved inside this block use :data:`RC`."""
    import matplotlib

    with matplotlib.rc_context(RC):
        yield


def stated_accuracy(ds: xr.Dataset, unit: str) -> float:
    """The accuracy the run states for quantities in ``unit``: its position tolerance τ =
    ``solver_settings.tolerance_m`` for ``"m"``; for ``"deg"`` the angle τ/L that moves the
    far end of the structure by τ (L the largest node distance from the centroid of
    ``node_reference_position``; docs/accuracy.md, "Effect budget"); else 0 (none stated)."""
    settings = json.loads(ds.attrs.get("solver_settings", "{}") or "{}")
    tolerance = float(settings.get("tolerance_m", 0.0) or 0.0)
    if unit == "m":
        return tolerance
    if unit == "deg" and tolerance and "node_reference_position" in ds:
        x = np.asarray(ds.node_reference_position.values, float)
        extent = float(np.linalg.norm(x - x.mean(axis=0), axis=1).max())
        return float(np.degrees(tolerance / extent)) if extent > 0 else 0.0
    return 0.0


def constant_to(values: np.ndarray, accuracy: float = 0.0) -> float | None:
    """The range (max − min) of ``values`` if it is at most ``accuracy`` or
    :data:`RELATIVE_ROUND_OFF` × the largest magnitude, i.e. the series is constant to
    what the run resolves; ``None`` when it varies by more (NaNs ignored; an all-NaN
    series is not constant)."""
    finite = np.asarray(values, float)
    finite = finite[np.isfinite(finite)]
    if finite.size == 0:
        return None
    spread = float(np.ptp(finite))
    limit = max(accuracy, RELATIVE_ROUND_OFF * float(np.max(np.abs(finite))))
    return spread if spread <= limit else None


#: One run's series of a panel: legend, time (axis unit), values, stated accuracy.
Series = tuple[str, np.ndarray, np.ndarray, float]


def plot_or_note(ax: Axes, series: Sequence[Series], unit: str) -> None:
    """Plot each series against time, except those constant to their accuracy
    (:func:`constant_to`): these are listed in a note "LEGEND: constant at V UNIT, to X
    UNIT" ("exactly" for a range of 0) (and a panel of only such series has no y ticks)."""
    notes = []
    for legend, t, values, accuracy in series:
        spread = constant_to(values, accuracy)
        if spread is None:
            ax.plot(t, values, label=legend)
        else:
            within = "exactly" if spread == 0 else f"to {spread:.1g} {unit}"
            notes.append(f"{legend}: constant at {np.nanmean(values):.6g} {unit}, {within}")
    if notes:
        ax.text(0.5, 0.5 if len(notes) == len(series) else 0.05, "\n".join(notes),
                transform=ax.transAxes, ha="center", va="center" if len(notes) == len(series)
                else "bottom", fontsize="small")
    if len(notes) == len(series):
        ax.set_yticks([])
    else:
        ax.legend()


def fit_3d_labels(ax: Any) -> None:
    """A 3D axes shrunk inside its cell (``set_box_aspect`` with zoom 0.85) with the
    label pads set, so that the z label stays inside the figure."""
    ax.set_box_aspect(None, zoom=0.85)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.labelpad = 2.0
