"""The rated-speed stress field of ``cranktrain run``: the dynamics stage keeps the stress tensor
of every stress node at the hot-spot crank angle and a few more, and ``OUT/stress.vtu`` carries
it (with the cycle maximum of von Mises) as ParaView point data on the surface of the stress
nodes (no NaN), readable by meshio and listed among the run's files.  Body: the coarse synthetic crankshaft of tests/dynamics_support.py in the
three-cylinder engine, draft fidelity."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import meshio
import numpy as np
import pytest
import xarray as xr

from cranktrain.results import write_dataset
from cranktrain.spec import load_engine
from cranktrain.study.durability_stage import STRESS_SNAPSHOTS, rated_dynamics
from cranktrain.study.fidelity import FIDELITIES


@pytest.fixture(scope="module")
def rated(tmp_path_factory):
    """(dynamics dataset after a NetCDF round trip, mesh) at rated speed."""
    from cranktrain.flex.reduction.rbody_file import write_reduced_body
    from dynamics_support import PIN_HALF, RP, synthetic_crank

    rb, mesh, _K, _M = synthetic_crank(size=0.02, n_modes=4)
    x = rb.nodes[rb.stress_node_ids]
    r = np.hypot(x[:, 0], x[:, 1] - 0.038)  # crankpin 1 axis at (0, R)
    fillet = rb.stress_node_ids[
        (np.abs(r - RP) < 2e-3) & (np.abs(np.abs(x[:, 2]) - PIN_HALF) < 3e-3)
    ]
    rb = dataclasses.replace(rb, node_sets={**rb.node_sets, "fillet_pin_1": fillet})
    folder = tmp_path_factory.mktemp("rated")
    rbody = write_reduced_body(rb, folder / "small.rbody.h5")
    fid = FIDELITIES["draft"]
    ds = rated_dynamics(
        load_engine("three-cylinder"),
        str(rbody),
        harmonics=fid.harmonics,
        resolution=fid.resolution,
    )
    # the pipeline caches the stage as NetCDF and the CLI works from what it reads back
    write_dataset(ds, folder / "dynamics.nc")
    return xr.load_dataset(folder / "dynamics.nc", engine="h5netcdf"), mesh


def test_dynamics_stage_keeps_the_stress_field(rated):
    ds, _mesh = rated
    field = ds["stress_field"]
    assert field.dims == ("stress_node", "component", "snapshot")
    assert field.attrs["units"] == "Pa" and ds["von_mises_max"].attrs["units"] == "Pa"
    assert 2 <= ds.sizes["snapshot"] <= STRESS_SNAPSHOTS + 1
    # first snapshot: the crank angle where the hot spot's von Mises stress peaks
    k = int(np.argmax(ds["hot_spot_von_mises"].values))
    assert float(ds["snapshot_angle"][0]) == float(ds["crank_angle"][k])
    hot = int(np.nonzero(ds["stress_node"].values == ds.attrs["hot_spot_node"])[0][0])
    np.testing.assert_allclose(
        field.isel(stress_node=hot, snapshot=0).values,
        ds["hot_spot_stress"].isel(crank_angle=k).values,
        rtol=1e-6,  # float32 storage of the field
        atol=1e-6 * float(np.abs(ds["hot_spot_stress"]).max()),
    )
    # the hot spot is the node with the largest von Mises stress over the cycle
    assert int(np.argmax(ds["von_mises_max"].values)) == hot
    assert float(ds["von_mises_max"][hot]) == pytest.approx(
        float(ds["hot_spot_von_mises"].max()), rel=1e-6
    )


def test_stress_vtu_is_written_listed_and_readable(rated, tmp_path):
    from cranktrain.cli.run import write_vtu_files
    from cranktrain.dynamics.multibody.stress_recovery import von_mises

    ds, mesh = rated
    ctx = SimpleNamespace(objects={"mesh": mesh}, results={"dynamics": ds}, records=[], quiet=True)
    write_vtu_files(ctx, tmp_path)
    path = tmp_path / "stress.vtu"
    assert [r.path for r in ctx.records] == [path]  # listed among the run's files
    m = meshio.read(path)
    nodes = ds["stress_node"].values
    # the surface where stresses are recovered: the stress nodes as points (in stress_node
    # order), their boundary faces as quadratic triangles, no NaN anywhere
    np.testing.assert_array_equal(m.points, mesh.nodes[nodes])
    np.testing.assert_array_equal(m.point_data["node"], nodes)
    # every point on a face or a vertex cell of its own (the coarse mesh's narrow fillet band
    # has few whole faces)
    assert {b.type for b in m.cells} <= {"triangle6", "vertex"}
    covered = np.concatenate([b.data.ravel() for b in m.cells])
    assert np.array_equal(np.unique(covered), np.arange(nodes.size))
    labels = ["hot_spot"] + [f"{a:05.1f}deg" for a in ds["snapshot_angle"].values[1:]]
    assert set(m.point_data) >= {"von_mises_max"} | {
        f"{kind}_{label}" for label in labels for kind in ("von_mises", "stress")
    }
    for name, values in m.point_data.items():
        assert len(values) == nodes.size and np.all(np.isfinite(values)), name
    for key, members in mesh.node_sets.items():
        np.testing.assert_array_equal(m.point_data[f"set:{key}"], np.isin(nodes, members))
    assert float(m.field_data["hot_spot_angle"][0]) == float(ds["snapshot_angle"][0])
    np.testing.assert_allclose(m.point_data["von_mises_max"], ds["von_mises_max"].values, rtol=1e-6)
    for k, label in enumerate(labels):
        tensor = ds["stress_field"].isel(snapshot=k).values.astype(float)  # FE order
        vtk = m.point_data[f"stress_{label}"]
        # ParaView's symmetric order (xx, yy, zz, xy, yz, xz) from (xx, yy, zz, yz, xz, xy)
        np.testing.assert_array_equal(vtk, tensor[:, [0, 1, 2, 5, 3, 4]])
        np.testing.assert_allclose(
            m.point_data[f"von_mises_{label}"], von_mises(tensor, axis=1), rtol=1e-12
        )
    assert np.max(m.point_data["von_mises_hot_spot"]) > 0


def test_report_points_to_the_stress_vtu(rated):
    from cranktrain.report.flex_sections import section_dynamics

    ds, _mesh = rated
    ctx = SimpleNamespace(results={"dynamics": ds}, engine=load_engine("three-cylinder"))
    text = " ".join(section_dynamics(ctx).paragraphs)
    assert "stress.vtu" in text
    assert f"{float(ds['snapshot_angle'][0]):.0f}°" in text
