"""`cranktrain dynamics --rod-rbody FILE` / `--flexible-rod`: flexible rods through the CLI,
the rod outputs, and one-line input errors naming the bad field."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
import xarray as xr

from dynamics_rod_support import reduced_rod
from dynamics_support import synthetic_crank


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    from cranktrain.flex.reduction.rbody_file import write_reduced_body

    d = tmp_path_factory.mktemp("rb")
    write_reduced_body(synthetic_crank()[0], d / "crank.rbody.h5")
    write_reduced_body(reduced_rod()[0], d / "rod.rbody.h5")
    return d / "crank.rbody.h5", d / "rod.rbody.h5"


@pytest.mark.slow  # flexible rods through the CLI stay in the default suite: test_engine_file_flexible_rod_builds_reduces_and_caches_the_rod, the --rod-rbody error tests
def test_steady_run_with_a_reduced_rod_file_writes_rod_outputs(files, tmp_path):
    from cranktrain.cli.main import main

    crank, rod = files
    out = tmp_path / "dyn.nc"
    args = ["dynamics", "three-cylinder", "--rbody", str(crank), "--speed", "3800", "-q"]
    args += ["--harmonics", "32", "--resolution", "2", "-o", str(out), "--rod-rbody", str(rod)]
    assert main(args) == 0
    ds = xr.open_dataset(out)
    assert ds["rod_stretch"].attrs["units"] == "m"
    assert ds["rod_coordinates"].sizes["rod_coordinate"] == 9  # stretch, 2 eye rotations, 6 modes
    stretch = ds["rod_stretch"].values
    assert np.all(np.isfinite(stretch))
    # every rod is compressed by its cylinder's firing (tens of micrometres)
    assert np.all(stretch.min(axis=1) < -5e-6)
    assert ds["elastic_coordinates"].sizes["coordinate"] == synthetic_crank()[0].n_coordinates
    assert np.all(np.isfinite(ds["von_mises"].values))


def test_rod_file_without_eye_interfaces_is_a_one_line_error(files, tmp_path, capsys):
    from cranktrain.cli.main import main

    crank, _ = files
    args = ["dynamics", "three-cylinder", "--rbody", str(crank), "-q", "-o", str(tmp_path / "x.nc")]
    assert main([*args, "--rod-rbody", str(crank)]) == 2
    assert "big_end" in capsys.readouterr().err


def test_rod_options_are_checked(files, tmp_path, capsys):
    from cranktrain.cli.main import main

    crank, rod = files
    args = ["dynamics", "three-cylinder", "--rbody", str(crank), "-q", "-o", str(tmp_path / "x.nc")]
    assert main([*args, "--rod-rbody", str(rod), "--flexible-rod"]) == 2
    assert "not both" in capsys.readouterr().err
    assert main([*args, "--flexible-rod", "--rod-mesh-size", "0"]) == 2
    assert "--rod-mesh-size" in capsys.readouterr().err
    # a length with its unit, as every length option: a bare number is refused
    assert main([*args, "--flexible-rod", "--rod-mesh-size", "6"]) == 2
    assert "--rod-mesh-size: give the unit, e.g. '6 mm'" in capsys.readouterr().err
    assert main([*args, "--flexible-rod", "--rod-mesh-size", "0 mm"]) == 2
    assert "--rod-mesh-size: must be a positive length" in capsys.readouterr().err
    assert main([*args, "--flexible-rod", "--rod-small-end-bore=-3 mm"]) == 2
    assert "small_end_bore" in capsys.readouterr().err


def test_rod_of_the_wrong_length_is_rejected():
    import dataclasses

    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model, with_flexible_rods
    from cranktrain.dynamics.multibody.flexible_rod import rod_from_reduced
    from cranktrain.errors import SolverError
    from cranktrain.spec import load_engine

    rod = rod_from_reduced(reduced_rod()[0])
    short = dataclasses.replace(rod, length=0.12)
    model = crank_train_model(
        load_engine("three-cylinder"), body_from_reduced(synthetic_crank()[0]), 400.0
    )
    with pytest.raises(SolverError, match=r"cylinder 1.*128\.000 mm"):
        with_flexible_rods(model, short)
    with pytest.raises(SolverError, match="2 flexible rods for 3"):
        with_flexible_rods(model, [rod, rod])


EXAMPLE = (
    pathlib.Path(__file__).parents[2] / "src" / "cranktrain" / "examples" / "three-cylinder.toml"
)


def _engine_file(tmp_path, section: str) -> pathlib.Path:
    path = tmp_path / "engine.toml"
    path.write_text(EXAMPLE.read_text() + "\n[dynamics]\n" + section)
    return path


def test_engine_file_flexible_rod_builds_reduces_and_caches_the_rod(
    files, tmp_path, monkeypatch, capsys
):
    from cranktrain.cli.main import main

    crank, _ = files
    monkeypatch.chdir(tmp_path)  # the reduced rod is cached in ./.cranktrain-cache
    engine = _engine_file(tmp_path, 'flexible_rod = true\nrod_mesh_size = "10 mm"\nrod_modes = 2\n')
    # time domain over cylinder 1's firing (36 deg): the rods' path through the CLI, cheaply
    args = ["dynamics", str(engine), "--rbody", str(crank), "--speed", "3800", "--no-stress"]
    args += ["--method", "time", "--cycles", "0.1", "--steps-per-cycle", "720"]
    args += ["-o", str(tmp_path / "d.nc")]
    assert main(args) == 0
    assert "reducing the connecting rod" in capsys.readouterr().err
    cached = list((tmp_path / ".cranktrain-cache").glob("rod-*-10mm-2m.rbody.h5"))
    assert len(cached) == 1  # one rod shape for the three cylinders
    ds = xr.open_dataset(tmp_path / "d.nc")
    assert ds["rod_coordinates"].sizes["rod_coordinate"] == 5  # stretch, 2 eye rotations, 2 modes
    assert ds["rod_stretch"].values[0].min() < -5e-6  # cylinder 1 fires: compressed
    assert main(args) == 0  # second run: from the cache
    assert "reduced rod from cache" in capsys.readouterr().err


def test_bad_dynamics_rod_fields_name_the_field(files, tmp_path, capsys):
    from cranktrain.cli.main import main

    crank, _ = files
    for text, field in (
        ("rod_modes = -1\n", "rod_modes"),
        ('rod_mesh_size = "0 mm"\n', "rod_mesh_size"),
        ('flexible_rod = "yes"\n', "flexible_rod"),
    ):
        engine = _engine_file(tmp_path, text)
        args = ["dynamics", str(engine), "--rbody", str(crank), "-q", "-o", str(tmp_path / "x.nc")]
        assert main(args) == 2
        err = capsys.readouterr().err
        assert f"dynamics.{field}" in err or f"[dynamics] {field}" in err, err
