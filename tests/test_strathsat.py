"""The StrathSat-R SAM scene (thesis §4.2.3, Fig. 4-38…4-41; scenarios/strathsat_sam.toml),
run through :func:`missions.api.run_scene` (what ``missions run`` calls), against LS-DYNA's deployed structure
radius of about 27.5 cm and against the fixed-surface law it rests on: 2.5 cells of edge
2 r_o, r the Mylar-balloon radius of a 7.25 cm disc (Paulsen 1994;
docs/modelling.md#fixed-surface-film-cells)."""

import numpy as np
import pytest
import xarray as xr

from missions.api import run_scene
from missions.scenario.loading import load_scene
from missions.simulate.build import cell_design
from structure.cells.design import mylar_balloon
from structure.cells.properties import cell_properties

THESIS_RADIUS = 0.275          # m, Fig. 4-39 and 4-41 (LS-DYNA, from flat and from packed)


@pytest.fixture(scope="module")
def sam(tmp_path_factory):
    """The scene to 1.2 s (its inflation ends at 1 s)."""
    scene = load_scene("strathsat_sam", ['scene.duration="1.2 s"'])
    result = run_scene(scene, tmp_path_factory.mktemp("sam") / "sam.nc", quiet=True)
    return scene, result, xr.open_dataset(result.path, decode_times=False)


def radius(ds):
    """Structure radius (m): half the extent of the nodes along x, per sample."""
    x = ds.node_position.values[:, :, 0]
    return (x.max(1) - x.min(1)) / 2


def test_the_cells_are_the_mylar_balloons_of_the_thesis_discs():
    scene = load_scene("strathsat_sam")
    assert set(scene.structure.cell_kinds) == {"film"}
    assert scene.structure.cell_radius == pytest.approx(float(mylar_balloon(0.0725)[0]), rel=1e-4)


def test_sam_deploys_to_the_ls_dyna_radius(sam):
    scene, result, ds = sam
    assert result.complete and ds.attrs["complete"] == "true"
    r = radius(ds)
    assert r[0] < 0.05                     # packed: inside the 10 cm box
    deployed = r[-1]
    # the fixed-surface law: 5 cells across, each edge 2 r_o at the final gas
    props = cell_properties(ds.cell_gas_mass.values[-1], cell_design(scene), kind=["film"] * 25)
    assert deployed == pytest.approx(2.5 * float(np.mean(props.rest_length)), rel=2e-3)
    # LS-DYNA's 27.5 cm within 10 % (it is +0.6 %)
    assert deployed == pytest.approx(THESIS_RADIUS, rel=0.10)
    assert deployed / THESIS_RADIUS - 1 == pytest.approx(0.006, abs=0.003)


def test_sam_pressure_is_the_ideal_gas_in_the_balloon(sam):
    # 0.595 mg of air at 293 K in the 464 cm3 balloon (thesis Eq. 3-1: 100 Pa in 500 cm3)
    _, _, ds = sam
    p = ds.cell_pressure.values[-1]
    v = ds.cell_volume.values[-1]
    np.testing.assert_allclose(p * v, 0.595e-6 * 287.05 * 293.0, rtol=1e-9)
    assert float(p.mean()) == pytest.approx(107.76, abs=0.05)
