"""A rotational speed in Hz or 1/s is refused (it would be read as radians per second: 60 Hz
as 573 rpm), and ``rps`` means revolutions per second, on the command line and in the engine
file alike (issue 24).  Reference: 60 rev/s × 60 s/min = 3600 rpm."""

from __future__ import annotations

import copy
import math

import pytest
import xarray as xr

from cranktrain.cli.main import main
from cranktrain.errors import EngineSpecError
from cranktrain.spec import parse_engine

RPM = math.pi / 30


@pytest.mark.parametrize(
    ("command", "text"),
    [(c, "60 Hz") for c in ("rigid", "torsion", "dynamics", "run", "durability")]
    + [("rigid", t) for t in ("0.06 kHz", "60 s^-1", "60 1/s")],
)
def test_command_line_speed_in_hz_is_refused(command, text, tmp_path, capsys):
    out = tmp_path / ("o" if command in ("run", "durability") else "o.nc")  # folder or file
    argv = [command, "three-cylinder", "--speed", text, "-o", str(out), "-q"]
    if command == "durability":  # the body is checked first: give one that exists
        (tmp_path / "x.rbody.h5").write_bytes(b"")
        argv += ["--rbody", str(tmp_path / "x.rbody.h5")]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--speed" in err, err
    assert not out.exists() or (out.is_dir() and not any(out.iterdir()))


def test_command_line_speed_in_rps_is_revolutions_per_second(tmp_path):
    out = tmp_path / "r.nc"
    assert main(["rigid", "three-cylinder", "--speed", "60 rps", "-o", str(out), "-q"]) == 0
    ds = xr.load_dataset(out)
    rpm = ds["speed_rpm"].values if "speed_rpm" in ds else ds.attrs["speed"] / RPM
    assert float(rpm) == pytest.approx(3600.0, rel=1e-12)


@pytest.mark.parametrize("field", ["rated_speed", "speed_step"])
def test_engine_file_speed_in_hz_is_refused(engine_dict, field):
    d = copy.deepcopy(engine_dict)
    d["operating"][field] = "60 Hz"
    with pytest.raises(EngineSpecError) as info:
        parse_engine(d)
    msg = str(info.value)
    assert msg.startswith(f"operating.{field}: ") and "no angle" in msg and "\n" not in msg


def test_engine_file_speed_range_in_hz_is_refused(engine_dict):
    d = copy.deepcopy(engine_dict)
    d["operating"]["speed_range"] = ["20 Hz", "60 Hz"]
    with pytest.raises(EngineSpecError, match=r"^operating\.speed_range.*no angle"):
        parse_engine(d)


def test_engine_file_rated_speed_in_rps_is_3600_rpm(engine_dict):
    d = copy.deepcopy(engine_dict)
    d["operating"]["rated_speed"] = "60 rps"
    assert parse_engine(d).operating.rated_speed == pytest.approx(3600 * RPM, rel=1e-12)
