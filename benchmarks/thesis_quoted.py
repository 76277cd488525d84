"""Figures that other pages and scene comments quote, generated with the thesis table
(``docs/thesis.md``, second table) so that they cannot go stale: the physical Apophis flyby
(scenarios/apophis_flyby_physical.toml), the radial beam's libration period
(docs/outputs.md), the Sun's image and the facet sizes (docs/control.md), the stiffness of
the thesis rung's springs (docs/accuracy.md, missions/studies/thesis_beam.py) and the error
of the two-body Sun seen from Apophis (the ``sun`` solver setting of the Apophis datasets).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from benchmarks.thesis_runs import Runs, libration, shadow_times, sun_image_rms, top_faces
from missions.scenario.loading import load_scene
from missions.simulate import orbit_scene
from missions.simulate.build import build_structure
from missions.studies.thesis_beam import SPRING_STIFFNESS
from orbit.sun import AU, KeplerSun
from structure.control.optics import SOLAR_ANGULAR_RADIUS, ideal_facet_normals
from structure.control.shape_control import dish_centre


@dataclass(frozen=True)
class Quoted:
    """A figure quoted on ``page``: ``key``, ``quantity``, ``unit``, ``scene``, ``how`` (what is
    read) and ``measure`` (runs → value); ``expensive`` as the thesis rows."""

    key: str
    page: str
    quantity: str
    unit: str
    scene: str
    how: str
    measure: Callable[[Runs], float]
    expensive: bool = False


_PHYS = "apophis_flyby_physical"
_TOML = "scenarios/apophis_flyby_physical.toml"


def flyby(runs: Runs) -> dict[str, float]:
    """The physical flyby's figures (module docstring); lengths m, times s, angles deg."""
    ds = runs(_PHYS)
    scene = load_scene(_PHYS)
    gm = orbit_scene.primary_body(scene.orbit).gm
    t = np.asarray(ds.elapsed_time.values, float)
    r, v = np.asarray(ds.com_position.values), np.asarray(ds.com_velocity.values)
    dist = np.linalg.norm(r, axis=1)
    mass = float(ds.node_mass.values.sum())
    srp = float(np.linalg.norm(ds.srp_force.values[0]))
    sun = orbit_scene.sun_model(scene).position(t[-1])
    q = np.asarray(ds.attitude_quaternion.values)
    turned = np.degrees(2.0 * np.arccos(np.clip(np.abs(q @ q[0]), 0.0, 1.0)))
    closest = int(np.argmin(dist))
    energy = 0.5 * float(v[-1] @ v[-1]) - gm / dist[-1]
    return {"srp_force": srp, "srp_over_gravity": srp / mass / (gm / dist[0] ** 2),
            **shadow_times(ds), "turned_1000": float(np.interp(1000.0, t, turned)),
            "turned_2000": float(np.interp(2000.0, t, turned)), "closest": float(dist[closest]),
            "closest_time": float(t[closest]), "final": float(dist[-1]),
            "anti_sun": float(-r[-1] @ sun / np.linalg.norm(sun)), "energy": energy,
            "speed_over_escape": float(np.linalg.norm(v[-1]) / np.sqrt(2.0 * gm / dist[-1]))}


def paraboloid_sun_image(runs: Runs) -> float:
    """RMS Sun image [m] at f = 2 m of the perfect concentrator on paraboloid_fd066's lattice:
    its flat top-face centres lifted onto z = r²/4f, with the normals that send each centre's
    ray through the focus (structure.control.optics.ideal_facet_normals)."""
    structure = build_structure(load_scene("paraboloid_fd066"))
    lattice = structure.lattice
    faces = lattice.face_nodes[lattice.face_surface == 5]            # SURFACES[5] is "+z"
    centres = lattice.frame.node_xyz[faces].mean(axis=1)
    centres -= dish_centre(centres)
    centres[:, 2] = (centres[:, 0] ** 2 + centres[:, 1] ** 2) / (4.0 * 2.0)
    normals = ideal_facet_normals(centres, (0.0, 0.0, 2.0))
    return sun_image_rms(centres, normals, 2.0, SOLAR_ANGULAR_RADIUS)


def optical_dish(runs: Runs) -> dict[str, float]:
    """The Sun image RMS at f = 2 m [m] and the facet sides [m] of paraboloid_fd066_optical's
    final shape."""
    centres, normals, sides = top_faces(runs("paraboloid_fd066_optical"))
    return {"image": sun_image_rms(centres, normals, 2.0, SOLAR_ANGULAR_RADIUS),
            "side_min": float(sides.min()), "side_max": float(sides.max())}


def lattice_axial_stiffness(material: bool) -> float:
    """leo_beam_x's axial stiffness per station gap [N/m]: its four x edges in parallel,
    4 E A/L0 with the inflated cell's modulus E (Eq. 3-36) or, with ``material``, the film's."""
    scene = load_scene("leo_beam_x")
    sections = build_structure(scene).model.sections(0.0)
    modulus = scene.structure.material.youngs_modulus if material else float(np.median(sections.E))
    return float(4.0 * modulus * np.median(sections.A / sections.L0))


def sun_distances() -> dict[str, float]:
    """The Sun seen from Apophis on the scenes' epoch: the two-body distance of
    :class:`orbit.sun.KeplerSun` [au] and that of an N-body integration [au] (REBOUND IAS15,
    Rein & Spiegel 2015: the Sun, the planets and the Moon from DE421 as massive bodies,
    Apophis a test particle from the same JPL#218 elements), the angle between their
    directions [mrad] and the SRP error of the two-body distance [%]."""
    import tomllib

    import rebound
    from astropy.time import Time
    from skyfield.api import load
    from skyfield.iokit import Loader
    from skyfield_data import get_skyfield_data_path

    from orbit.sun import APOPHIS_ELEMENTS

    scene = load_scene(_PHYS)
    kepler = KeplerSun(scene.epoch)
    eph = Loader(get_skyfield_data_path(), verbose=False)("de421.bsp")
    jd_elements = float(tomllib.loads(APOPHIS_ELEMENTS.read_text())["epoch_tdb_jd"])
    span = Time(scene.epoch.replace("Z", ""), scale="utc").tt.jd - jd_elements   # days (TT ≈ TDB)
    start = load.timescale(builtin=True).tdb_jd(jd_elements)
    # GM (km³/s²) of the DE421 bodies (Folkner et al. 2008, Table 8)
    bodies = {"sun": 132712440040.944, "mercury barycenter": 22032.09, "venus barycenter": 324858.592,
              "earth": 398600.436, "moon": 4902.800, "mars barycenter": 42828.375,
              "jupiter barycenter": 126712764.8, "saturn barycenter": 37940585.2,
              "uranus barycenter": 5794548.6, "neptune barycenter": 6836535.0}
    per_au3_d2 = 86400.0 ** 2 / (AU / 1e3) ** 3
    sim = rebound.Simulation()
    sim.G = 1.0

    def add(mass: float, x: np.ndarray, v: np.ndarray) -> None:
        sim.add(m=mass, x=x[0], y=x[1], z=x[2], vx=v[0], vy=v[1], vz=v[2])
    for name, gm in bodies.items():
        state = eph[name].at(start)
        add(gm * per_au3_d2, state.position.au, state.velocity.au_per_d)
    # Apophis at the elements' epoch: KeplerSun's orbit, its velocity by a central difference
    # over ±10 min (truncation (ωh)²/6 ≈ 3e-9 of v, round-off ≈ 4e-9)
    t_el = -span * 86400.0
    helio = kepler.heliocentric_position(np.array([t_el - 600.0, t_el, t_el + 600.0])) / AU
    sun = eph["sun"].at(start)
    add(0.0, sun.position.au + helio[1], sun.velocity.au_per_d + (helio[2] - helio[0]) * 72.0)
    sim.N_active = len(bodies)
    sim.integrator = "ias15"
    sim.integrate(span)
    nbody = np.asarray(sim.particles[-1].xyz) - np.asarray(sim.particles[0].xyz)
    two_body = kepler.heliocentric_position(0.0) / AU
    cos = nbody @ two_body / np.linalg.norm(nbody) / np.linalg.norm(two_body)
    d2, dn = float(np.linalg.norm(two_body)), float(np.linalg.norm(nbody))
    return {"two_body": d2, "nbody": dn, "angle": float(np.arccos(min(cos, 1.0)) * 1e3),
            "srp_error": ((dn / d2) ** 2 - 1.0) * 100.0}


#: The figures of each measure, computed once per set of runs.
_FIGURES: dict[tuple[Callable[[Runs], dict[str, float]], int], dict[str, Any]] = {}


def _pick(measure: Callable[[Runs], dict[str, float]], key: str) -> Callable[[Runs], float]:
    """A measure of one of ``measure``'s figures, ``measure`` run once per :class:`Runs`."""
    def value(runs: Runs) -> float:
        if (measure, id(runs)) not in _FIGURES:
            _FIGURES[measure, id(runs)] = measure(runs)
        return float(_FIGURES[measure, id(runs)][key])
    return value


def _sun(runs: Runs) -> dict[str, float]:
    return sun_distances()


def _libration(runs: Runs) -> dict[str, float]:
    return libration(runs("leo_beam_x"))


def _flyby(key: str, quantity: str, unit: str, how: str) -> Quoted:
    return Quoted(f"Q-{key}", _TOML, quantity, unit, _PHYS, f"`missions run {_PHYS}`: {how}",
                  _pick(flyby, key), expensive=True)


QUOTED: tuple[Quoted, ...] = (
    _flyby("srp_force", "SRP force on the dish at the start", "N", "|`srp_force[0]`|"),
    _flyby("srp_over_gravity", "SRP acceleration ÷ the asteroid's gravity at the start", "",
           "|`srp_force[0]`| / Σ`node_mass` ÷ GM/r²"),
    _flyby("first_shaded", "first face shaded", "s", "`face_illumination`, 10 s samples"),
    _flyby("umbra_from", "in the umbra from", "s", "`face_illumination`"),
    _flyby("umbra_to", "in the umbra until", "s", "`face_illumination`"),
    _flyby("lit_again", "fully lit again from", "s", "`face_illumination`"),
    _flyby("turned_1000", "attitude change by 1000 s", "deg", "`attitude_quaternion`"),
    _flyby("turned_2000", "attitude change by 2000 s", "deg", "`attitude_quaternion`"),
    _flyby("closest", "closest approach to the centre", "m", "min |`com_position`|"),
    _flyby("closest_time", "time of closest approach", "s", "`com_position`"),
    _flyby("final", "distance from the centre at 4000 s", "m", "|`com_position[-1]`|"),
    _flyby("anti_sun", "offset along the anti-Sun line at 4000 s", "m", "`com_position[-1]` · (−ŝ)"),
    _flyby("energy", "two-body energy v²/2 − GM/r at 4000 s (SRP left out)", "J/kg",
           "`com_position`, `com_velocity`"),
    _flyby("speed_over_escape", "speed ÷ escape speed at 4000 s", "", "`com_velocity`"),
    Quoted("Q-libration", "docs/outputs.md", "leo_beam_x pitch libration period, fitted", "s",
           "leo_beam_x", "`missions run leo_beam_x`: mid-range crossings of `attitude_rsw_angles` W",
           _pick(_libration, "fitted")),
    Quoted("Q-small", "docs/outputs.md", "T/√3, the small-amplitude period", "s", "leo_beam_x",
           "T = 2π/n from the first COM state", _pick(_libration, "small")),
    Quoted("Q-pendulum", "docs/outputs.md", "the pendulum's period for the start, sin²θ_max = 1/3", "s",
           "leo_beam_x", "(T/√3)(2/π)K(1/3)", _pick(_libration, "pendulum")),
    Quoted("Q-pendulum-measured", "docs/outputs.md", "the pendulum's period at the measured amplitude",
           "s", "leo_beam_x", "(T/√3)(2/π)K(sin²θ_max)", _pick(_libration, "pendulum_measured")),
    Quoted("Q-sunimage", "docs/control.md", "Sun image RMS at f = 2 m, perfect concentrator (9×9, 0.33 m)",
           "m", "paraboloid_fd066", "faces on z = r²/4f, ideal normals, rays over the solar disc",
           paraboloid_sun_image),
    Quoted("Q-sunimage-axis", "docs/control.md", "the same for a face on the axis, f tan α⊙/√2", "m", "—",
           "`solar_image_radius(2)/√2`", lambda runs: float(2.0 * np.tan(SOLAR_ANGULAR_RADIUS) / np.sqrt(2))),
    Quoted("Q-sunimage-optical", "docs/control.md", "Sun image RMS at f = 2 m, optical-law dish", "m",
           "paraboloid_fd066_optical", "`missions run paraboloid_fd066_optical`: final +z faces",
           _pick(optical_dish, "image"), expensive=True),
    Quoted("Q-facet-min", "docs/control.md", "smallest facet side, optical-law dish", "m",
           "paraboloid_fd066_optical", "mean side of each final +z face", _pick(optical_dish, "side_min"),
           expensive=True),
    Quoted("Q-facet-max", "docs/control.md", "largest facet side, optical-law dish", "m",
           "paraboloid_fd066_optical", "mean side of each final +z face", _pick(optical_dish, "side_max"),
           expensive=True),
    Quoted("Q-axial", "docs/accuracy.md", "leo_beam_x axial stiffness per station gap, 4 E A/L0", "N/m",
           "leo_beam_x", "`build_structure`: sections at t = 0 (E of the inflated cell, Eq. 3-36)",
           lambda runs: lattice_axial_stiffness(False)),
    Quoted("Q-axial-film", "docs/accuracy.md", "the same with the film's modulus (not used)", "N/m",
           "leo_beam_x", "4 E_mat A/L0", lambda runs: lattice_axial_stiffness(True)),
    Quoted("Q-spring", "docs/accuracy.md", "the thesis rung's spring", "N/m", "—",
           "`missions.studies.thesis_beam.SPRING_STIFFNESS`", lambda runs: SPRING_STIFFNESS),
    Quoted("Q-sun-kepler", "Apophis datasets (`sun` setting)", "Sun distance from Apophis, two-body",
           "au", _PHYS, "`orbit.sun.KeplerSun` at the epoch", _pick(_sun, "two_body")),
    Quoted("Q-sun-nbody", "Apophis datasets (`sun` setting)", "the same, N-body (REBOUND, DE421)", "au",
           _PHYS, "`benchmarks.thesis_quoted.sun_distances`", _pick(_sun, "nbody")),
    Quoted("Q-sun-angle", "Apophis datasets (`sun` setting)", "angle between the two Sun directions",
           "mrad", _PHYS, "the same", _pick(_sun, "angle")),
    Quoted("Q-sun-srp", "Apophis datasets (`sun` setting)", "SRP error of the two-body distance", "%",
           _PHYS, "(d_N-body/d_two-body)² − 1", _pick(_sun, "srp_error")),
)
