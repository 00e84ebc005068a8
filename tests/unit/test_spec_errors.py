"""Bad engine files give one clear EngineSpecError naming the field (issue: engine definition)."""

from __future__ import annotations

import math

import pytest

from cranktrain.errors import EngineSpecError
from cranktrain.spec import load_engine, parse_engine


def test_three_cylinder_loads_in_si():
    e = load_engine("three-cylinder")
    assert e.cylinders[0].bore == pytest.approx(0.074)
    assert e.operating.rated_speed == pytest.approx(3800 * 2 * math.pi / 60)
    # swept volume pi/4 * B^2 * 2R * 3
    assert e.displacement == pytest.approx(3 * math.pi / 4 * 0.074**2 * 0.076, rel=1e-12)
    assert [math.degrees(c.firing_angle) for c in e.cylinders] == pytest.approx([0, 240, 480])
    assert e.materials["crankshaft"].youngs_modulus == pytest.approx(206e9)


def _err(d) -> str:
    with pytest.raises(EngineSpecError) as info:
        parse_engine(d)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_unknown_key_did_you_mean(engine_dict):
    engine_dict["cylinder"][1]["bor"] = "74 mm"
    msg = _err(engine_dict)
    assert "cylinder[2].bor" in msg and "did you mean 'bore'" in msg


def test_unknown_top_level_key(engine_dict):
    engine_dict["firing_ordr"] = [1, 2, 3]
    assert "did you mean 'firing_order'" in _err(engine_dict)


def test_missing_required(engine_dict):
    del engine_dict["defaults"]["bore"]
    assert "cylinder[1].bore: required field is missing" in _err(engine_dict)


@pytest.mark.parametrize(
    "key,value", [("bore", "-74 mm"), ("rod_mass", "0 kg"), ("crank_radius", 0)]
)
def test_non_positive(engine_dict, key, value):
    engine_dict["defaults"][key] = value
    assert f"cylinder[1].{key}: must be positive" in _err(engine_dict)


def test_rod_not_longer_than_crank(engine_dict):
    engine_dict["cylinder"][2]["rod_length"] = "30 mm"
    assert "cylinder[3].rod_length: 0.03 m is not longer than crank_radius 0.038 m" in _err(
        engine_dict
    )


def test_pin_offset_too_large(engine_dict):
    engine_dict["defaults"]["pin_offset"] = "95 mm"
    msg = _err(engine_dict)
    assert "pin_offset" in msg and "dead" in msg


def test_firing_order_not_permutation(engine_dict):
    engine_dict["firing_order"] = [1, 2, 2]
    assert "firing_order" in _err(engine_dict)


@pytest.mark.parametrize(
    "value,fragment",
    [
        ("74 furlongs per week", "not a length"),
        ("74 mmm", "unknown unit"),
        ("74 bar", "not a length"),
    ],
)
def test_bad_units(engine_dict, value, fragment):
    engine_dict["defaults"]["bore"] = value
    msg = _err(engine_dict)
    assert "bore" in msg and fragment in msg


def test_missing_pressure_file(engine_dict, tmp_path):
    engine_dict["pressure"] = {"model": "csv", "file": "missing.csv", "unit": "bar"}
    with pytest.raises(EngineSpecError, match=r"^pressure.file: pressure file .* does not exist"):
        parse_engine(engine_dict, base_dir=tmp_path)
    (tmp_path / "traces").mkdir()  # a folder named where the file should be
    engine_dict["pressure"]["file"] = "traces"
    with pytest.raises(EngineSpecError, match=r"pressure file .*traces' is a folder, not a file"):
        parse_engine(engine_dict, base_dir=tmp_path)


def test_stroke_and_radius_both_given(engine_dict):
    engine_dict["cylinder"][0]["stroke"] = "76 mm"
    engine_dict["cylinder"][0]["crank_radius"] = "38 mm"
    assert "not both" in _err(engine_dict)


def test_stroke_alternative(engine_dict):
    del engine_dict["defaults"]["crank_radius"]
    engine_dict["defaults"]["stroke"] = "76 mm"
    assert parse_engine(engine_dict).cylinders[1].piston.crank_radius == pytest.approx(0.038)


def test_two_mass_rod(engine_dict):
    d = engine_dict["defaults"]
    del d["rod_mass"], d["rod_cg"], d["rod_inertia"]
    d["rod_small_end_mass"] = "0.12 kg"
    d["rod_big_end_mass"] = "0.30 kg"
    rod = parse_engine(engine_dict).cylinders[0].piston.rod
    assert rod.mass == pytest.approx(0.42)
    assert rod.small_end_mass == pytest.approx(0.12)
    assert rod.big_end_mass == pytest.approx(0.30)


def test_engine_name_not_found():
    with pytest.raises(EngineSpecError, match="neither an engine file nor a bundled example"):
        load_engine("no-such-engine")


def test_invalid_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("layout = 'inline\n")
    with pytest.raises(EngineSpecError, match="invalid TOML"):
        load_engine(p)


def test_v_twin_firing_angles(engine_dict):
    """A 90-degree V-twin on one throw: cylinder 1 (tilted -45 deg) reaches TDC at crank angle
    -45 deg (throw 1 along +y at 0), cylinder 2 90 deg later; each fires at a TDC, cylinder 2 at
    its first after cylinder 1 (explicit firing_angle overrides)."""
    engine_dict["layout"] = "v"
    engine_dict["cylinder"] = [
        {"throw": 1, "throw_angle": "0 deg", "axis_angle": "-45 deg", "position": 0.0},
        {"throw": 1, "throw_angle": "0 deg", "axis_angle": "45 deg", "position": 0.02},
    ]
    engine_dict["firing_order"] = [1, 2]
    engine_dict["main_bearing_positions"] = ["-40 mm", "60 mm"]
    del engine_dict["counterweight"], engine_dict["torsion"], engine_dict["crankshaft"]
    e = parse_engine(engine_dict)
    assert [math.degrees(c.firing_angle) for c in e.cylinders] == pytest.approx([-45, 45])


def test_incompressible_material_is_refused(engine_dict):
    # nu = 0.5 passed the loader and then failed in the FE assembly with a traceback
    engine_dict["materials"]["crankshaft"]["poisson_ratio"] = 0.5
    msg = _err(engine_dict)
    assert msg.startswith("materials.crankshaft.poisson_ratio: ") and "less than 0.5" in msg


def test_torsion_mass_without_inertia_is_refused(engine_dict):
    # inertia 0 with shafts of no inertia passed check and then failed in the torsion model
    engine_dict["torsion"]["mass"][0]["inertia"] = "0 kg m^2"
    msg = _err(engine_dict)
    assert msg.startswith("torsion.mass[1].inertia: ") and "'pulley'" in msg
    # ... but a shaft's own inertia is a mass moment at its ends
    engine_dict["torsion"]["shaft"][0]["inertia"] = "1e-4 kg m^2"
    parse_engine(engine_dict)
