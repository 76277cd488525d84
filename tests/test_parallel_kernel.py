"""The per-edge loops in parallel (``prange`` over blocks of edges) give the serial loop's
numbers bit for bit (structure/mechanics/corotational_kernel.py, PARALLEL_BLOCK: each block
writes only its own edges' rows, and the damping power is summed in edge order afterwards);
the parallel path is taken from PARALLEL_MIN_EDGES edges and with more than one Numba thread
(docs/performance.md#import-time-and-the-parallel-kernel).

Run in a subprocess with ``NUMBA_NUM_THREADS=2``, so that two threads share the blocks on
any machine, and so that this test process never starts an OpenMP pool (GNU OpenMP is not
fork-safe, and other tests fork process pools).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

CHECK = """
import sys
sys.path.insert(0, {tests!r})
import numba
import numpy as np
from helpers import cell_structure
from structure.mechanics import corotational_kernel as ck, corotational_tangent_kernel as tk
from structure.mechanics.rotations import exp_so3

assert numba.get_num_threads() == 2
_, _, model = cell_structure((21, 21, 2), damping_beta=0.05)
state = model.initial_state()
n = len(state.x)
rng = np.random.default_rng(5)
edge = np.linalg.norm(state.x[model._edge_nodes[:, 1]] - state.x[model._edge_nodes[:, 0]], axis=1).mean()
x = state.x + 0.02 * edge * rng.standard_normal((n, 3))       # distorted: 2 % of an edge
R = exp_so3(0.1 * rng.standard_normal((n, 3)))                  # and turned 0.1 rad
v = rng.standard_normal((n, 6))
_, kl, ea = model._edge_stiffness(model.sections(0.0))
nodes, frame0 = model._edge_nodes, model._edge_frame0
e = len(nodes)
rest_rate = 1e-3 * rng.standard_normal(e)
assert e > 8 * ck.PARALLEL_BLOCK                                 # blocks on both threads

def forces(loop):
    out = [np.empty((e, 12)), np.empty((e, 7)), np.empty((e, 7)), np.empty((e, 7)), np.empty((e, 7))]
    power = loop(x, R, v, nodes, frame0, kl, ea, 0.05, rest_rate, *out)
    return [np.array([power]), *out]

def tangents(loop, weight, separate):
    K, C = np.empty((e, 12, 12)), np.empty((e if separate else 0, 12, 12))
    for consistent in (True, False):
        loop(x, R, v, nodes, frame0, kl, ea, 0.05, C, K, consistent, weight, rest_rate)
        yield K.copy()
        yield C.copy()

serial, parallel = forces(ck._edge_forces_serial), forces(ck._edge_forces_parallel)
for a, b in zip(serial, parallel, strict=True):
    np.testing.assert_array_equal(a, b)
assert np.all(np.isfinite(serial[1])) and abs(serial[0][0]) > 0.0
for weight, separate in ((0.0, True), (0.7, False)):
    for a, b in zip(tangents(tk._edge_tangents_serial, weight, separate),
                    tangents(tk._edge_tangents_parallel, weight, separate), strict=True):
        np.testing.assert_array_equal(a, b)
print(ck.runs_in_parallel(ck.PARALLEL_MIN_EDGES), ck.runs_in_parallel(ck.PARALLEL_MIN_EDGES - 1))
numba.set_num_threads(1)
print(ck.runs_in_parallel(ck.PARALLEL_MIN_EDGES))
"""


def test_parallel_loops_give_the_serial_numbers_bit_for_bit_and_follow_the_thread_count():
    # exact behaviour: the same IEEE operations per edge in the same order, whichever thread
    # runs the block; the path chosen by edge count and by Numba's thread count
    env = {**os.environ, "NUMBA_NUM_THREADS": "2"}
    code = CHECK.format(tests=str(Path(__file__).parent))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split() == ["True", "False", "False"]
