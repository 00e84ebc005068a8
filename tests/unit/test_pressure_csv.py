"""Measured pressure traces from CSV files: format, round trip, every error case (issue 2)."""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from cranktrain.core.pressure import cylinder_pressure, source_pressure
from cranktrain.core.pressure_trace import PressureTrace, read_pressure_csv, write_pressure_csv
from cranktrain.errors import EngineSpecError, PressureDataError
from cranktrain.spec import load_engine, parse_engine

EXAMPLE_CSV = Path(str(resources.files("cranktrain.examples") / "three-cylinder-3800rpm.csv"))


def _write(tmp_path, text, name="p.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _rows(angles, pressures) -> str:
    return "".join(f"{a},{p}\n" for a, p in zip(angles, pressures, strict=True))


def _sine(angles_deg):
    return 10 + 5 * np.sin(np.radians(angles_deg) / 2)


def test_round_trip(tmp_path):
    alpha = np.radians(np.arange(-360, 360, 5.0))
    trace = PressureTrace(alpha=alpha, pressure=1e5 * (10 + 5 * np.sin(alpha / 2)))
    path = tmp_path / "trace.csv"
    write_pressure_csv(
        path, trace, unit="bar", scale=1e5, comment="test trace\nsecond line", digits=12
    )
    back = read_pressure_csv(path, pressure_scale=1e5)
    np.testing.assert_allclose(back.alpha, trace.alpha, atol=1e-9)
    np.testing.assert_allclose(back.pressure, trace.pressure, rtol=1e-10)


@pytest.mark.parametrize("window", [(-360, 360), (0, 720), (-90, 630), (100, 820)])
def test_any_window_wraps_to_the_same_trace(tmp_path, window):
    angles = np.arange(window[0], window[1] + 1e-9, 4.0)  # includes the closing point
    trace = read_pressure_csv(_write(tmp_path, "angle,p\n" + _rows(angles, _sine(angles))))
    assert trace.alpha.size == 180
    assert np.all(np.diff(trace.alpha) > 0)
    assert trace.alpha[0] >= -2 * math.pi and trace.alpha[-1] < 2 * math.pi
    np.testing.assert_allclose(trace.pressure, _sine(np.degrees(trace.alpha)), rtol=1e-12)


def test_two_stroke_cycle_and_columns_and_separators(tmp_path):
    angles = np.arange(-180, 180, 3.0)
    text = "# comment\n" + "".join(
        f"{k};{a}\t{p} \n"
        for k, (a, p) in enumerate(zip(angles, 2 + np.cos(np.radians(angles)), strict=True))
    )
    trace = read_pressure_csv(
        _write(tmp_path, text), 2 * math.pi, angle_column=1, pressure_column=2, pressure_scale=1e5
    )
    np.testing.assert_allclose(trace.pressure, 1e5 * (2 + np.cos(trace.alpha)), rtol=1e-12)
    # the same file is far short of a four-stroke cycle
    with pytest.raises(PressureDataError, match="do not cover a full 720 deg cycle"):
        read_pressure_csv(_write(tmp_path, text), angle_column=1, pressure_column=2)


def test_unsorted_rows_are_sorted(tmp_path):
    angles = np.arange(-360, 360, 10.0)
    rng = np.random.default_rng(1)
    perm = rng.permutation(angles.size)
    trace = read_pressure_csv(_write(tmp_path, _rows(angles[perm], _sine(angles[perm]))))
    np.testing.assert_allclose(trace.pressure, _sine(angles), rtol=1e-12)


_GOOD = np.arange(-360, 360, 10.0)


@pytest.mark.parametrize(
    "text, pattern",
    [
        ("", r"no data rows \(empty file\)"),
        ("# only a comment\nangle,pressure\n", r"no data rows"),
        (
            "angle,p\n"
            + _rows(_GOOD[:5], _sine(_GOOD[:5]))
            + "-310,abc\n"
            + _rows(_GOOD[6:], _sine(_GOOD[6:])),
            r"row 7: pressure 'abc' is not a number",
        ),
        (_rows(_GOOD[:3], _sine(_GOOD[:3])) + "x1,2\n", r"row 4: angle 'x1' is not a number"),
        (_rows(_GOOD[:3], _sine(_GOOD[:3])) + "-330,nan\n", r"row 4: pressure is NaN"),
        (_rows(_GOOD[:3], _sine(_GOOD[:3])) + "nan,1\n", r"row 4: angle is NaN"),
        (_rows(_GOOD[:3], _sine(_GOOD[:3])) + "-330,inf\n", r"row 4: pressure is infinite"),
        (_rows(_GOOD[:3], _sine(_GOOD[:3])) + "-330\n", r"row 4: expected at least 2 columns"),
        (_rows(_GOOD[:3], _sine(_GOOD[:3])) + "-330,-0.5\n", r"row 4: negative pressure -0.5"),
        (_rows(_GOOD, _sine(_GOOD)) + "-200,3\n", r"rows 17 and 73 have the same angle -200 deg"),
        (
            _rows(_GOOD[:36], _sine(_GOOD[:36])),
            r"-360 to -10 deg do not cover a full 720 deg cycle \(gap of 370 deg\)",
        ),
        (
            _rows(np.arange(-360, 400, 10.0), _sine(np.arange(-360, 400, 10.0))),
            r"span more than one 720 deg cycle",
        ),
        ("0,1\n360,1\n", r"only 2 data rows"),
    ],
    ids=[
        "empty",
        "header-only",
        "non-numeric",
        "non-numeric-angle",
        "nan",
        "nan-angle",
        "inf",
        "short-row",
        "negative",
        "duplicate",
        "half-cycle",
        "over-cycle",
        "too-few",
    ],
)
def test_bad_files(tmp_path, text, pattern):
    path = _write(tmp_path, text)
    with pytest.raises(PressureDataError, match=pattern) as info:
        read_pressure_csv(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert str(path) in msg


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(PressureDataError, match=r"pressure file .*nope\.csv: does not exist"):
        read_pressure_csv(tmp_path / "nope.csv")
    with pytest.raises(PressureDataError, match="cannot be read"):
        read_pressure_csv(tmp_path)  # a directory
    path = tmp_path / "bin.csv"
    path.write_bytes(b"\xff\xfe\x00\x81garbage")
    with pytest.raises(PressureDataError, match="not a UTF-8 text file"):
        read_pressure_csv(path)


def test_example_csv_matches_wiebe_model():
    """The bundled CSV is the three-cylinder Wiebe model at 3800 rpm sampled every 2 deg
    (written with 6 significant digits by write_pressure_csv); regenerate it with
    ``write_pressure_csv(path, PressureTrace(alpha, source_pressure(engine, engine.cylinders[0],
    point_3800.source, alpha)), unit="bar", scale=1e5, comment=...)``."""
    engine = load_engine("three-cylinder")
    point = engine.pressure[-1]
    assert point.speed == pytest.approx(3800 * math.pi / 30)
    trace = read_pressure_csv(EXAMPLE_CSV, pressure_scale=1e5)
    assert 300 <= trace.alpha.size <= 400
    np.testing.assert_allclose(np.degrees(trace.alpha), np.arange(-360, 360, 2.0), atol=1e-9)
    model = source_pressure(engine, engine.cylinders[0], point.source, trace.alpha)
    np.testing.assert_allclose(trace.pressure, model, rtol=6e-6)  # 6 significant digits
    assert "SYNTHETIC" in EXAMPLE_CSV.read_text().splitlines()[0]


def test_engine_with_csv_pressure_loads_and_resamples(engine_dict):
    engine_dict["pressure"] = {"model": "csv", "file": "three-cylinder-3800rpm.csv", "unit": "bar"}
    engine = parse_engine(engine_dict, base_dir=EXAMPLE_CSV.parent)
    wiebe = load_engine("three-cylinder")
    alpha = np.radians(np.arange(-360, 360, 0.5))
    w = engine.operating.rated_speed
    p_csv = cylinder_pressure(engine, 1, w, alpha)
    p_model = cylinder_pressure(wiebe, 1, w, alpha)
    # periodic cubic spline through 2 deg samples of a smooth cycle: close everywhere
    assert np.max(np.abs(p_csv - p_model)) < 0.005 * p_model.max()
    p_lin = cylinder_pressure(engine, 1, w, alpha, method="linear")
    assert np.max(np.abs(p_lin - p_model)) < 0.01 * p_model.max()


def test_loader_reports_bad_csv_as_spec_error(engine_dict, tmp_path):
    _write(tmp_path, _rows(_GOOD[:3], _sine(_GOOD[:3])) + "-330,nan\n", "bad.csv")
    engine_dict["pressure"] = {"model": "csv", "file": "bad.csv", "unit": "bar"}
    with pytest.raises(
        EngineSpecError,
        match=r"pressure.point\[1\].file: pressure file .*bad.csv: row 4: pressure is NaN",
    ):
        parse_engine(engine_dict, base_dir=tmp_path)


def test_loader_rejects_combustion_outside_the_closed_cycle(engine_dict):
    engine_dict["pressure"]["combustion_duration"] = "260 deg"
    del engine_dict["pressure"]["point"]
    with pytest.raises(EngineSpecError, match=r"combustion_start: .* exhaust opening"):
        parse_engine(engine_dict)


def test_gaussian_pressure_and_gas_force_sources(engine_dict):
    engine_dict["pressure"] = {
        "model": "gaussian",
        "a": ["40 bar", "12 bar"],
        "b": ["12 deg", "30 deg"],
        "c": ["18 deg", "40 deg"],
        "offset": "1 bar",
    }
    engine = parse_engine(engine_dict)
    alpha = np.radians([-360.0, 12.0, 30.0, 732.0])
    p = cylinder_pressure(engine, 1, 300.0, alpha)
    g = lambda x, a, b, c: a * np.exp(-(((x - b) / c) ** 2))  # noqa: E731
    expected = (
        1e5
        + g(alpha, 40e5, math.radians(12), math.radians(18))
        + g(alpha, 12e5, math.radians(30), math.radians(40))
    )
    expected[-1] = expected[1]  # 732 deg is 12 deg of the next cycle
    np.testing.assert_allclose(p, expected, rtol=1e-12)
    engine_dict["pressure"].update(
        quantity="gas_force", a=["20 kN"], b=["10 deg"], c=["20 deg"], offset="0 N"
    )
    force_engine = parse_engine(engine_dict)
    area = force_engine.cylinders[0].area
    p = cylinder_pressure(force_engine, 1, 300.0, np.radians([10.0]))
    np.testing.assert_allclose(p, 20e3 / area + force_engine.crankcase_pressure, rtol=1e-12)


def test_pressure_trace_of_an_engine_round_trips_through_csv(tmp_path):
    from cranktrain.core.pressure import pressure_trace

    engine = load_engine("three-cylinder")
    trace = pressure_trace(engine, 2, engine.operating.rated_speed, n=720)
    assert trace.alpha.size == 720 and trace.peak_pressure > 40e5
    assert 0 < math.degrees(trace.peak_angle) < 30
    write_pressure_csv(tmp_path / "t.csv", trace, unit="Pa", scale=1.0, digits=15)
    back = read_pressure_csv(tmp_path / "t.csv")
    np.testing.assert_allclose(back.pressure, trace.pressure, rtol=1e-14)


# ---------------------------------------------------------------- decimal separator
def _example_rows():
    return [ln.split(",") for ln in EXAMPLE_CSV.read_text().splitlines() if ln[:1] in "-0123456789"]


@pytest.mark.parametrize(("separator", "name"), [(";", "semicolon"), ("\t", "tab"), (" ", "space")])
def test_decimal_comma_is_read_as_such(tmp_path, separator, name):
    """Reproducer: ``-12;20,8295`` was split at the comma (pressures truncated to whole bar,
    mean torque 21 % low).  A comma inside a ';'-, tab- or space-separated column is a decimal
    comma: the trace equals the decimal-point file's."""
    text = "".join(f"{a}{separator}{p.replace('.', ',')}\n" for a, p in _example_rows())
    trace = read_pressure_csv(_write(tmp_path, text), pressure_scale=1e5)
    reference = read_pressure_csv(EXAMPLE_CSV, pressure_scale=1e5)
    np.testing.assert_array_equal(trace.alpha, reference.alpha)
    np.testing.assert_array_equal(trace.pressure, reference.pressure)
    assert read_pressure_csv(
        _write(tmp_path, text), pressure_scale=1e5, decimal=","
    ).peak_pressure == (reference.peak_pressure)


@pytest.mark.parametrize(
    ("text", "decimal", "pattern"),
    [
        ("0;1,5\n10;2,5\n", ".", r"row 1: '1,5' has a decimal comma, but the engine file declares"),
        ("0;1,5\n10;2.5\n", None, r"decimal separator ambiguous: row 2 has '2.5', row 1 has '1,5'"),
        ("0;1.234,5\n", None, r"decimal separator ambiguous"),
        ("0,1.5\n10,2.5\n", ",", r"row 1: decimal = ',' needs ';', tab or spaces between"),
    ],
    ids=["declared-point", "mixed", "thousands", "comma-both"],
)
def test_unclear_decimal_separator_is_refused(tmp_path, text, decimal, pattern):
    with pytest.raises(PressureDataError, match=pattern) as info:
        read_pressure_csv(_write(tmp_path, text), decimal=decimal)
    assert "\n" not in str(info.value)


def test_engine_file_declares_the_decimal_separator(engine_dict, tmp_path):
    rows = "".join(f"{a};{p.replace('.', ',')}\n" for a, p in _example_rows())
    _write(tmp_path, rows, "comma.csv")
    engine_dict["pressure"] = {"model": "csv", "file": "comma.csv", "unit": "bar"}
    auto = parse_engine(engine_dict, base_dir=tmp_path)
    engine_dict["pressure"]["decimal"] = ","
    declared = parse_engine(engine_dict, base_dir=tmp_path)
    alpha = np.radians(np.arange(-360.0, 360.0, 7.0))
    reference = read_pressure_csv(EXAMPLE_CSV, pressure_scale=1e5)(alpha)
    for e in (auto, declared):
        np.testing.assert_allclose(cylinder_pressure(e, 1, 300.0, alpha), reference, rtol=1e-12)
    engine_dict["pressure"]["decimal"] = "."
    with pytest.raises(
        EngineSpecError, match=r"pressure.point\[1\].file: .*declares decimal = '.'"
    ):
        parse_engine(engine_dict, base_dir=tmp_path)
    engine_dict["pressure"]["decimal"] = ";"
    with pytest.raises(EngineSpecError, match=r"^pressure.decimal: ';' is not one of"):
        parse_engine(engine_dict, base_dir=tmp_path)
