"""``missions report RUN.nc [RUN.nc...] [-o report.html|report.md]``: the orbit–attitude
comparison report of one or more run datasets.

A headline table (one column per run; each figure says what it is relative
to), the scenario fields that differ between the runs, and — in HTML — the
figures of :mod:`missions.output.figures`, runs overlaid, one section per
kind of result the runs hold (orbit, attitude, environment, structure,
control), then each run's animated structure view (:mod:`missions.output.animation`),
and for ``missions accuracy`` tables (``.csv``) among the inputs, their
rows and the work–precision plot written beside them. The HTML file is
self-contained: figures are embedded as base64 PNG, the only script is the animation
player's, and nothing is fetched from the network. The page is the jinja2 template
``templates/report.html.j2`` rendered with autoescape on, so that every name and value is
escaped; only the tables (escaped cell by cell by :mod:`missions.output.tables`) and the
animation fragments are inserted as they are. Rows and sections for what a dataset lacks
are left out: absent effects are absent, not zero.

The attitude headline is the libration in the RSW frame (angles of the body
axes about radial, along-track and cross-track). For a beam lying along the
radius, small-amplitude gravity-gradient pitch libration has the period
T/√3 (T the orbit period; Hughes 1986, *Spacecraft Attitude Dynamics*, §9.3);
the fitted period is shown beside it — larger at finite amplitude, by the
pendulum factor 2K(sin(θ₀))/π of the equation φ̈ = −3n² sin φ, φ = 2θ.
"""

from __future__ import annotations

import argparse
import base64
import functools
import json
import tomllib
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import jinja2
import numpy as np
from markupsafe import Markup

from missions.output.dataset import SOURCE, restore_labels
from missions.output.destination import write_text
from missions.output.flight_panels import flight_summary
from missions.output.run_cost import cost_columns
from missions.output.study_tables import PathLike, Rows, is_study, study_png, study_table
from missions.output.tables import html_table, markdown_table, markdown_text

if TYPE_CHECKING:
    import xarray as xr


#: Report formats by ``-o`` suffix (no ``-o``: Markdown on standard output).
FORMATS = {".html": "html", ".htm": "html", ".md": "markdown"}


def open_dataset(path: PathLike) -> xr.Dataset:
    """A run dataset with its labels restored (time left as seconds since the epoch)."""
    import xarray as xr

    return restore_labels(xr.open_dataset(path, engine="netcdf4", decode_times=False))


def attitude_angle_deg(q: np.ndarray) -> np.ndarray:
    """Rotation angle (deg) of unit quaternions (w, x, y, z) relative to the first sample."""
    q0 = q[0]
    # angle of q0⁻¹ q: 2 acos |<q0, q>|
    dot = np.clip(np.abs(q @ q0), 0.0, 1.0)
    angle: np.ndarray = np.degrees(2.0 * np.arccos(dot))
    return angle


def libration_period(t: np.ndarray, angle: np.ndarray) -> float | None:
    """Period (s) of an oscillating angle from its crossings of the mid-range value
    (max + min)/2, linearly interpolated: twice the mean spacing of successive
    crossings. ``None`` with fewer than three crossings (less than one period)."""
    a = np.asarray(angle) - 0.5 * (np.nanmax(angle) + np.nanmin(angle))
    sign = np.sign(a)
    k = np.where(sign[:-1] * sign[1:] < 0)[0]
    if len(k) < 3:
        return None
    crossings = t[k] - a[k] * (t[k + 1] - t[k]) / (a[k + 1] - a[k])
    return float(2.0 * np.mean(np.diff(crossings)))


def orbit_period(r: np.ndarray, v: np.ndarray) -> float:
    """Orbit period (s) 2π/n with the orbit rate n = |r × v|/|r|² (exact for a circle)."""
    return float(2.0 * np.pi * (r @ r) / np.linalg.norm(np.cross(r, v)))


def radial_beam(ds: xr.Dataset) -> bool:
    """Whether the structure is a beam (one extent over three times the others)
    whose long axis lies along the radius at the first sample."""
    x = np.asarray(ds.node_position.values[0])
    extent = np.sort(np.ptp(x, axis=0))
    if extent[2] < 3.0 * extent[1]:
        return False
    axis = np.linalg.svd(x - x.mean(axis=0), full_matrices=False)[2][0]
    r = np.asarray(ds.com_position.values[0])
    return bool(abs(axis @ r) / np.linalg.norm(r) > 0.99)


def unwrapped_rsw_angles(ds: xr.Dataset) -> np.ndarray:
    """The RSW angles (rad, time × 3) unwrapped along time (``np.unwrap``: no 2π jumps)."""
    unwrapped: np.ndarray = np.unwrap(np.asarray(ds.attitude_rsw_angles.values, float), axis=0)
    return unwrapped


def attitude_motion(ds: xr.Dataset, angles_deg: np.ndarray) -> str:
    """What the RSW angles describe: ``"libration"`` for a radial beam whose unwrapped
    angles stay within ±180° (a gravity-gradient pendulum, Hughes 1986 §9.3), else
    ``"rotation relative to RSW"`` (e.g. an inertially fixed beam, turning at −n)."""
    bounded = bool(np.nanmax(np.abs(angles_deg)) < 180.0)
    if bounded and {"node_position", "com_position", "com_velocity"} <= set(ds.variables) \
            and radial_beam(ds):
        return "libration"
    return "rotation relative to RSW"


def deviation_reference(effects: str) -> str:
    """What ``com_deviation`` is relative to, from the run's ``effects`` attribute: the
    reference orbit has the same initial state and gravity model and no other force."""
    listed = [e.strip() for e in effects.split(",")]
    gravity = [e for e in listed if e.startswith("gravity=")]
    others = [e.split("=")[0] for e in listed if e and e not in gravity and e != "none"]
    text = f"reference orbit: same initial state, {gravity[0] if gravity else 'no gravity'}"
    return text + (f", without {', '.join(others)}" if others else "")


def summary(path: PathLike) -> dict[str, str]:
    """Headline figures of one dataset: name → formatted value (only for what it holds)."""
    with open_dataset(path) as ds:
        return _summary(ds, Path(path).stem)


def _summary(ds: xr.Dataset, stem: str) -> dict[str, str]:
    out = {"scene": ds.attrs.get("scene_name", stem), "complete": ds.attrs.get("complete", "?")}
    t = np.asarray(ds.time.values, float) if ds.sizes.get("time") else np.empty(0)
    if t.size:
        out["simulated time (s)"] = f"{t[-1] - t[0]:.6g}"
    if "com_deviation" in ds:
        out["COM deviation relative to"] = deviation_reference(ds.attrs.get("effects", ""))
        dev = ds.com_deviation.values
        for k, axis in enumerate(("radial", "along-track", "cross-track")):
            out[f"max |COM deviation| {axis} (m)"] = f"{np.abs(dev[:, k]).max():.4g}"
    if "attitude_rsw_angles" in ds:
        angles = np.degrees(unwrapped_rsw_angles(ds))
        motion = attitude_motion(ds, angles)
        out[f"max |RSW angle| about R / S / W ({motion}, deg)"] = " / ".join(
            f"{v:.4g}" for v in np.nanmax(np.abs(angles), axis=0))
        if motion == "libration":
            period = libration_period(t, angles[:, 2])
            out["libration period about W, fitted (s)"] = "less than one period" \
                if period is None else f"{period:.5g}"
            T = orbit_period(ds.com_position.values[0], ds.com_velocity.values[0])
            out["T/√3, radial-beam small libration (s)"] = f"{T / np.sqrt(3.0):.5g}"
    if "attitude_quaternion" in ds:
        angle = attitude_angle_deg(ds.attitude_quaternion.values)
        out["attitude change max / final (deg)"] = f"{angle.max():.4g} / {angle[-1]:.4g}"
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
    if "com_position" in ds:
        r = np.linalg.norm(ds.com_position.values, axis=1)
        out["COM distance min…max (m)"] = f"{r.min():.7g} … {r.max():.7g}"
    if "face_illumination" in ds:
        nu = ds.face_illumination.values
        out["mean illumination (1)"] = f"{nu.mean():.4g}"
        out["time in umbra (s)"] = f"{_time_where(t, nu.max(axis=1) == 0.0):.6g}"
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
    return {**out, **flight_summary(ds)}


def _time_where(t: np.ndarray, mask: np.ndarray) -> float:
    """Total time (s) over the sample intervals whose both ends satisfy ``mask``."""
    both = mask[1:] & mask[:-1]
    return float(np.sum(np.diff(t)[both]))


def _flatten(table: Mapping[str, Any], prefix: tuple[str, ...] = ()) -> Iterator[tuple[str, Any]]:
    for key, value in table.items():
        if isinstance(value, dict):
            yield from _flatten(value, (*prefix, key))
        else:
            yield ".".join((*prefix, key)), value


def scenario_diff(datasets: Sequence[xr.Dataset]) -> Rows:
    """The scenario fields (dotted keys) whose values differ between the runs, with
    each run's value as TOML-like text ("" where a run lacks the field)."""
    flat = [dict(_flatten(tomllib.loads(ds.attrs.get("scenario", "")))) for ds in datasets]
    keys = list(dict.fromkeys(k for f in flat for k in f))
    rows = []
    for key in keys:
        values = [json.dumps(f[key], default=str) if key in f else "" for f in flat]
        if len(set(values)) > 1:
            rows.append((key, values))
    return rows


def _split(paths: Sequence[PathLike]) -> tuple[list[PathLike], list[PathLike]]:
    """(run datasets, accuracy tables and study datasets) among the report's inputs."""
    tables = [p for p in paths if is_study(p)]
    return [p for p in paths if p not in tables], tables


def _table_rows(columns: Sequence[Mapping[str, str]]) -> Rows:
    rows = list(dict.fromkeys(k for col in columns for k in col))
    return [(row, [c.get(row, "") for c in columns]) for row in rows]


def _markdown_table(header: Sequence[str], rows: Rows) -> list[str]:
    """The table of plain-text cells as Markdown lines (:mod:`missions.output.tables`)."""
    return markdown_table([markdown_text(h) for h in header],
                          [[markdown_text(c) for c in [name, *cells]] for name, cells in rows]
                          ).splitlines()


def markdown(paths: Sequence[PathLike]) -> str:
    """The headline table of the datasets ``paths`` and their scenario diff, then the
    tables of any ``missions accuracy`` CSV among them (Markdown)."""
    paths, tables = _split(paths)
    lines = []
    for table in tables:
        lines += [f"Study {Path(table).name}:", ""]
        lines += [*_markdown_table(*study_table(table)), ""]
    if not paths:
        return "\n".join(lines)
    names = [Path(p).name for p in paths]
    datasets = [open_dataset(p) for p in paths]
    try:
        lines += _markdown_table(["", *names], _table_rows(
            [_summary(ds, Path(p).stem) for ds, p in zip(datasets, paths, strict=True)]))
        lines += ["", "Compute cost:", ""]
        lines += _markdown_table(["", *names], _table_rows(cost_columns(datasets, names)))
        if len(paths) > 1:
            diff = scenario_diff(datasets)
            lines += ["", "Scenario fields that differ:", ""]
            lines += _markdown_table(["field", *names], diff) if diff else ["(none)"]
    finally:
        for ds in datasets:
            ds.close()
    return "\n".join(lines) + "\n"


def _html_table(header: Sequence[str], rows: Rows) -> Markup:
    """The table as HTML, its cells escaped by :func:`missions.output.tables.html_table`
    (so safe to insert unescaped in the page)."""
    return Markup(html_table(header, [[name, *cells] for name, cells in rows]))


@functools.cache
def _template() -> jinja2.Template:
    """The page template (package data ``templates/report.html.j2``), autoescaping."""
    environment = jinja2.Environment(loader=jinja2.PackageLoader("missions.output", "templates"),
                                     autoescape=True, trim_blocks=True, lstrip_blocks=True,
                                     undefined=jinja2.StrictUndefined)
    return environment.get_template("report.html.j2")


def _figure_sections(runs: Sequence[tuple[str, xr.Dataset]]) -> list[tuple[str, list[dict[str, str]]]]:
    """Per section of :data:`missions.output.figures.SECTIONS` that draws anything, its
    figures: id, caption and the PNG as base64 text."""
    from missions.output import figures, plot_style

    sections = []
    for section, entries in figures.SECTIONS.items():
        images = []
        for k, (caption, make) in enumerate(entries):
            with plot_style.applied():
                fig = make(runs)
                data = "" if fig is None else base64.b64encode(figures.png(fig)).decode()
            if data:
                images.append({"id": f"{section.lower()}-{k}", "caption": caption, "png": data})
        if images:
            sections.append((section, images))
    return sections


def _animations(runs: Sequence[tuple[str, xr.Dataset]]) -> list[tuple[str, Markup]]:
    """Per run with node positions, its animated structure view
    (:func:`missions.output.animation.structure_animation`: a self-contained fragment this
    package generated, its frames ``data:`` URIs and matplotlib's player script)."""
    from missions.output.animation import structure_animation

    fragments = [(name, structure_animation(ds)) for name, ds in runs]
    return [(name, Markup(fragment)) for name, fragment in fragments if fragment is not None]


def _studies(paths: Sequence[PathLike]) -> list[dict[str, Any]]:
    """Per study among the inputs: its name, its table and its figure (base64 PNG or "")."""
    studies = []
    for path in paths:
        png = study_png(path)
        studies.append({"name": Path(path).name, "table": _html_table(*study_table(path)),
                        "png": "" if png is None else base64.b64encode(png).decode("ascii")})
    return studies


def html_report(paths: Sequence[PathLike], title: str = "Run report") -> str:
    """The self-contained HTML report of the datasets ``paths``: the page template
    (``templates/report.html.j2``) filled with its tables, figures and studies."""
    paths, tables = _split(paths)
    names = [Path(p).name for p in paths]
    datasets = [open_dataset(p) for p in paths]
    try:
        columns = [_summary(ds, Path(p).stem) for ds, p in zip(datasets, paths, strict=False)]
        sections: list[tuple[str, Markup | None]] = []
        if paths:
            sections += [("Headline", _html_table(["", *names], _table_rows(columns))),
                         ("Compute cost",
                          _html_table(["", *names], _table_rows(cost_columns(datasets, names))))]
        if len(paths) > 1:
            diff = scenario_diff(datasets)
            sections.append(("Scenario fields that differ",
                             _html_table(["field", *names], diff) if diff else None))
        runs = list(zip(names, datasets, strict=False))
        figure_sections = _figure_sections(runs)
        animations = _animations(runs)
    finally:
        for ds in datasets:
            ds.close()
    return _template().render(title=title, generator=SOURCE, tables=sections,
                              figures=figure_sections, animations=animations,
                              studies=_studies(tables))


def main(args: argparse.Namespace) -> int:
    """``missions report``: print the Markdown report, or write it (``-o X.md``) or
    the HTML report (``-o X.html``)."""
    missing = [p for p in args.datasets if not Path(p).is_file()]
    if missing:
        raise FileNotFoundError(f"no such dataset: {', '.join(missing)}")
    if not args.output:
        print("# Run report\n\n" + markdown(args.datasets), end="")
        return 0
    kind = FORMATS.get(Path(args.output).suffix.lower())
    if kind is None:
        raise ValueError(f"-o {args.output}: expected a file ending in "
                         f"{', '.join(FORMATS)}")
    text = html_report(args.datasets) if kind == "html" else \
        "# Run report\n\n" + markdown(args.datasets)
    write_text(args.output, text)     # atomic, never onto a device (missions.output.destination)
    print(f"wrote {args.output}")
    return 0
