"""The ``[[balance_shaft]]`` section: keys with units, one-line errors naming the bad field, the
residual in ``cranktrain rigid``'s Dataset and table, the report's balance table and
``cranktrain balance-shaft``."""

from __future__ import annotations

import copy
import math
import tomllib

import pytest

from cranktrain.errors import EngineSpecError
from cranktrain.spec import parse_engine

#: The counter-rotating first-order moment balancer of the three-cylinder (8.279 kg mm at 0 and
#: 164 mm, cranktrain balance-shaft three-cylinder --order 1 --moment).
SHAFT = {
    "name": "balancer",
    "speed_ratio": -1,
    "bearing_positions": ["-10 mm", "174 mm"],
    "mass": [
        {"unbalance": "8.278661594 kg mm", "phase": "210 deg", "position": "0 mm"},
        {"unbalance": "8.278661594 kg mm", "phase": "30 deg", "position": "164 mm"},
    ],
}


def _with(engine_dict, shafts):
    d = copy.deepcopy(engine_dict)
    d["balance_shaft"] = shafts
    return d


def test_keys_and_units(engine_dict):
    shafts = [copy.deepcopy(SHAFT), copy.deepcopy(SHAFT)]
    shafts[1]["name"] = ""
    shafts[1]["speed_ratio"] = 2
    del shafts[1]["bearing_positions"]
    shafts[1]["mass"] = [
        {"mass": "120 g", "radius": "25 mm", "phase": "0.5 rad", "position": 0.05},
        {"unbalance": 3e-3, "phase": 0, "position": "8.2 cm"},
    ]
    e = parse_engine(_with(engine_dict, shafts))
    a, b = e.balance_shafts
    assert (a.name, a.speed_ratio) == ("balancer", -1)
    assert a.bearing_positions == pytest.approx((-0.01, 0.174))
    assert a.masses[0].unbalance == pytest.approx(8.278661594e-3)
    assert a.masses[0].phase == pytest.approx(math.radians(210))
    assert a.masses[1].position == pytest.approx(0.164)
    assert b.speed_ratio == 2 and b.bearing_positions == ()
    m = b.masses[0]
    assert m.unbalance == pytest.approx(0.12 * 0.025)
    assert b.masses[1].unbalance == 3e-3 and b.masses[1].position == pytest.approx(0.082)
    assert parse_engine(engine_dict).balance_shafts == ()


def _mass(**kw):
    m = {"unbalance": "8 kg mm", "phase": "0 deg", "position": "0 mm"}
    m.update(kw)
    return {k: v for k, v in m.items() if v is not None}


@pytest.mark.parametrize(
    ("shafts", "message"),
    [
        (
            [{**SHAFT, "speed_ratio": 3}],
            "balance_shaft[1].speed_ratio: 3 is not one of 1, -1, 2, -2",
        ),
        ([{**SHAFT, "speed_ratio": 1.5}], "balance_shaft[1].speed_ratio: 1.5 is not one of"),
        (
            [{k: v for k, v in SHAFT.items() if k != "speed_ratio"}],
            "balance_shaft[1].speed_ratio: required",
        ),
        ([{**SHAFT, "speed_ratio": "fast"}], "balance_shaft[1].speed_ratio: cannot read"),
        ([SHAFT, SHAFT, SHAFT], "balance_shaft: 3 [[balance_shaft]] tables; at most 2"),
        ({**SHAFT}, "balance_shaft: expected an array of tables ([[balance_shaft]])"),
        (
            [{**SHAFT, "ratio": 1}],
            "balance_shaft[1].ratio: unknown key (did you mean 'speed_ratio'?)",
        ),
        (
            [{**SHAFT, "mass": [_mass()] * 3}],
            "balance_shaft[1].mass: a balance shaft carries one or two",
        ),
        ([{k: v for k, v in SHAFT.items() if k != "mass"}], "balance_shaft[1].mass: required"),
        (
            [{**SHAFT, "bearing_positions": ["0 mm"]}],
            "balance_shaft[1].bearing_positions: give the two",
        ),
        (
            [{**SHAFT, "bearing_positions": ["90 mm", "10 mm"]}],
            "balance_shaft[1].bearing_positions: positions must increase",
        ),
        (
            [{**SHAFT, "bearing_positions": ["0 mm", "9 m"]}],
            "balance_shaft[1].bearing_positions[1]: 9 m lies far outside",
        ),
        (
            [{**SHAFT, "mass": [_mass(mass="1 kg")]}],
            "balance_shaft[1].mass[1].mass: give unbalance or mass and radius, not both",
        ),
        (
            [{**SHAFT, "mass": [_mass(unbalance=None, mass="1 kg")]}],
            "balance_shaft[1].mass[1].radius: required",
        ),
        (
            [{**SHAFT, "mass": [_mass(unbalance=None, radius="1 mm")]}],
            "balance_shaft[1].mass[1].mass: required",
        ),
        (
            [{**SHAFT, "mass": [_mass(unbalance=None)]}],
            "balance_shaft[1].mass[1].unbalance: required field is missing (or give mass and radius)",
        ),
        ([{**SHAFT, "mass": [_mass(unbalance="8 kg")]}], "balance_shaft[1].mass[1].unbalance:"),
        (
            [{**SHAFT, "mass": [_mass(unbalance="-8 kg mm")]}],
            "balance_shaft[1].mass[1].unbalance: must be positive",
        ),
        (
            [{**SHAFT, "mass": [_mass(unbalance="8 kg mm"), _mass(phase=None)]}],
            "balance_shaft[1].mass[2].phase: required",
        ),
        ([{**SHAFT, "mass": [_mass(phase="30 mm")]}], "balance_shaft[1].mass[1].phase:"),
        (
            [{**SHAFT, "mass": [_mass(position=None)]}],
            "balance_shaft[1].mass[1].position: required",
        ),
        (
            [{**SHAFT, "mass": [_mass(position="2 m")]}],
            "balance_shaft[1].mass[1].position: 2 m lies far outside",
        ),
        (
            [SHAFT, {**SHAFT, "mass": [_mass(phse="0 deg")]}],
            "balance_shaft[2].mass[1].phse: unknown key (did you mean 'phase'?)",
        ),
    ],
)
def test_bad_input_is_one_line_naming_the_field(engine_dict, shafts, message):
    with pytest.raises(EngineSpecError) as exc:
        parse_engine(_with(engine_dict, shafts))
    text = str(exc.value)
    assert text.startswith(message), text
    assert "\n" not in text


def test_opposed_piston_engines_refuse_balance_shafts():
    from cranktrain.spec import example_path

    d = tomllib.loads(example_path("opposed-piston").read_text())
    with pytest.raises(EngineSpecError, match=r"^balance_shaft: not supported for opposed-piston"):
        parse_engine(_with(d, [SHAFT]), base_dir=example_path("opposed-piston").parent)


def test_units_of_unbalance():
    from cranktrain.units import parse_quantity

    assert parse_quantity("8 kg mm", "unbalance") == pytest.approx(8e-3)
    assert parse_quantity("8000 g mm", "unbalance") == pytest.approx(8e-3)
    assert parse_quantity("0.008 kg m", "unbalance") == pytest.approx(8e-3)
    assert parse_quantity("0.8 kg cm", "unbalance") == pytest.approx(8e-3)  # through pint


@pytest.fixture(scope="module")
def balanced(three_cylinder_dict):
    return parse_engine(_with(three_cylinder_dict, [SHAFT]))


def test_rigid_dataset_and_report_table_show_the_residual(balanced, engine):
    from cranktrain.core.balance import balance_summary
    from cranktrain.core.rigid import rigid_analysis
    from cranktrain.report.job_report import balance_shaft_load_table, balance_table

    w = balanced.operating.rated_speed
    ds = rigid_analysis(balanced, w, resolution=4.0)
    s = balance_summary(balanced, w, max_order=12.0)
    for o in s.orders:
        assert float(
            ds.free_moment_amplitude.sel(order=o.order, method="nearest")
        ) == pytest.approx(o.moment, rel=1e-9, abs=1e-6)
        assert float(
            ds.residual_moment_amplitude.sel(order=o.order, method="nearest")
        ) == pytest.approx(o.residual_moment, rel=1e-9, abs=1e-6)
    assert float(ds.residual_moment_amplitude.sel(order=1.0)) == pytest.approx(452.7, abs=0.05)
    # the shafts load the block only: the main bearings are those of the engine without them
    plain = rigid_analysis(engine, w, resolution=4.0)
    assert "residual_force_amplitude" not in plain
    assert float(abs(ds.main_bearing_force - plain.main_bearing_force).max()) == 0.0

    table, _ = balance_table(ds, balanced)
    assert len(table.header) == 9 and table.header[5].startswith("with balance shafts")
    rows = {r[0]: r for r in table.rows}
    assert rows["1"][3:] == ("667.7", "free", "0", "balanced", "452.7", "free")
    assert rows["2"][7:] == ("130.6", "free")
    assert len(balance_table(plain, engine)[0].header) == 5
    loads = balance_shaft_load_table(ds, balanced)
    # a couple of 215 N m over the 184 mm bearing span: 215 / 0.184 N on each bearing
    assert loads.rows == (
        ("balancer", "bearing", "-10.0", "1168"),
        ("balancer", "bearing", "174.0", "1168"),
    )
    text = s.table()
    assert "residual" in text and "bearing at z = 174.0 mm, rotating load 1168 N" in text


def test_cli_sizes_a_shaft_that_the_engine_file_takes(tmp_path, capsys):
    from cranktrain.cli.main import main
    from cranktrain.core.balance import balance_summary
    from cranktrain.spec import example_path, load_engine

    assert main(["balance-shaft", "three-cylinder", "--order", "1", "--moment"]) == 0
    out = capsys.readouterr().out
    assert "452.7 N m turning with the crank, 215 N m against it" in out
    counter = out[out.index("# counter-rotating") :]
    snippet = counter[counter.index("[[balance_shaft]]") :]
    assert tomllib.loads(snippet)["balance_shaft"][0]["speed_ratio"] == -1
    path = tmp_path / "e.toml"
    path.write_text(example_path("three-cylinder").read_text() + "\n" + snippet)
    e = load_engine(path)
    o = balance_summary(e, e.operating.rated_speed).order(1.0)
    assert o.residual_moment == pytest.approx(452.7475, abs=1e-3)
    # counted by default: nothing counter-rotating is left to cancel
    assert (
        main(["balance-shaft", str(path), "--order", "1", "--moment", "--rotation", "counter"]) == 0
    )
    assert "nothing to cancel" in capsys.readouterr().out
    assert main(["check", str(path)]) == 0
    assert "balance shaft order 1 counter-rotating: -1 x crank speed" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--order", "1"], "--force/--moment: give --force, --moment or both"),
        (["--order", "3", "--force"], "argument --order: invalid choice: 3"),
        (
            ["--order", "1", "--moment", "--position", "0 mm"],
            "positions: a shaft sized for the moment takes 2",
        ),
        (["--order", "1", "--force", "--position", "82"], "--position: give the unit"),
        (["--order", "1", "--force", "--position", "x mm"], "--position: cannot read"),
        # the loader's range for a balance-shaft mass: a printed table the engine file refuses
        # would be no answer
        (["--order", "1", "--force", "--position", "3 m"], "--position: 3 m lies far outside"),
    ],
)
def test_cli_errors_are_one_line(capsys, argv, message):
    from cranktrain.cli.main import main

    assert main(["balance-shaft", "three-cylinder", *argv]) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1 and message in err[0], err


def test_report_balance_section_with_shafts(balanced):
    from types import SimpleNamespace

    from cranktrain.core.rigid import rigid_analysis
    from cranktrain.report.html import render_report
    from cranktrain.report.job_report import _section_balance

    ds = rigid_analysis(balanced, balanced.operating.rated_speed, resolution=4.0)
    section = _section_balance(SimpleNamespace(results={"rigid": ds}, engine=balanced))
    assert len(section.tables) == 2 and "residual with the shafts" in section.paragraphs[0]
    html = render_report("t", [], [section])
    assert "with balance shafts: moment [N m]" in html and "452.7" in html and "1168" in html
