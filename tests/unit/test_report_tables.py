"""The report's tables: design variables in mm and degrees, the balance threshold of
``cranktrain rigid`` (issue "A report and result files an engineer can hand on")."""

from __future__ import annotations

import itertools
import math

import xarray as xr


def test_design_optimum_table_in_mm_and_degrees():
    from cranktrain.report.job_report import design_optimum_table

    names = ["inner_crank_radius", "phase_difference", "axis_offset"]
    ds = xr.Dataset(
        {
            "base_x": ("variable", [0.031, math.radians(10.0), -0.002]),
            "optimum_x": ("variable", [0.0345, math.radians(17.5), 0.0]),
        },
        coords={"variable": names},
    )
    table = design_optimum_table(ds)
    assert table.header == ("variable [unit]", "base design", "optimum")
    assert table.rows == (
        ("inner_crank_radius [mm]", "31", "34.5"),
        ("phase_difference [deg]", "10", "17.5"),
        ("axis_offset [mm]", "-2", "0"),
    )
    assert "SI" not in " ".join(itertools.chain(table.header, *table.rows))


def test_balance_table_uses_the_threshold_of_cranktrain_rigid(rigid, engine):
    from cranktrain.core.balance import BALANCE_RTOL, balance_scales, balance_summary
    from cranktrain.report.job_report import balance_table

    table, (f_tol, m_tol) = balance_table(rigid, engine)
    w = float(rigid["speed"])
    f_scale, m_scale = balance_scales(engine, w)
    assert (f_tol, m_tol) == (BALANCE_RTOL * f_scale, BALANCE_RTOL * m_scale)
    cli = balance_summary(engine, w, max_order=12.0)  # what `cranktrain rigid` prints (to 4)
    rows = {float(r[0]): r for r in table.rows}
    assert set(rows) == {o.order for o in cli.orders}
    for o in cli.orders:
        _, force, force_state, moment, moment_state = rows[o.order]
        assert force_state == ("balanced" if o.force_balanced else "free"), o.order
        assert moment_state == ("balanced" if o.moment_balanced else "free"), o.order
        assert (force == "0") == o.force_balanced and (moment == "0") == o.moment_balanced
    f = rigid["free_force_amplitude"].sel(order=12.0)
    assert 1e-6 < float(f) < f_tol and rows[12.0][1:3] == ("0", "balanced")  # was "free"
    assert rows[0.5][1] == "0"  # round-off (1e-12 N), not printed
    assert rows[1.0][3:] == ("667.7", "free")  # the three-cylinder's primary moment


def test_summary_bearing_load_comes_from_the_most_detailed_model(rigid, engine):
    import types

    import numpy as np

    from cranktrain.report.summary import main_bearing_summary

    rigid_max = float(np.hypot(rigid["main_bearing_force_x"], rigid["main_bearing_force_y"]).max())
    ctx = types.SimpleNamespace(results={"rigid": rigid})
    name, text, _ = main_bearing_summary(ctx)
    assert name == "max main-bearing load at rated speed"
    assert text == f"{rigid_max / 1e3:.2f} kN (rigid crank train)"
    # a flexible run: its own largest load, the rigid one beside it
    fx = xr.DataArray(np.array([[3e3, -13.26e3], [1e3, 2e3]]), dims=("crank_angle", "bearing"))
    dyn = xr.Dataset({"main_bearing_force_x": fx, "main_bearing_force_y": 0 * fx})
    ctx.results["dynamics"] = dyn
    _, text, _ = main_bearing_summary(ctx)
    assert text.startswith("13.26 kN (flexible crankshaft")
    assert f"rigid crank train gives {rigid_max / 1e3:.2f} kN" in text


def test_verdict_assumptions_name_what_moves_the_safety_factor(engine):
    import types

    from cranktrain.report.summary import verdict_assumptions
    from cranktrain.study.fidelity import FIDELITIES

    dur = xr.Dataset(
        attrs={
            "sn_curve_source": "fkm-estimate",
            "stress_measure": "signed-von-mises",
            "mean_stress_correction": "FKM Haigh diagram",
        }
    )
    fid = FIDELITIES["draft"]
    ctx = types.SimpleNamespace(engine=engine, fidelity=fid, results={"durability": dur})
    text = verdict_assumptions(ctx)
    assert f"fidelity draft (global mesh {fid.mesh_size * 1e3:.3g} mm" in text
    assert "load introduction: bearing pressure (120° cosine lobe" in text
    assert "modal damping 2 %" in text and "pressure: Wiebe model" in text
    assert "S-N: fkm-estimate, signed-von-mises, FKM Haigh diagram" in text
