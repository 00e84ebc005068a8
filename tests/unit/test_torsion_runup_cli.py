"""``cranktrain torsion --run-up START:STOP --rate R`` and ``--misfire CYL``: results file and
one-line errors naming the option."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cranktrain.cli.main import main


def _open(path):
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def test_run_up_file(tmp_path):
    out = tmp_path / "runup.nc"
    args = ["torsion", "three-cylinder", "--max-order", "3", "--resolution", "2", "-q"]
    status = main([*args, "--run-up", "3000:3200", "--rate", "500", "-o", str(out)])
    assert status == 0
    ds = _open(out)
    assert ds.attrs["title"] == "cranktrain torsional run-up"
    assert ds.attrs["rate_rpm_per_s"] == pytest.approx(500.0)
    assert ds["time"].values[-1] == pytest.approx(0.4, rel=1e-6)  # 200 rpm at 500 rpm/s
    rpm = ds["speed_rpm"].values
    assert rpm[0] == pytest.approx(3000.0) and rpm[-1] == pytest.approx(3200.0, abs=0.5)
    assert np.all(np.diff(rpm) > 0)
    assert ds["twist"].dims == ("sample", "link") and ds.sizes["link"] == 6
    assert ds["twist_envelope"].dims == ("cycle", "link")
    assert ds.sizes["cycle"] == 10  # 3100 rpm x 0.4 s = 20.7 revolutions
    # a short ramp between resonances: the envelope is the steady peak within a few percent
    err = ds["section_twist_envelope"] / ds["section_twist_steady"] - 1
    assert float(np.abs(err).max()) < 0.03
    # run-down with a misfire and a chosen section
    down = tmp_path / "down.nc"
    status = main(
        [
            *args,
            "--run-up",
            "3100 rpm:3000 rpm",
            "--rate",
            "52.36 rad/s^2",
            "--misfire",
            "2",
            "--section",
            "throw-1..throw-2",
            "-o",
            str(down),
        ]
    )
    assert status == 0
    dd = _open(down)
    assert dd.attrs["title"] == "cranktrain torsional run-down"
    assert dd.attrs["section"] == "throw-1..throw-2" and dd.attrs["misfire_cylinder"] == 2
    assert np.all(np.diff(dd["speed"].values) < 0)


@pytest.mark.parametrize(
    ("extra", "option"),
    [
        (["--run-up", "3000:3100"], "--run-up"),
        (["--rate", "100"], "--rate"),
        (["--run-up", "3000", "--rate", "100"], "--run-up"),
        (["--run-up", "3000:3000", "--rate", "100"], "--run-up"),
        (["--run-up", "3000:x", "--rate", "100"], "--run-up"),
        (["--run-up", "3000:3100", "--rate", "-1"], "--rate"),
        (["--run-up", "3000:3100", "--rate", "fast"], "--rate"),
        (["--run-up", "3000:3100", "--rate", "5 Hz/s"], "--rate"),  # revolutions or radians?
        (["--run-up", "3000:3100", "--rate", "100 N m"], "--rate"),
        (["--run-up", "3000:3100", "--rate", "100", "--speeds", "1000:2000:100"], "--speeds"),
        (["--run-up", "3000:3100", "--rate", "100", "--section", "nope"], "--section"),
        (["--run-up", "3000:3100", "--rate", "100", "--misfire", "4"], "--misfire"),
        (["--speed", "3000", "--misfire", "9"], "--misfire"),
        (["--speed", "3000", "--section", "nose..throw-1"], "--section"),
    ],
)
def test_one_line_errors(tmp_path, capsys, extra, option):
    out = tmp_path / "x.nc"
    status = main(["torsion", "three-cylinder", *extra, "-o", str(out), "-q"])
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert option in err and "\n" not in err
    assert not out.exists()


def test_misfire_steady(tmp_path):
    out = tmp_path / "m.nc"
    status = main(
        [
            *("torsion", "three-cylinder", "--speed", "2000", "--max-order", "3"),
            *("--misfire", "3", "-o", str(out), "-q"),
        ]
    )
    assert status == 0
    ds = _open(out)
    assert ds.attrs["misfire_cylinder"] == 3
    amp = ds["angle_amplitude"].sel(mass="flywheel")
    assert float(amp.sel(order=0.5).max()) > float(amp.sel(order=1.5).max())


def test_rate_units():
    """``--rate`` is rpm/s unless units are given; rad/s² and rpm/s agree (2π/60)."""
    import math

    from cranktrain.cli.torsion import parse_rate

    assert parse_rate("100") == parse_rate("100 rpm/s") == pytest.approx(100 * math.pi / 30)
    assert parse_rate("10 rad/s^2") == 10.0
    assert parse_rate("600 deg/s^2") == pytest.approx(600 * math.pi / 180)
