"""`cranktrain dynamics`: file round trip through a reduced-body file, outputs, input errors."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from dynamics_support import synthetic_crank


@pytest.fixture(scope="module")
def rbody_file(tmp_path_factory):
    from cranktrain.flex.reduction.rbody_file import write_reduced_body

    path = tmp_path_factory.mktemp("rb") / "crank.rbody.h5"
    write_reduced_body(synthetic_crank()[0], path)
    return path


def test_steady_run_writes_labelled_results(rbody_file, tmp_path):
    from cranktrain.cli.main import main

    out = tmp_path / "dyn.nc"
    vtu = tmp_path / "vtu"
    status = main(
        [
            "dynamics",
            "three-cylinder",
            "--rbody",
            str(rbody_file),
            "--speed",
            "3800",
            "-q",
            "--harmonics",
            "32",
            "--resolution",
            "2",
            "-o",
            str(out),
            "--vtu",
            str(vtu),
        ]
    )
    assert status == 0
    ds = xr.open_dataset(out)
    assert ds.sizes["crank_angle"] == 360 and ds.sizes["bearing"] == 4 and ds.sizes["cylinder"] == 3
    for name in (
        "main_bearing_force_x",
        "crankpin_force_radial",
        "free_end_twist",
        "flywheel_torque",
        "von_mises",
    ):
        assert ds[name].attrs["units"]
        assert np.all(np.isfinite(ds[name].values))
    # the crank train delivers positive mean torque under firing load
    assert float(ds["flywheel_torque"].mean()) > 0
    assert list(vtu.glob("*.vtu"))


def test_rigid_crankshaft_option_removes_the_elastic_twist(rbody_file, tmp_path):
    """``--rigid-crankshaft`` stiffens the body 1e4 times: the free-end twist (all elastic)
    scales with the compliance, to ~1e-4 of the flexible run's; the mean torque stays."""
    from cranktrain.cli.main import main

    runs = {}
    for flag in ([], ["--rigid-crankshaft"]):
        out = tmp_path / f"dyn{len(flag)}.nc"
        args = ["dynamics", "three-cylinder", "--rbody", str(rbody_file), "--speed", "3800"]
        args += ["-q", "--harmonics", "32", "--resolution", "2", "-o", str(out), *flag]
        assert main(args) == 0
        runs[bool(flag)] = xr.load_dataset(out)
    twist = {k: float(np.ptp(ds["free_end_twist"].values)) for k, ds in runs.items()}
    assert twist[True] < 1e-3 * twist[False]
    torque = {k: float(ds["flywheel_torque"].mean()) for k, ds in runs.items()}
    assert torque[True] == pytest.approx(torque[False], rel=0.02)


def test_without_rbody_and_without_crankshaft_section_is_a_one_line_error(capsys, tmp_path):
    from cranktrain.cli.main import main
    from cranktrain.spec import example_path

    head, tail = example_path("three-cylinder").read_text().split("[crankshaft]", 1)
    bare = tmp_path / "no-crankshaft.toml"
    bare.write_text(head + tail[tail.index("\n[operating]") :])
    status = main(["dynamics", str(bare), "-o", str(tmp_path / "x.nc")])
    assert status == 2
    assert "--rbody" in capsys.readouterr().err


def test_bad_options_are_rejected(rbody_file, tmp_path, capsys):
    from cranktrain.cli.main import main

    status = main(
        [
            "dynamics",
            "three-cylinder",
            "--rbody",
            str(rbody_file),
            "--method",
            "time",
            "--steps-per-cycle",
            "4",
            "-o",
            str(tmp_path / "x.nc"),
        ]
    )
    assert status == 2
    assert "steps-per-cycle" in capsys.readouterr().err
