"""Scenario text for tests: small lattices of the silicone cells of the built-in
structural scenes (15 cm inflated radius, 100 Pa, 293 K, 1 mm wall; Sylgard-184-like
wall: E = 1.5 MPa, nu = 0.49, 1030 kg/m3; docs/modelling.md)."""


def silicone_scene(name, duration, cells, *, initial="stowed", output_interval=None,
                   structure="", material="", rest=""):
    """TOML text of a scene of silicone cells.

    ``structure`` and ``material`` are extra lines for those tables; ``rest`` is
    appended (schedule entries, [effects], [solver], ...).
    """
    interval = f'output_interval = "{output_interval}"\n' if output_interval else ""
    return f"""\
[scene]
name = "{name}"
duration = "{duration}"
{interval}
[structure]
cells = [{", ".join(str(c) for c in cells)}]
initial = "{initial}"
cell_radius = "15 cm"
pressure = "100 Pa"
temperature = "293 K"
wall_thickness = "1 mm"
{structure}

[structure.material]
youngs_modulus = "1.5 MPa"
poisson_ratio = 0.49
density = "1030 kg/m3"
{material}

{rest}
"""


#: A minimal valid scene (3 x 3 x 2 Mylar-like cells, one inflation) for the scenario
#: and command-line tests.
BASE = """\
[scene]
name = "base"
title = "Base scene"
duration = "10 s"

[structure]
cells = [3, 3, 2]
cell_radius = "5 cm"
pressure = "100 Pa"
wall_thickness = "50 um"

[structure.material]
youngs_modulus = "4 GPa"
poisson_ratio = 0.25
density = "1390 kg/m3"

[[schedule]]
kind = "inflate"
duration = "5 s"

[solver]
step = "0.01 s"
"""


def run_orbit(scene, scheme=None):
    """Run ``scene`` through its OrbitSimulation (coupling ``scheme``, default the
    default scheme); returns (simulation, recorder)."""
    from missions.output.dataset import Recorder
    from missions.simulate.coupling import OrbitSimulation

    sim = OrbitSimulation(scene) if scheme is None else OrbitSimulation(scene, scheme)
    recorder = Recorder()
    sim.run(recorder)
    return sim, recorder

#: A circular orbit about a spherical Apophis under a fixed Sun, with point gravity and SRP
#: (appended to :data:`BASE`).
APOPHIS_ORBIT = """
[orbit]
primary = {name = "apophis", mass = "4e10 kg", radius = "162.5 m"}
circular_radius = "1 km"
sun = {direction = [3, 0, 4]}

[effects]
gravity = "point"
srp = {pressure = "100 uN/m2", specular = 1}
"""


#: Two silicone cells inflated in 1 s, five samples: about the cheapest run there is (the
#: refusal and output-safety tests write its dataset once per module).
TINY = silicone_scene("tiny", "1 s", (2, 1, 1), output_interval="0.25 s",
                      rest='[[schedule]]\nkind = "inflate"\nduration = "1 s"\n')
