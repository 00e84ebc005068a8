"""The ParaView files of the durability sweep (``cranktrain run``): ``safety_factor.vtu`` at the
critical speed and ``safety_factor.pvd`` with one VTU per sweep speed hold the fillet surface
only, every field finite (``defined`` 0 only at a node without a damaging cycle, filled with
the clip value), the safety factors those of ``durability.nc`` at each speed, the clipped one
clipped at 3x the criterion, and the collection's time steps the speeds in rpm.  A synthetic
sweep (random fields) on a small gmsh box whose "fillet" is a band of its surface."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from types import SimpleNamespace

import meshio
import numpy as np
import pytest
import xarray as xr

RPM = np.array([1000.0, 2000.0, 3000.0, 3800.0, 4500.0])
REQUIRED = 1.5


def _sweep(mesh) -> xr.Dataset:
    """A durability.nc-like sweep over RPM on the surface nodes with x < 25 mm."""
    from cranktrain.geometry.node_sets import surface_nodes

    surface = surface_nodes(mesh)
    nodes = surface[mesh.nodes[surface, 0] < 0.025]
    n, s = nodes.size, RPM.size
    rng = np.random.default_rng(3)
    sf = np.exp(rng.uniform(np.log(1.6), np.log(800.0), size=(s, n)))
    sf[:, 0] = np.inf  # no damaging cycle at that node
    amp = rng.uniform(1e6, 200e6, size=(s, n))
    amp[:, 0] = 0.0
    spurious = np.zeros(n, dtype=np.int8)
    spurious[[3, 7]] = 1
    sf[2, 5] = 1.54  # the sweep's minimum: speed 3000 rpm
    crit = np.argmin(np.where(spurious, np.inf, sf), axis=1)
    label = np.where(mesh.nodes[nodes, 1] < 0.01, "fillet_journal_1", "fillet_pin_1")
    coords = {
        "speed": ("speed", RPM * math.pi / 30),
        "speed_rpm": ("speed", RPM * math.pi / 30 * 30 / math.pi),  # as the pipeline: 999.99..
        "fillet_node": ("fillet_node", nodes),
        "fillet": ("fillet_node", label),
        "fillet_spurious": ("fillet_node", spurious),
    }
    return xr.Dataset(
        {
            "fillet_safety_factor": (("speed", "fillet_node"), sf.astype(np.float32)),
            "fillet_stress_amplitude": (("speed", "fillet_node"), amp.astype(np.float32)),
            "fillet_mean_stress": (
                ("speed", "fillet_node"),
                rng.normal(0, 50e6, (s, n)).astype(np.float32),
            ),
            "fillet_damage": (
                ("speed", "fillet_node"),
                (1e-9 / sf**5).astype(np.float32),
            ),
            "fillet_max_von_mises": (  # defined also where no cycle damages
                ("speed", "fillet_node"),
                rng.uniform(5e6, 400e6, (s, n)).astype(np.float32),
            ),
            "min_safety_factor": ("speed", sf[np.arange(s), crit]),
            "critical_node": ("speed", nodes[crit]),
        },
        coords=coords,
        attrs={"min_safety_factor_required": REQUIRED},
    )


@pytest.fixture(scope="module")
def written(box_mesh, tmp_path_factory):
    from cranktrain.cli.run import write_vtu_files

    ds = _sweep(box_mesh)
    out = tmp_path_factory.mktemp("run")
    ctx = SimpleNamespace(
        objects={"mesh": box_mesh}, results={"durability": ds}, records=[], quiet=True
    )
    write_vtu_files(ctx, out)
    return ds, out, ctx


def _check_surface(m: meshio.Mesh, ds: xr.Dataset, mesh) -> None:
    """The fillet surface of `mesh`: every fillet node a point, in fillet_node order, faces of
    fillet nodes only; every field finite."""
    nodes = ds["fillet_node"].values
    np.testing.assert_array_equal(m.points, mesh.nodes[nodes])
    np.testing.assert_array_equal(m.point_data["node"], nodes)
    faces = [b.data for b in m.cells if b.type == "triangle6"]
    assert len(faces) == 1 and len(faces[0]) > 10
    # all fillet nodes on a face but for a few at the band's edge, which are vertex cells
    alone = [b.data for b in m.cells if b.type == "vertex"]
    assert len(m.cells) == 1 + len(alone)
    assert np.unique(faces[0]).size > 0.8 * nodes.size
    covered = np.concatenate([faces[0].ravel(), *[a.ravel() for a in alone]])
    assert np.array_equal(np.unique(covered), np.arange(nodes.size))
    for name, values in m.point_data.items():
        assert np.all(np.isfinite(values)), name
        assert len(values) == nodes.size, name


def test_critical_speed_vtu(written, box_mesh):
    ds, out, ctx = written
    assert [r.path for r in ctx.records] == [out / "safety_factor.vtu", out / "safety_factor.pvd"]
    m = meshio.read(out / "safety_factor.vtu")
    _check_surface(m, ds, box_mesh)
    k = 2  # critical_speed_index: the sweep's smallest min_safety_factor
    assert float(m.field_data["speed_rpm"][0]) == pytest.approx(RPM[k], rel=1e-12)
    sf = ds["fillet_safety_factor"].isel(speed=k).values
    defined = m.point_data["defined"].astype(bool)
    assert not defined[0] and defined[1:].all()
    np.testing.assert_array_equal(m.point_data["safety_factor"][defined], sf[defined])
    clip = 3 * REQUIRED
    assert float(m.field_data["safety_factor_clip"][0]) == clip
    np.testing.assert_array_equal(
        m.point_data["safety_factor_clipped"], np.minimum(np.where(defined, sf, clip), clip)
    )
    assert m.point_data["safety_factor_clipped"].min() == pytest.approx(1.54)
    assert m.point_data["safety_factor"][0] == clip and m.point_data["damage"][0] == 0
    np.testing.assert_array_equal(m.point_data["fillet_spurious"], ds["fillet_spurious"].values)
    crit = m.point_data["critical_node"]
    assert crit.sum() == 1 and m.point_data["node"][crit == 1][0] == ds["critical_node"][k]
    labels = ds["fillet"].values
    for name in ("fillet_journal_1", "fillet_pin_1"):
        np.testing.assert_array_equal(m.point_data[f"set:{name}"], labels == name)


def test_every_speed_in_a_pvd_time_series(written, box_mesh):
    ds, out, _ctx = written
    root = ET.parse(out / "safety_factor.pvd").getroot()
    assert root.tag == "VTKFile" and root.get("type") == "Collection"
    sets = root.find("Collection").findall("DataSet")
    steps = [float(d.get("timestep")) for d in sets]
    np.testing.assert_allclose(steps, ds["speed_rpm"].values, rtol=0, atol=1e-6)
    assert len({d.get("file") for d in sets}) == RPM.size
    for k, d in enumerate(sets):
        m = meshio.read(out / d.get("file"))
        _check_surface(m, ds, box_mesh)
        one = ds.isel(speed=k)
        defined = m.point_data["defined"].astype(bool)
        assert defined.sum() == defined.size - 1
        for field, var in (
            ("safety_factor", "fillet_safety_factor"),
            ("stress_amplitude", "fillet_stress_amplitude"),
            ("mean_stress", "fillet_mean_stress"),
            ("damage", "fillet_damage"),
        ):
            assert m.point_data[field].dtype == np.float32
            np.testing.assert_array_equal(m.point_data[field][defined], one[var].values[defined])
        # the cycle maximum of von Mises at every node, the undamaged one too
        np.testing.assert_array_equal(
            m.point_data["max_von_mises"], one["fillet_max_von_mises"].values
        )
        assert float(m.field_data["speed_rpm"][0]) == pytest.approx(RPM[k], rel=1e-12)
        assert float(m.field_data["safety_factor_clip"][0]) == 3 * REQUIRED


def test_a_rerun_with_fewer_speeds_leaves_no_stale_files(written, box_mesh, tmp_path):
    from cranktrain.report.durability_vtu import write_safety_series

    ds, _out, _ctx = written
    write_safety_series(ds, box_mesh, tmp_path / "safety_factor.pvd")
    write_safety_series(ds.isel(speed=[1, 3]), box_mesh, tmp_path / "safety_factor.pvd")
    assert sorted(p.name for p in (tmp_path / "safety_factor").iterdir()) == [
        "speed_00_2000rpm.vtu",
        "speed_01_3800rpm.vtu",
    ]


def test_clip_without_a_criterion_is_three_times_the_minimum(written):
    from cranktrain.report.durability_vtu import safety_clip

    ds, _out, _ctx = written
    assert safety_clip(ds) == 3 * REQUIRED
    bare = ds.copy()
    bare.attrs = {"min_safety_factor_required": float("nan")}
    assert safety_clip(bare) == pytest.approx(3 * 1.54)


def test_report_points_to_the_files_and_the_clip_value(written):
    from cranktrain.report.flex_sections import _paraview_text

    ds, _out, _ctx = written
    text = _paraview_text(ds, 3000.0)
    assert "safety_factor.vtu at the critical speed (3000 rpm)" in text
    assert "safety_factor.pvd" in text and "clipped at 4.50 (3 times the required" in text
