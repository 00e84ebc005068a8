"""The ``[bearings]`` section: keys with units, sizes from ``[crankshaft]`` by default, the
viscosity at a temperature by Vogel's law, one-line errors naming the bad field."""

from __future__ import annotations

import math

import pytest

from cranktrain.errors import EngineSpecError
from cranktrain.spec import parse_engine
from cranktrain.spec.bearings import vogel_viscosity


def _with(engine_dict, bearings, crankshaft=True):
    d = dict(engine_dict)
    d["bearings"] = bearings
    if not crankshaft:
        d.pop("crankshaft")
    return d


def test_defaults_from_the_crankshaft_and_units(engine_dict):
    e = parse_engine(_with(engine_dict, {"clearance": "25 um", "oil_viscosity": "7 mPa s"}))
    b = e.section("bearings")
    assert len(b.mains) == 4 and len(b.pins) == 3
    # three-cylinder [crankshaft]: journals 48 x 22 mm, pins 42 x 26 mm
    assert (b.mains[0].diameter, b.mains[0].width) == pytest.approx((0.048, 0.022))
    assert (b.pins[2].diameter, b.pins[2].width) == pytest.approx((0.042, 0.026))
    assert b.mains[3].clearance == pytest.approx(25e-6)
    assert b.viscosity == pytest.approx(7e-3)
    assert b.min_film_thickness is None


def test_per_bearing_values_override(engine_dict):
    spec = {
        "main_clearance": ["30 um", "31 um", "32 um", "33 um"],
        "pin_clearance": "0.02 mm",
        "pin_width": "21 mm",
        "main_diameter": "5 cm",
        "oil_viscosity": 0.008,
        "min_film_thickness": "0.4 um",
    }
    b = parse_engine(_with(engine_dict, spec)).section("bearings")
    assert [m.clearance for m in b.mains] == pytest.approx([30e-6, 31e-6, 32e-6, 33e-6])
    assert b.pins[0].clearance == pytest.approx(20e-6)
    assert b.pins[1].width == pytest.approx(0.021)
    assert b.mains[1].diameter == pytest.approx(0.05)
    assert b.min_film_thickness == pytest.approx(4e-7)


def test_vogel_viscosity_through_three_points(engine_dict):
    # a Vogel law mu = a exp(b / (T - c)) with engine-oil-like constants (a = 0.07 mPa s,
    # b = 900 K, c = 165 K: about 35, 7.7 and 3.2 mPa s at 40, 100 and 150 degC)
    def law(t):
        return 0.07e-3 * math.exp(900.0 / (t - 165.0))

    temps = [313.15, 373.15, 423.15]
    spec = {
        "clearance": "25 um",
        "oil_viscosity": [f"{law(t) * 1e3:.12g} mPa s" for t in temps],
        "oil_viscosity_temperatures": ["40 degC", "100 degC", "423.15 K"],
        "oil_temperature": "120 degC",
    }
    b = parse_engine(_with(engine_dict, spec)).section("bearings")
    assert b.oil_temperature == pytest.approx(393.15)
    assert b.viscosity == pytest.approx(law(393.15), rel=1e-9)
    with pytest.raises(EngineSpecError, match="fall strictly"):
        vogel_viscosity(temps, [1e-3, 2e-3, 0.5e-3], 400.0, "oil_viscosity")


@pytest.mark.parametrize(
    ("spec", "crankshaft", "message"),
    [
        (
            {"oil_viscosity": "7 mPa s"},
            True,
            r"^bearings\.main_clearance: required \(or clearance\)",
        ),
        ({"clearance": "25 um"}, True, r"^bearings\.oil_viscosity: required field is missing"),
        (
            {"clearance": "1 mm", "oil_viscosity": "7 mPa s"},
            True,
            r"^bearings\.clearance: 1000 um is 1 %",
        ),
        ({"clearance": "25 um", "oil_viscosity": "7 m"}, True, r"^bearings\.oil_viscosity: '7 m'"),
        (
            {"clearance": "25 um", "oil_viscosity": "7 mPa s", "pin_width": ["2 mm"]},
            True,
            r"^bearings\.pin_width: 1 values for 3 crankpins",
        ),
        (
            {"clearance": "25 um", "oil_viscosity": "7 mPa s"},
            False,
            r"^bearings\.main_diameter: required",
        ),
        (
            {"clearance": "25 um", "oil_viscosity": "7 mPa s", "min_film": "1 um"},
            True,
            r"^bearings\.min_film: unknown key \(did you mean 'min_film_thickness'\?\)",
        ),
        (
            {
                "clearance": "25 um",
                "oil_viscosity": ["30 mPa s", "7 mPa s", "3 mPa s"],
                "oil_viscosity_temperatures": ["40 degC", "100 degC", "150 degC"],
            },
            True,
            r"^bearings\.oil_temperature: required with a list",
        ),
        (
            {
                "clearance": "25 um",
                "oil_viscosity": ["30 mPa s", "7 mPa s", "3 mPa s"],
                "oil_viscosity_temperatures": ["40 degC", "100 degC", "150 F"],
                "oil_temperature": "110 degC",
            },
            True,
            r"^bearings\.oil_viscosity_temperatures\[2\]: give a temperature",
        ),
        (
            {"clearance": "25 um", "oil_viscosity": "-7 mPa s"},
            True,
            r"^bearings\.oil_viscosity: ",
        ),
    ],
)
def test_bad_values_one_line_naming_the_field(engine_dict, spec, crankshaft, message):
    with pytest.raises(EngineSpecError, match=message) as err:
        parse_engine(_with(engine_dict, spec, crankshaft))
    assert "\n" not in str(err.value)


def test_refused_for_opposed_piston_engines():
    import tomllib

    from cranktrain.spec import example_path

    d = tomllib.loads(example_path("opposed-piston").read_text())
    d["bearings"] = {"clearance": "25 um", "oil_viscosity": "7 mPa s"}
    with pytest.raises(EngineSpecError, match=r"^bearings: not supported for opposed-piston"):
        parse_engine(d)
