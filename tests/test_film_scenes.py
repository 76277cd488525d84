"""The thesis's single-cell and bench-prototype scenes (scenarios/lsdyna_single_cell.toml,
mylar_array_5x2.toml, silicone_array_4x2.toml; thesis §3.3 Fig. 3-10/3-11, §4.2.3
Fig. 4-30…4-33) against the closed forms they rest on: the ideal gas (thesis Eq. 3-1), the
triangular inflow (Fig. 3-10a), the Mylar balloon (Paulsen 1994) and the cube-root growth
of a cell at its set pressure (docs/modelling.md#fixed-surface-film-cells,
docs/modelling.md#cell-properties-from-the-gas-state)."""

import math

import numpy as np
import pytest
import xarray as xr

from missions.api import run_scene
from missions.scenario.loading import load_scene
from structure.cells.design import MYLAR_BALLOON_VOLUME, mylar_balloon

R_S, T = 287.05, 293.0


def run(name, tmp_path_factory, duration):
    scene = load_scene(name, [f'scene.duration="{duration}"'])
    result = run_scene(scene, tmp_path_factory.mktemp(name) / "run.nc", quiet=True)
    assert result.complete
    return scene, xr.open_dataset(result.path, decode_times=False)


def extent(ds, index):
    x = ds.node_position.values[index]
    return x.max(0) - x.min(0)


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    return run("lsdyna_single_cell", tmp_path_factory, "1.05 s")


def test_single_cell_mass_pressure_volume_at_the_end_of_the_inflow(single):
    _, ds = single
    end = int(np.argmin(abs(ds.time.values - 1.0)))
    m, p, v = (ds[k].values[end, 0] for k in ("cell_gas_mass", "cell_pressure", "cell_volume"))
    assert m == pytest.approx(0.595e-6, rel=1e-12)                 # the thesis's Eq. 3-1 mass
    r_d = float(mylar_balloon(0.0725)[0])
    assert v == pytest.approx(MYLAR_BALLOON_VOLUME * r_d ** 3, rel=1e-4)   # 464.4 cm3, stretch 1e-4
    assert v / 500e-6 - 1 == pytest.approx(-0.071, abs=0.002)      # the thesis's "roughly 500 cm3"
    assert p * v == pytest.approx(m * R_S * T, rel=1e-12)
    assert p / 100.0 - 1 == pytest.approx(0.078, abs=0.002)        # the thesis's 100 Pa


def test_single_cell_volume_is_full_early_and_the_pressure_builds_to_the_end(single):
    scene, ds = single
    t = ds.time.values
    p, v = ds.cell_pressure.values[:, 0], ds.cell_volume.values[:, 0]
    # full where the triangular inflow 2 u^2 (u = t / 1 s) reaches p0 V_full / (R_s T)
    v_full = MYLAR_BALLOON_VOLUME * scene.structure.cell_radius ** 3
    fraction = scene.structure.pressure * v_full / (R_S * T) / 0.595e-6
    t_full = math.sqrt(fraction / 2)
    assert t_full == pytest.approx(0.215, abs=0.001)
    taut = p > scene.structure.pressure * (1 + 1e-9)
    assert t[taut][0] == pytest.approx(t_full, abs=0.0101)          # one output interval
    inflow = taut & (t <= 1.0)
    assert np.all(np.diff(p[inflow]) > 0)                          # pressure builds throughout
    assert np.ptp(v[taut]) / v[taut].max() < 2e-4                  # volume held (film stretch)


def test_mylar_array_extents_are_the_equal_area_balloons(tmp_path_factory):
    scene, ds = run("mylar_array_5x2", tmp_path_factory, "1.1 s")
    a = math.sqrt(0.10 * 0.075)                                    # the 20 cm x 15 cm outline's disc
    assert scene.structure.cell_radius == pytest.approx(float(mylar_balloon(a)[0]), rel=1e-4)
    edge = 2 * scene.structure.cell_radius
    np.testing.assert_allclose(extent(ds, -1), [5 * edge, 2 * edge, edge], rtol=3e-3)
    # against the flat outline: 66.1 cm of 75 cm along x, 13.2 cm of 20 cm along z
    assert extent(ds, -1)[0] / 0.75 == pytest.approx(0.881, abs=0.003)


def test_silicone_array_grows_to_two_and_a_half_times_its_diameter(tmp_path_factory):
    _, ds = run("silicone_array_4x2", tmp_path_factory, "2.1 s")
    r = ds.cell_radius.values
    # at the set pressure V follows the gas: (1 + 14.625)^(1/3) = 2.5, within 200-300 %
    np.testing.assert_allclose(r[-1] / r[0], 2.5, rtol=1e-12)
    assert 2.0 <= extent(ds, -1)[0] / extent(ds, 0)[0] <= 3.0
