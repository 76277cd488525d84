"""Wall time, peak memory and the orbit-layer share of the orbit scenes (a script, not a test).

    /tmp/venv/bin/python benchmarks/bench_orbit.py [scene ...]

Each scene runs with its default settings in a fresh process (so peak RSS is its
own).  "orbit layer" = the environment exchanges (which include the REBOUND
propagation: ``orbit_exchange_s`` already contains ``orbit_propagation_s``) + the
relative loads evaluated inside the structure's Newton iterations; the rest is the
structure.  (Until issue 8 the propagation was added a second time.)
"""

import json
import subprocess
import sys

SCENES = ("apophis_flyby", "leo_beam_x", "leo_beam_y", "leo_beam_z",
          "leo_beam_x_rsw", "leo_beam_y_rsw", "leo_beam_z_rsw")

CHILD = """
import json, resource, sys, time
from missions.run.coupling import OrbitSimulation
from missions.output.dataset import Recorder
from missions.scenario.loading import load_scene
start = time.perf_counter()
sim = OrbitSimulation(load_scene(sys.argv[1]))
sim.run(Recorder())
wall = time.perf_counter() - start
st = sim.statistics()
# the exchange timer includes the propagation (begin_segment advances REBOUND inside it)
orbit = st["orbit_exchange_s"] + st["orbit_loads_s"]
print(json.dumps({"wall_s": wall, "orbit_s": orbit, "steps": st["steps"],
                  "factorizations": st["factorizations"],
                  "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def main(names):
    print(f"{'scene':16s} {'wall s':>8s} {'orbit s':>8s} {'orbit %':>8s} {'steps':>6s} "
          f"{'factor.':>7s} {'RSS MB':>7s}")
    for name in names:
        out = subprocess.run([sys.executable, "-c", CHILD, name], capture_output=True,
                             text=True, check=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        print(f"{name:16s} {r['wall_s']:8.1f} {r['orbit_s']:8.1f} "
              f"{100 * r['orbit_s'] / r['wall_s']:8.1f} {r['steps']:6d} {r['factorizations']:7d} "
              f"{r['peak_rss_mb']:7.0f}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:] or SCENES)
