"""``cranktrain mesh``, ``modes`` and ``convergence`` on the three-cylinder engine with the sample
``[crankshaft]`` section (coarse meshes)."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from crankshaft_support import THREE_CYLINDER_CRANKSHAFT
from cranktrain.cli.main import main


def _without_crankshaft(text: str) -> str:
    """The engine file without its [crankshaft] and [crankshaft.*] tables."""
    out, skip = [], False
    for line in text.splitlines():
        head = line.strip()
        if head.startswith("["):
            skip = head.startswith("[crankshaft]") or head.startswith("[crankshaft.")
        if not skip:
            out.append(line)
    return "\n".join(out) + "\n"


@pytest.fixture(scope="module")
def engine_file(tmp_path_factory):
    from cranktrain.spec import example_path

    text = example_path("three-cylinder").read_text()
    if "[crankshaft]" not in text:
        text += THREE_CYLINDER_CRANKSHAFT
    path = tmp_path_factory.mktemp("engine") / "i3.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def mesh_file(engine_file):
    out = engine_file.parent / "crank.msh"
    assert (
        main(
            [
                "mesh",
                str(engine_file),
                "-o",
                str(out),
                "--size",
                "16 mm",
                "--no-fillet-refinement",
                "-q",
            ]
        )
        == 0
    )
    return out


def test_mesh_command_writes_named_groups(mesh_file, capsys):
    from cranktrain.geometry.mesh import read_mesh

    mesh = read_mesh(mesh_file)
    assert {"journal_1", "journal_4", "pin_3", "fillet_pin_2", "flange_face", "nose"} <= set(
        mesh.node_sets
    )


def test_modes_command_with_user_mesh(tmp_path, engine_file, mesh_file, capsys):
    out = tmp_path / "modes.nc"
    vtu = tmp_path / "modes.vtu"
    msh = tmp_path / "modes.msh"
    status = main(
        [
            "modes",
            str(engine_file),
            "--mesh",
            str(mesh_file),
            "-n",
            "7",
            "-o",
            str(out),
            "--vtu",
            str(vtu),
            "--msh",
            str(msh),
            "--plot",
            str(tmp_path / "png"),
            "-q",
        ]
    )
    assert status == 0
    ds = xr.open_dataset(out, engine="h5netcdf")
    assert ds.frequency.attrs["units"] == "Hz"
    assert list(ds.mode_type.values[:6]) == ["rigid-body"] * 6
    assert 500 < float(ds.frequency[6]) < 2000
    assert ds.attrs["mesh_nodes"] == ds.sizes["node"]
    assert (tmp_path / "png" / "mode_07.png").exists()
    import meshio

    m = meshio.read(vtu)
    assert sum(k.startswith("mode_") for k in m.point_data) == 7
    assert "rigid-body" in capsys.readouterr().out
    _check_modes_msh(msh, mesh_file, ds)


def _check_modes_msh(msh, mesh_file, ds) -> None:
    """The --msh file re-read by meshio and by gmsh: the mesh's nodes, tet10 cells and node
    sets, and every mode's mass-normalised shape of modes.nc under a name with its number,
    frequency [Hz] and type (the round trip is exact: double precision)."""
    import gmsh
    import meshio

    from cranktrain.geometry.mesh import read_mesh

    mesh = read_mesh(mesh_file)
    m = meshio.read(msh)
    np.testing.assert_array_equal(m.points, mesh.nodes)
    (tets,) = [b.data for b in m.cells if b.type == "tetra10"]
    np.testing.assert_array_equal(tets, mesh.cells)
    back = read_mesh(msh)  # the node sets come back as the mesh's named groups
    assert back.node_sets.keys() == mesh.node_sets.keys()
    for name, members in mesh.node_sets.items():
        np.testing.assert_array_equal(back.node_sets[name], members)
    names = [k for k in m.point_data if k.startswith("mode_")]
    assert len(names) == ds.sizes["mode"]
    shapes = ds["shape"].values  # (mode, node, component)
    for i, name in enumerate(names):
        f = float(ds["frequency"][i])
        assert name == f"mode_{i + 1:02d}_{f:.0f}Hz_{ds['mode_type'].values[i]}"
        np.testing.assert_array_equal(m.point_data[name], shapes[i])
    # gmsh opens the mesh and one view per mode with the same values (gmsh numbers nodes from 1)
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(msh))
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        order = np.argsort(tags)
        np.testing.assert_array_equal(xyz.reshape(-1, 3)[order], mesh.nodes)
        _, cell_nodes = gmsh.model.mesh.getElementsByType(11)  # 10-node tetrahedra
        assert cell_nodes.size == mesh.cells.size
        views = {gmsh.view.option.getString(v, "Name"): v for v in gmsh.view.getTags()}
        assert sorted(views) == sorted(names)
        for i, name in enumerate(names):
            kind, nodes, data, _, comps = gmsh.view.getModelData(views[name], 0)
            assert kind == "NodeData" and comps == 3
            values = np.asarray(data).reshape(-1, 3)[np.argsort(nodes)]
            np.testing.assert_array_equal(values, shapes[i])
    finally:
        gmsh.finalize()


def test_bad_inputs_give_one_line_errors(tmp_path, engine_file, capsys):
    from cranktrain.spec import example_path

    plain = tmp_path / "plain.toml"
    plain.write_text(_without_crankshaft(example_path("three-cylinder").read_text()))
    assert main(["modes", str(plain), "-q"]) == 2
    assert "no [crankshaft] section" in capsys.readouterr().err
    assert main(["modes", str(engine_file), "--mesh", str(tmp_path / "none.msh"), "-q"]) == 2
    assert "does not exist" in capsys.readouterr().err
    # a mode-shape export that is not .msh: refused before the mesh is built
    assert main(["modes", str(engine_file), "--msh", str(tmp_path / "m.vtu"), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--msh" in err and ".msh" in err and "Traceback" not in err
    assert main(["convergence", str(engine_file), "--sizes", "8 mm", "12 mm", "-q"]) == 2
    assert "decrease" in capsys.readouterr().err


@pytest.mark.slow
def test_convergence_command(tmp_path, engine_file):
    out = tmp_path / "conv.nc"
    assert (
        main(
            [
                "convergence",
                str(engine_file),
                "--sizes",
                "16 mm",
                "12 mm",
                "9 mm",
                "-n",
                "12",
                "--no-fillet-refinement",
                "-o",
                str(out),
                "-q",
            ]
        )
        == 0
    )
    ds = xr.open_dataset(out, engine="h5netcdf")
    assert ds.sizes["size"] == 3 and np.all(np.diff(ds.nodes.values) > 0)


def test_fillet_convergence_command(tmp_path, capsys):
    """Two fillet refinements of the three-cylinder bay at 16 mm: the factors, their band
    (two meshes: Roache's factor of safety 3 at order 2), a safety factor carried over the
    levels (inversely proportional to the governing factor) and one line for a bad input."""
    out = tmp_path / "fillets.nc"
    args = ["convergence", "three-cylinder", "--size", "16 mm", "-o", str(out), "-q"]
    assert main([*args, "--fillet-size-factors", "2", "1.41", "--safety-factor", "1.5"]) == 0
    table = capsys.readouterr().out
    assert "alpha_B" in table and "two meshes" in table
    ds = xr.load_dataset(out)
    scf = ds["scf"].isel(throw=0)
    assert ds.sizes["level"] == 2 and np.all(scf > 1)
    expected = 3 * abs(scf[1] - scf[0]) / ((2 / 1.41) ** 2 - 1)
    np.testing.assert_allclose(ds["gci"].isel(throw=0), expected, rtol=1e-12)
    pin = 100 * float(ds["relative_error"].sel(factor=["alpha_B", "alpha_T"]).max())
    assert f"pin {pin:.1f} %" in table  # the safety factor's error, as the run states it
    achieved = ds["fillet_edge_factor"].values  # the sizes gmsh made, beside the requested
    assert achieved.shape == (2,) and np.all((achieved > 0.2) & (achieved < 4))
    assert " ".join(f"{f'{f:.3g} r':>8}" for f in achieved) in table
    for kind, names in (("pin", ["alpha_B", "alpha_T"]), ("journal", ["beta_B", "beta_T"])):
        rel = ds["relative_error"].sel(factor=names).values  # (throw, factor)
        t, j = np.unravel_index(np.argmax(rel), rel.shape)
        k = ds["scf"].sel(factor=names[j]).values[:, t]
        by_level = ", ".join(
            f"{1.5 * k[-1] / v:.3f} ({f} r)" for v, f in zip(k, ("2", "1.41"), strict=True)
        )
        governing = f"throw {int(ds['throw'].values[t])} {names[j]}"
        assert f"{kind} fillets ({governing}): {by_level};" in table, table
    assert main([*args, "--fillet-size-factors", "2", "1.41", "--safety-factor", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "--safety-factor" in err[-1] and "more than 0" in err[-1]
    assert main([*args, "--fillet-size-factors", "1", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--fillet-size-factors" in err[0] and "decreasing" in err[0]


@pytest.mark.parametrize(
    ("sizes", "fragment"), [(["7 mm"], "at least two"), (["5 mm", "7 mm"], "must decrease")]
)
def test_convergence_sizes_refused_in_one_line_naming_the_option(capsys, sizes, fragment):
    assert main(["convergence", "three-cylinder", "--sizes", *sizes, "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--sizes:" in err[0] and fragment in err[0]
