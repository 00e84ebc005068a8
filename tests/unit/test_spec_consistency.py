"""Engine files whose fields are each valid but do not fit together, or lie beyond any engine,
are refused at load with one line naming the field (the issue's reproducers among them)."""

from __future__ import annotations

import copy
import math
import time

import pytest

from cranktrain.errors import CranktrainError, EngineSpecError, GeometryError
from cranktrain.spec import parse_engine


def _err(d, cls=CranktrainError) -> str:
    with pytest.raises(cls) as info:
        parse_engine(d)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


# ---------------------------------------------------------------- throws and firing angles
def test_throw_that_does_not_exist(engine_dict):
    """Reproducer: ``throw = 99`` passed check and rigid; m53 then left the throw out."""
    engine_dict["cylinder"][2]["throw"] = 99
    msg = _err(engine_dict, EngineSpecError)
    assert msg.startswith("cylinder[3].throw: throw 99 does not exist")


def test_throw_shared_with_another_angle(engine_dict):
    engine_dict["cylinder"][2]["throw"] = 2  # throw 2 is at 240 deg, cylinder 3 says 120
    assert _err(engine_dict).startswith("cylinder[3].throw_angle: 120 deg, but throw 2 is at 240")


def test_throw_shared_with_another_crank_radius(engine_dict):
    engine_dict["cylinder"][2].update(throw=2, throw_angle="240 deg", crank_radius="40 mm")
    assert _err(engine_dict).startswith("cylinder[3].crank_radius: 40 mm, but throw 2 has 38")


def _firing(engine_dict, angles):
    for cyl, a in zip(engine_dict["cylinder"], angles, strict=True):
        cyl["firing_angle"] = a


def test_firing_angles_all_zero(engine_dict):
    """Reproducer: all three at 0 deg were accepted (mean torque -2.2 N m)."""
    _firing(engine_dict, ["0 deg"] * 3)
    msg = _err(engine_dict, EngineSpecError)
    assert msg.startswith("cylinder[2].firing_angle: 0 deg is not a top dead centre")
    assert "240 deg" in msg


def test_explicit_firing_angles_at_tdc_are_accepted(engine_dict):
    _firing(engine_dict, ["0 deg", "240 deg", "480 deg"])
    e = parse_engine(engine_dict)
    assert [math.degrees(c.firing_angle) for c in e.cylinders] == pytest.approx([0, 240, 480])
    # the other TDC of each cylinder is as good (a different firing order)
    _firing(engine_dict, ["0 deg", "600 deg", "120 deg"])
    engine_dict["firing_order"] = [1, 3, 2]
    assert parse_engine(engine_dict).firing_order == (1, 3, 2)


def test_firing_order_follows_explicit_angles(engine_dict):
    _firing(engine_dict, ["0 deg", "600 deg", "120 deg"])
    del engine_dict["firing_order"]
    assert parse_engine(engine_dict).firing_order == (1, 3, 2)
    engine_dict["firing_order"] = [1, 2, 3]
    assert _err(engine_dict).startswith("firing_order: [1, 2, 3] has cylinder 3")


def test_firing_angle_for_some_cylinders_only(engine_dict):
    engine_dict["cylinder"][1]["firing_angle"] = "240 deg"
    assert _err(engine_dict).startswith("cylinder[1].firing_angle: give it for every cylinder")


def test_pin_offset_widens_the_tdc_tolerance(engine_dict):
    """With a pin offset e the dead centre moves by asin(e / (L + R)): 0.69 deg for 2 mm."""
    engine_dict["defaults"]["pin_offset"] = "2 mm"
    _firing(engine_dict, ["0 deg", "240.6 deg", "480 deg"])
    parse_engine(engine_dict)
    _firing(engine_dict, ["0 deg", "241 deg", "480 deg"])
    assert "firing_angle" in _err(engine_dict)


# ---------------------------------------------------------------- limits and grids
@pytest.mark.parametrize(
    ("key", "value", "fragment"),
    [
        ("bore", "1 km", "cylinder[1].bore: '1 km' is above the maximum 2 m"),
        ("bore", "1e300 m", "cylinder[1].bore: '1e300 m' is outside the magnitudes"),
        ("bore", 1e300, "cylinder[1].bore: 1e+300 is outside the magnitudes"),
        ("piston_mass", "1e30 kg", "cylinder[1].piston_mass: '1e30 kg' is outside the magnitudes"),
        ("piston_mass", "1e6 kg", "cylinder[1].piston_mass: '1e6 kg' is above the maximum"),
        ("compression_ratio", 1e12, "cylinder[1].compression_ratio: 1000000000000.0 is above"),
        ("rod_length", "50 m", "cylinder[1].rod_length: '50 m' is above the maximum"),
        ("crank_radius", "0.1 mm", "cylinder[1].crank_radius: '0.1 mm' is below the minimum"),
    ],
)
def test_values_beyond_any_engine(engine_dict, key, value, fragment):
    """Reproducers: bore 1e6 m, piston mass 1e30 kg, compression ratio 1e12 all exited 0;
    ``bore = 1e300`` overflowed in ``check``."""
    engine_dict["defaults"][key] = value
    assert _err(engine_dict, EngineSpecError).startswith(fragment)


@pytest.mark.timeout(20)
def test_speed_grid_is_bounded(engine_dict):
    """Reproducer: ``speed_step = "0.001 rpm"`` tried 3 million speeds and exhausted memory."""
    engine_dict["operating"]["speed_step"] = "0.001 rpm"
    t0 = time.perf_counter()
    msg = _err(engine_dict, EngineSpecError)
    assert msg.startswith("operating.speed_step: 0.001 rpm over the speed_range 1000-4000 rpm")
    assert "3e+06 speeds" in msg and time.perf_counter() - t0 < 5


def test_rated_speed_beyond_any_engine(engine_dict):
    engine_dict["operating"]["rated_speed"] = "1e9 rpm"
    assert _err(engine_dict).startswith("operating.rated_speed: '1e9 rpm' is above the maximum")


def test_control_characters_in_names(engine_dict):
    engine_dict["name"] = "three\ncylinder"
    assert _err(engine_dict).startswith("name: 'three\\ncylinder' contains a control character")
    engine_dict["name"] = "three-cylinder"
    engine_dict["torsion"]["mass"][0]["name"] = "pul\tley"
    assert _err(engine_dict).startswith("torsion.mass[1].name:")


# ---------------------------------------------------------------- pressure
def test_overridden_table_keys_are_still_checked(engine_dict):
    """Reproducer: ``heat_release = "720 kg"`` in [pressure], overridden by every point, was
    never read (against docs/engine-file.md)."""
    engine_dict["pressure"]["heat_release"] = "720 kg"
    assert _err(engine_dict).startswith("pressure.heat_release: '720 kg' is not an energy")
    engine_dict["pressure"]["heat_release"] = "720 J"
    engine_dict["pressure"]["wiebe_a"] = -5.0
    for point in engine_dict["pressure"]["point"]:
        point["wiebe_a"] = 5.0
    assert _err(engine_dict).startswith("pressure.wiebe_a: must be positive")


def _opposed():
    import tomllib

    from cranktrain.spec import example_path

    path = example_path("opposed-piston")
    doc = tomllib.loads(path.read_text())
    # the file names it holds are relative to its folder; this dict is parsed without it
    tests = doc["durability"]["sn_curve"]["tests"]
    doc["durability"]["sn_curve"]["tests"] = str(path.parent / tests)
    return doc


def test_gaussian_model_with_negative_absolute_pressure():
    """Reproducer: a Gaussian pressure model could give a negative absolute pressure."""
    doc = _opposed()
    parse_engine(copy.deepcopy(doc))  # the bundled fit stays above 3 bar
    doc["pressure"]["offset"] = "-30 bar"
    msg = _err(doc, EngineSpecError)
    assert msg.startswith(
        "pressure.point[1]: the Gaussian model gives a negative absolute pressure"
    )


# ---------------------------------------------------------------- the crankshaft and its engine
def test_web_thickness_against_the_cylinder_pitch(engine_dict):
    """Reproducer: webs of 5 mm with an 82 mm cylinder pitch (the pins 58 mm apart) passed."""
    engine_dict["crankshaft"]["web_thickness"] = "5 mm"
    msg = _err(engine_dict, GeometryError)
    assert msg.startswith("crankshaft: the crankpin of throw 2 spans")
    assert "cylinder 2 sits at 82 mm" in msg


def test_pin_thinner_than_its_fillets(engine_dict):
    """Reproducer: a 0.1 mm pin passed (M53 then reported an SCF of 2.3e13)."""
    engine_dict["crankshaft"]["pin_diameter"] = "0.1 mm"
    assert _err(engine_dict, GeometryError).startswith(
        "crankshaft.pin_diameter: pin 1 of 0.1 mm is not larger than twice fillet_radius_pin"
    )


@pytest.mark.timeout(20)
def test_counterweight_reaching_the_piston(engine_dict):
    """Reproducer: a 10 m counterweight radius passed check and then meshed for > 10 min
    (now above the 5 m any crankshaft part has); 1 m hits the piston pin at BDC."""
    engine_dict["crankshaft"]["counterweight_radius"] = "10 m"
    assert _err(engine_dict).startswith("crankshaft.counterweight_radius: '10 m' is above")
    engine_dict["crankshaft"]["counterweight_radius"] = "1 m"
    assert _err(engine_dict, GeometryError).startswith(
        "crankshaft.counterweight_radius: 1000 mm reaches the piston pin at bottom dead centre"
        " (90 mm from the axis"
    )


@pytest.mark.parametrize("key", ["flange_diameter", "nose_length", "web_width"])
def test_crankshaft_dimensions_beyond_any_engine(engine_dict, key):
    engine_dict["crankshaft"][key] = "10 m"
    assert _err(engine_dict).startswith(f"crankshaft.{key}: '10 m' is above the maximum 5 m")


@pytest.mark.timeout(20)
@pytest.mark.parametrize(
    ("mesh", "fragment"),
    [
        ({"size": "0.01 mm"}, "crankshaft.mesh.size: 0.01 mm, fillets at 1 x their radius"),
        ({"fillet_size_factor": 1e-6}, "crankshaft.mesh.size: 7 mm, fillets at 1e-06 x"),
    ],
)
def test_mesh_too_fine_is_refused_before_meshing(engine_dict, mesh, fragment):
    engine_dict["crankshaft"]["mesh"].update(mesh)
    msg = _err(engine_dict, GeometryError)
    assert msg.startswith(fragment) and "at most 3e+06 are allowed" in msg


def test_mesh_crankshaft_refuses_too_fine_a_size_at_once(engine):
    from cranktrain.geometry.crankshaft import mesh_crankshaft

    t0 = time.perf_counter()
    with pytest.raises(GeometryError, match=r"^mesh size: 0.05 mm would mesh"):
        mesh_crankshaft(engine.crankshaft, size=5e-5, refine_fillets=False)
    assert time.perf_counter() - t0 < 2


def test_mesh_estimate_is_below_the_real_count(engine):
    """The estimate is a lower bound: the 16 mm draft mesh of the bundled crankshaft has 14,609
    cells (``cranktrain run --fidelity draft``), the 7 mm standard one 121.7k."""
    g = engine.crankshaft
    assert 1e3 < g.estimated_cells(0.016, None, refine_fillets=False) < 14_609
    assert 1e4 < g.estimated_cells(0.007, 0.8) < 121_700


def test_counterweight_far_from_the_crankshaft(engine_dict):
    engine_dict["counterweight"][2]["position"] = "10 m"
    assert _err(engine_dict).startswith(
        "counterweight[3].position: 10 m lies far outside the crankshaft (main bearings -0.041 m"
    )
    engine_dict["counterweight"][2]["position"] = "300 mm"  # on the flywheel: possible
    parse_engine(engine_dict)


# ---------------------------------------------------------------- per-cylinder pressure scale
def test_combustion_scale_per_cylinder_and_in_defaults(engine_dict):
    d = copy.deepcopy(engine_dict)
    d["cylinder"][1]["combustion_scale"] = 0.95
    assert [c.combustion_scale for c in parse_engine(d).cylinders] == [1.0, 0.95, 1.0]
    d["defaults"]["combustion_scale"] = 0.8  # every cylinder but the one that says otherwise
    assert [c.combustion_scale for c in parse_engine(d).cylinders] == [0.8, 0.95, 0.8]


@pytest.mark.parametrize(("value", "fragment"), [(-0.1, "below"), (2.5, "above"), ("x", "")])
def test_combustion_scale_out_of_range_is_one_line(engine_dict, value, fragment):
    engine_dict["cylinder"][0]["combustion_scale"] = value
    msg = _err(engine_dict, EngineSpecError)
    assert msg.startswith("cylinder[1].combustion_scale: ") and fragment in msg, msg
