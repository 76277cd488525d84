"""``missions report RUN.nc...``: the orbit–attitude comparison report.

For each dataset, one column of figures read from the variables it holds —
run status and cost, structure (size, energies, gas), orbit (COM deviation in
RSW), attitude (rotation from the initial orientation), environment (shadow,
SRP, drag) and control (error before and after) — as a Markdown table, so that
runs of one scene under different settings, or different scenes, sit side by
side.  Rows for variables a dataset lacks are left blank: absent effects are
absent, not zero.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def _attitude_angle_deg(q: np.ndarray) -> np.ndarray:
    """Rotation angle (deg) of unit quaternions (w, x, y, z) relative to the first sample."""
    q0 = q[0]
    # angle of q0⁻¹ q: 2 acos |<q0, q>|
    dot = np.clip(np.abs(q @ q0), 0.0, 1.0)
    return np.degrees(2.0 * np.arccos(dot))


def summary(path) -> dict:
    """Figures of one dataset: name → formatted value (only for what the dataset holds)."""
    import xarray as xr

    with xr.open_dataset(path, decode_times=False) as ds:
        out = {"scene": ds.attrs.get("scene_name", Path(path).stem),
               "complete": ds.attrs.get("complete", "?")}
        settings = json.loads(ds.attrs.get("solver_settings", "{}") or "{}")
        stats = settings.get("statistics", {})
        if "time" in ds.sizes:
            t = ds.time.values
            out["simulated time (s)"] = f"{t[-1] - t[0]:.6g}"
        if "wall_time" in ds:
            out["wall time (s)"] = f"{float(ds.wall_time.values[-1]):.3g}"
        for key in ("steps", "newton_iterations", "factorizations"):
            if key in stats:
                out[key.replace("_", " ")] = str(stats[key])
        if "node_position" in ds:
            x = ds.node_position.values
            out["final size x, y, z (m)"] = ", ".join(f"{v:.4g}" for v in np.ptp(x[-1], axis=0))
            disp = np.linalg.norm(x[-1] - ds.node_reference_position.values, axis=1)
            out["max node displacement (m)"] = f"{disp.max():.4g}"
        for name, label in (("kinetic_energy", "final kinetic energy (J)"),
                            ("strain_energy", "final strain energy (J)"),
                            ("dissipated_energy", "dissipated energy (J)")):
            if name in ds:
                out[label] = f"{float(ds[name].values[-1]):.4g}"
        if "cell_gas_mass" in ds:
            out["total gas, final (kg)"] = f"{float(ds.cell_gas_mass.values[-1].sum()):.4g}"
        if "com_deviation" in ds:
            dev = ds.com_deviation.values
            for k, axis in enumerate(("radial", "along-track", "cross-track")):
                out[f"max |COM deviation| {axis} (m)"] = f"{np.abs(dev[:, k]).max():.4g}"
        if "com_position" in ds:
            r = np.linalg.norm(ds.com_position.values, axis=1)
            out["COM distance min…max (m)"] = f"{r.min():.7g} … {r.max():.7g}"
        if "attitude_quaternion" in ds:
            angle = _attitude_angle_deg(ds.attitude_quaternion.values)
            out["attitude change max / final (deg)"] = f"{angle.max():.4g} / {angle[-1]:.4g}"
        if "face_illumination" in ds:
            nu = ds.face_illumination.values
            out["mean illumination (1)"] = f"{nu.mean():.4g}"
            out["time in umbra (s)"] = f"{_time_where(ds.time.values, nu.max(axis=1) == 0.0):.6g}"
        for name, label in (("srp_force", "mean |SRP force| (N)"),
                            ("drag_force", "mean |drag force| (N)")):
            if name in ds:
                out[label] = f"{np.linalg.norm(ds[name].values, axis=1).mean():.4g}"
        if "air_density" in ds:
            out["air density min…max (kg m-3)"] = (f"{float(ds.air_density.min()):.4g} … "
                                                   f"{float(ds.air_density.max()):.4g}")
        if "control_error" in ds:
            e = ds.control_error.values
            out["control error RMS first / last (m)"] = (
                f"{np.sqrt(np.nanmean(e[0] ** 2)):.4g} / {np.sqrt(np.nanmean(e[-1] ** 2)):.4g}")
    return out


def _time_where(t: np.ndarray, mask: np.ndarray) -> float:
    """Total time (s) over the sample intervals whose both ends satisfy ``mask``."""
    both = mask[1:] & mask[:-1]
    return float(np.sum(np.diff(t)[both]))


def markdown(paths) -> str:
    """The comparison table of the datasets ``paths`` (Markdown)."""
    columns = [summary(p) for p in paths]
    rows = []
    for col in columns:
        rows += [k for k in col if k not in rows]
    header = "| | " + " | ".join(Path(p).name for p in paths) + " |"
    lines = [header, "|---" * (len(paths) + 1) + "|"]
    for row in rows:
        lines.append(f"| {row} | " + " | ".join(c.get(row, "") for c in columns) + " |")
    return "\n".join(lines) + "\n"


def main(args) -> int:
    """``missions report``: print (or write with ``-o``) the comparison table."""
    missing = [p for p in args.datasets if not Path(p).is_file()]
    if missing:
        raise FileNotFoundError(f"no such dataset: {', '.join(missing)}")
    text = "# Run report\n\n" + markdown(args.datasets)
    if args.output:
        Path(args.output).write_text(text)
        print(f"wrote {args.output}")
    else:
        print(text, end="")
    return 0
