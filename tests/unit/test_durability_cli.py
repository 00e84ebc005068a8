"""``cranktrain durability``: the fatigue sweep of ``cranktrain run`` on a given reduced body,
through the same stage function (:func:`cranktrain.study.durability_stage.durability_sweep`).
Body: the coarse synthetic crankshaft of tests/conftest.py (``small_rbody``) in the
three-cylinder engine."""

from __future__ import annotations

import math

import pytest
import xarray as xr

from cranktrain.cli.main import main
from cranktrain.spec import load_engine
from cranktrain.study.fidelity import FIDELITIES


@pytest.fixture(scope="module")
def swept(small_rbody, tmp_path_factory):
    out = tmp_path_factory.mktemp("durability") / "out"
    argv = ["durability", "three-cylinder", "--rbody", small_rbody, "-o", str(out), "-q"]
    assert main([*argv, "--speed", "3000 rpm"]) == 0
    return out, argv


def test_writes_durability_nc_of_the_per_speed_task(swept, small_rbody):
    """The sweep's safety factor is the per-speed task's (the same function `run` sweeps),
    at the speed asked for, with the draft preset's harmonics and crank angles."""
    from cranktrain.study.durability_sweep import speed_durability

    out, _ = swept
    ds = xr.load_dataset(out / "durability.nc", engine="h5netcdf")
    assert ds["speed_rpm"].values == pytest.approx([3000.0], rel=1e-12)
    engine = load_engine("three-cylinder")
    fid = FIDELITIES["draft"]
    one = speed_durability(
        3000 * math.pi / 30,
        engine_path=engine.source_path,
        rbody_path=small_rbody,
        harmonics=fid.harmonics,
        n_angles=round(engine.cycle_angle / fid.resolution),
    )
    assert float(ds["min_safety_factor"][0]) == float(one["min_safety_factor"])
    assert ds.attrs["min_safety_factor"] == float(one["min_safety_factor"])
    # no fillet convergence study: the error is unknown and the verdict says so, never a PASS
    assert math.isnan(ds.attrs["min_safety_factor_error"])
    assert ds.attrs["verdict"] == "NOT CONVERGED"
    assert ds.attrs["critical_fillet"] == "pin"
    assert ds.attrs["sn_curve"]  # the engine file's fatigue settings are stated


def test_a_rerun_reads_the_per_speed_files(swept, capsys):
    out, argv = swept
    (part,) = (out / "cache").glob("durability-*/sweep-*.nc")
    before = part.stat().st_mtime_ns
    assert main([*argv[:-1], "--speed", "3000"]) == 0  # same speed, not quiet
    assert part.stat().st_mtime_ns == before
    assert "cached" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("extra", "field"),
    [
        (["--rbody", "missing.rbody.h5"], "--rbody"),
        (["--rbody", "RBODY", "--speed", "60 kg"], "--speed"),
        (["--rbody", "RBODY", "--fidelity", "coarse"], "--fidelity"),
    ],
)
def test_bad_input_is_one_line_naming_the_option(small_rbody, tmp_path, capsys, extra, field):
    extra = [small_rbody if a == "RBODY" else a for a in extra]
    assert main(["durability", "three-cylinder", *extra, "-o", str(tmp_path / "o"), "-q"]) == 2
    err = capsys.readouterr().err.strip()
    assert field in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o" / "durability.nc").exists()


def test_a_body_without_fillet_sets_is_refused(small_rbody, tmp_path, capsys):
    import dataclasses

    from cranktrain.flex.reduction.rbody_file import read_reduced_body, write_reduced_body

    rb = read_reduced_body(small_rbody)
    rb = dataclasses.replace(
        rb, node_sets={k: v for k, v in rb.node_sets.items() if not k.startswith("fillet")}
    )
    path = write_reduced_body(rb, tmp_path / "plain.rbody.h5")
    argv = ["durability", "three-cylinder", "--rbody", str(path), "-o", str(tmp_path / "o")]
    assert main(argv) == 2
    assert "no fillet_* node sets" in capsys.readouterr().err
