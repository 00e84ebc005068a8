"""The ``bearings`` stage of ``cranktrain run``: ``bearings.nc`` from the rigid sweep's loads,
in the frames the stage documents, with units on every variable, cached on a rerun."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cranktrain.results import load_dataset
from cranktrain.spec import parse_engine
from cranktrain.study import pipeline
from cranktrain.study.bearing_stage import stage_bearings

RPM = 3000.0


@pytest.fixture(scope="module")
def run(tmp_path_factory, three_cylinder_dict):
    import copy

    d = copy.deepcopy(three_cylinder_dict)
    for section in ("crankshaft", "torsion"):
        d.pop(section, None)
    # L/D = 1/2 for mains and big ends (one film table)
    d["bearings"] = {
        "clearance": "25 um",
        "main_diameter": "48 mm",
        "main_width": "24 mm",
        "pin_diameter": "42 mm",
        "pin_width": "21 mm",
        "oil_viscosity": "7 mPa s",
        "min_film_thickness": "0.5 um",
    }
    engine = parse_engine(d)
    out = tmp_path_factory.mktemp("bearings")
    stages = [("rigid", pipeline.stage_rigid), ("bearings", stage_bearings)]
    mp = pytest.MonkeyPatch()
    mp.setattr(pipeline, "STAGES", stages)
    speeds = [RPM * math.pi / 30]
    ctx = pipeline.run_pipeline(engine, out, speeds=speeds, quiet=True)
    again = pipeline.run_pipeline(engine, out, speeds=speeds, quiet=True)
    mp.undo()
    return ctx, again, load_dataset(out / "bearings.nc")


def test_bearings_nc_units_and_cache(run):
    _, again, ds = run
    assert list(ds["bearing"].values) == [
        "main-1",
        "main-2",
        "main-3",
        "main-4",
        "big-end-1",
        "big-end-2",
        "big-end-3",
    ]
    for name in [*ds.data_vars, "speed", "speed_rpm", "crank_angle"]:
        assert "units" in ds[name].attrs, name
    assert ds.attrs["min_film_thickness_limit"] == pytest.approx(5e-7)
    assert [r.cached for r in again.records if r.name == "bearings"] == [True]
    assert float(ds["periodicity"].max()) < 1e-6
    h = ds["min_film_thickness"].values[0]
    assert np.all((h > 0) & (h < 25e-6))
    # the grid error is given for the thinnest film of the speed only
    err = ds["min_film_thickness_grid_error"].values[0]
    assert (
        np.count_nonzero(np.isfinite(err)) == 1
        and np.argmin(h) == np.flatnonzero(np.isfinite(err))[0]
    )


def test_frames_of_the_loads(run):
    ctx, _, ds = run
    rigid = ctx.results["rigid_sweep"]
    # main bearings: the shell is the block, the load is the rigid model's main-bearing force
    np.testing.assert_allclose(
        ds["load_x"].values[0, :4], rigid["main_bearing_force_x"].values[0], rtol=0, atol=1e-9
    )
    # big end at its firing TDC (crank angle 0 for cylinder 1): the rod is straight and in
    # compression, so the crankpin pushes its big-end shell along +x (to the small end) with
    # the rod force
    k = int(np.argmin(np.abs(ds["crank_angle"].values)))
    rod = rigid["rod_force"].values[0, 0, k]
    assert rod > 10e3
    assert ds["load_x"].values[0, 4, k] == pytest.approx(rod, rel=1e-3)
    assert abs(ds["load_y"].values[0, 4, k]) < 1e-3 * rod
    # the journal frame only turns the load
    for frame in ("", "journal_"):
        mag = np.hypot(ds[f"load_{frame}x"].values, ds[f"load_{frame}y"].values)
        np.testing.assert_allclose(mag, np.hypot(ds["load_x"].values, ds["load_y"].values))
    # at the firing peak the journal is pushed along the load: the minimum film lies there
    # (within the attitude angle)
    i = int(np.argmax(np.hypot(ds["load_x"].values[0, 4], ds["load_y"].values[0, 4])))
    ang = math.radians(float(ds["film_thickness_min_angle"].values[0, 4, i]))
    load = np.array([ds["load_x"].values[0, 4, i], ds["load_y"].values[0, 4, i]])
    assert np.dot([math.cos(ang), math.sin(ang)], load / np.hypot(*load)) > 0.9


def test_report_section_and_verdict(run, tmp_path):
    import dataclasses

    from cranktrain.report.bearing_plots import film_verdict
    from cranktrain.report.job_report import write_job_report

    ctx, _, ds = run
    _, text, state = film_verdict(ds)
    h = float(ds["min_film_thickness"].min())
    u = float(np.nanmax(ds["min_film_thickness_grid_error"]))
    assert state == ("pass" if h - u >= 5e-7 else "fail" if h + u < 5e-7 else "")
    assert f"{h * 1e6:.3g} ± " in text and "limit 0.5 um" in text
    # a limit inside the uncertainty band: no pass or fail
    inside = ds.assign_attrs(min_film_thickness_limit=h + 0.5 * u)
    assert film_verdict(inside)[2] == "" and "within the uncertainty" in film_verdict(inside)[1]
    assert film_verdict(ds.assign_attrs(min_film_thickness_limit=h + 2 * u))[2] == "fail"
    html = write_job_report(dataclasses.replace(ctx, out_dir=tmp_path), tmp_path / "r.html")
    page = html.read_text()
    assert "Journal bearings" in page and "minimum oil film" in page
