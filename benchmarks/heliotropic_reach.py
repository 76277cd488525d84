"""Heliotropic shape control's reach: what gas can do for a Sun off the dish axis (a script,
not a test; docs/control.md#heliotropic-shape-control-its-reach-measured).

    python benchmarks/heliotropic_reach.py [--scene apophis_concentrator] [--cycles 8]
        [--angles 0.25 0.5 1 2 3]

On the onboard model of the scene's ``[control]`` (the static loop of
:class:`missions.simulate.control_loop.ControlSimulation`, the rigid motion removed at every
equilibrium, so the receiver at ``c + f ẑ`` stays fixed in the body frame), the dish is
first shaped by ``--cycles`` optical least-squares cycles for a Sun on the axis.  Then, for
each Sun incidence θ (deg) in ``--angles``, with the Sun at ``(sin θ, 0, cos θ)``:

- *fixed shape*: the shaped dish as it is;
- *heliotropic*: ``--cycles`` more cycles of the same law whose ideal normals reflect the
  tilted Sun onto the same focus (:attr:`ControlSimulation.sun_axis`), from the shaped dish;

and prints the face-centre spot RMS on the receiver plane and the focus power
(:func:`structure.control.sunlight.sunlight_optics`, full Sun at 1361 W/m², ρs = 1, the
scene's receiver radius), the smallest gas margin of a transfer to its limit, and the spot
displacement ``f tan θ`` beside the acceptance ``atan(r / f)``
(:func:`missions.simulate.flight_optics.acceptance_half_angle`).
"""

from __future__ import annotations

import argparse

import numpy as np

from missions.scenario.loading import load_scene
from missions.simulate.control_loop import ControlSimulation
from missions.simulate.flight_optics import acceptance_half_angle
from structure.control.shape_control import dish_centre
from structure.control.sunlight import SunlightOptics, sunlight_optics
from structure.geometry.faces import face_geometry
from structure.mechanics.model import State

#: Total solar irradiance at 1 au [W/m²] (Kopp & Lean 2011, GRL 38, L01706).
SOLAR_FLUX = 1361.0
AXIS = np.array([0.0, 0.0, 1.0])


def optics(law: ControlSimulation, x: np.ndarray, sun: np.ndarray, radius: float) -> SunlightOptics:
    """The sunlight optics of the dish at node positions ``x`` for the Sun along ``sun``."""
    centres, normals, areas = face_geometry(x, law.top_faces)
    return sunlight_optics(centres, normals, areas, illuminated_fraction=np.ones(areas.size),
                           sun_direction=sun, solar_flux=SOLAR_FLUX, specular_reflectivity=1.0,
                           focus=dish_centre(centres) + law.focus_height * AXIS, axis=AXIS,
                           receiver_radius=radius)


def shape(law: ControlSimulation, state: State, cycles: int) -> State:
    """``cycles`` cycles of the law from the equilibrium ``state``; the last equilibrium."""
    for _ in range(cycles):
        law.act(0.0, state, law.errors(state.x))
        state = law.equilibrium(0.0, state)
    return state


def gas_margin(law: ControlSimulation) -> float:
    """The smallest distance [kg] of a transfer to the gas limits of its two cells."""
    m = np.asarray(law.structure.gas.mass(0.0))
    return float(min((law.u + m[law.top]).min(), (m[law.below] - law.u).min()))


def main(argv: list[str] | None = None) -> None:
    """Print the table of the module docstring."""
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--scene", default="apophis_concentrator")
    parser.add_argument("--cycles", type=int, default=8)
    parser.add_argument("--angles", type=float, nargs="+", default=[0.25, 0.5, 1.0, 2.0, 3.0])
    args = parser.parse_args(argv)
    scene = load_scene(args.scene)
    if scene.control is None:
        parser.error(f"scene {args.scene!r} has no [control]")
    radius = float(scene.control.receiver_radius)
    law = ControlSimulation(scene)
    shaped = shape(law, law.equilibrium(0.0, law.structure.model.initial_state()), args.cycles)
    u_shaped = law.u.copy()
    on_axis = optics(law, shaped.x, AXIS, radius)
    half = acceptance_half_angle(radius, law.focus_height)
    print(f"{args.scene}: f = {law.focus_height:g} m, receiver r = {radius * 100:g} cm, acceptance "
          f"atan(r/f) = {np.degrees(half):.3g} deg; shaped on axis: spot "
          f"{on_axis.sun_spot_rms * 1e3:.3g} mm, power {on_axis.focus_power:.1f} W")
    print("| θ (deg) | f tan θ (mm) | fixed shape: spot (mm) | power (W) | heliotropic: spot (mm) "
          "| power (W) | least gas margin (mg) |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for degrees in args.angles:
        theta = np.radians(degrees)
        sun = np.array([np.sin(theta), 0.0, np.cos(theta)])
        fixed = optics(law, shaped.x, sun, radius)
        law.u, law.controllability, law.sun_axis = u_shaped.copy(), None, sun
        law.apply(law.u)
        steered = optics(law, shape(law, shaped, args.cycles).x, sun, radius)
        print(f"| {degrees:g} | {law.focus_height * np.tan(theta) * 1e3:.1f} | "
              f"{fixed.sun_spot_rms * 1e3:.3g} | {fixed.focus_power:.1f} | "
              f"{steered.sun_spot_rms * 1e3:.3g} | {steered.focus_power:.1f} | "
              f"{gas_margin(law) * 1e6:.2f} |")


if __name__ == "__main__":
    main()
