"""The ``bearings`` stage of ``cranktrain run``: ``bearings.nc`` from the rigid sweep's loads,
in the frames the stage documents, with units on every variable, cached on a rerun."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import xarray as xr

from cranktrain.core.rigid import rigid_analysis
from cranktrain.report.bearing_plots import film_verdict
from cranktrain.report.job_report import write_job_report
from cranktrain.results import load_dataset
from cranktrain.spec import parse_engine
from cranktrain.study import pipeline
from cranktrain.study.bearing_stage import bearing_cases, stage_bearings

RPM = 3000.0


def _engine(three_cylinder_dict):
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
    return parse_engine(d)


@pytest.fixture(scope="module")
def run(tmp_path_factory, three_cylinder_dict):
    engine = _engine(three_cylinder_dict)
    out = tmp_path_factory.mktemp("bearings")
    stages = [("rigid", pipeline.stage_rigid), ("bearings", stage_bearings)]
    mp = pytest.MonkeyPatch()
    mp.setattr(pipeline, "STAGES", stages)
    speeds = [RPM * math.pi / 30]
    ctx = pipeline.run_pipeline(engine, out, speeds=speeds, quiet=True)
    again = pipeline.run_pipeline(engine, out, speeds=speeds, quiet=True)
    mp.undo()
    assert xr.load_dataset(out / "bearings.nc").attrs["Conventions"] == "CF-1.10"
    return ctx, again, load_dataset(out / "bearings.nc")


def test_frames_of_the_loads(three_cylinder_dict):
    engine = _engine(three_cylinder_dict)
    rigid = rigid_analysis(engine, [RPM * math.pi / 30], 2.0)
    cases = bearing_cases(engine, rigid, 0)
    assert [c[0] for c in cases] == [
        "main-1",
        "main-2",
        "main-3",
        "main-4",
        "big-end-1",
        "big-end-2",
        "big-end-3",
    ]
    # main bearings: the shell is the block, the load the rigid model's main-bearing force
    _, _, _, load, wj, wb, rel = cases[0]
    np.testing.assert_array_equal(load[:, 0], rigid["main_bearing_force_x"].values[0, 0])
    assert wj == pytest.approx(RPM * math.pi / 30) and not np.any(wb)
    np.testing.assert_allclose(rel, np.radians(rigid["crank_angle"].values))
    # big end at its firing TDC (crank angle 0 for cylinder 1): the rod is straight and in
    # compression, so the crankpin pushes its big-end shell along +x (to the small end) with
    # the rod force
    _, _, _, load, wj, wb, rel = cases[4]
    k = int(np.argmin(np.abs(rigid["crank_angle"].values)))
    rod = rigid["rod_force"].values[0, 0, k]
    assert rod > 10e3
    assert load[k, 0] == pytest.approx(rod, rel=1e-3)
    assert abs(load[k, 1]) < 1e-3 * rod
    # its magnitude is the crankpin force's; the shell turns with the rod (minus its angle's
    # rate), and the journal frame (the throw) is the rod's turned by crank minus rod angle
    pin = np.hypot(
        rigid["crankpin_force_tangential"].values[0, 0], rigid["crankpin_force_radial"].values[0, 0]
    )
    np.testing.assert_allclose(np.hypot(*load.T), pin, rtol=1e-12)
    np.testing.assert_allclose(wb, -rigid["rod_angular_velocity"].values[0, 0])
    beta = rigid["rod_angle"].values[0]
    theta = np.radians(rigid["crank_angle"].values)
    np.testing.assert_allclose(np.cos(rel), np.cos(theta - math.pi / 2 + beta), atol=1e-12)


def _verdict_ds(h, u, limit, beyond=0):
    return xr.Dataset(
        {
            "min_film_thickness": (("speed", "bearing"), [[h, 2 * h]]),
            "min_film_thickness_grid_error": (("speed", "bearing"), [[u, np.nan]]),
            "samples_beyond_table": (("speed", "bearing"), [[beyond, 0]]),
        },
        coords={"speed_rpm": ("speed", [3000.0]), "bearing": ["big-end-1", "main-1"]},
        attrs={} if limit is None else {"min_film_thickness_limit": limit},
    )


@pytest.mark.parametrize(
    ("limit", "state", "words"),
    [
        (0.5e-6, "pass", "limit 0.5 um"),
        (1.1e-6, "", "within the uncertainty"),
        (2.0e-6, "fail", "limit 2 um"),
        (None, "", "no limit given"),
    ],
)
def test_film_verdict_states_its_uncertainty(limit, state, words):
    # h = 1.0 ± 0.2 um: pass only when the whole band clears the limit
    name, text, got = film_verdict(_verdict_ds(1.0e-6, 0.2e-6, limit))
    assert name == "minimum oil film" and got == state
    assert text.startswith("1 ± 0.2 um (big-end-1, 3000 rpm") and words in text


# The whole stage through the pipeline (the orbits of all seven bearings and a rerun).  The default
# suite keeps the stage's frames (test_frames_of_the_loads), the verdict
# (test_film_verdict_states_its_uncertainty) and the orbit solver
# (tests/validation/test_journal_orbit.py).
@pytest.mark.slow
def test_bearings_nc_units_cache_and_report(run, tmp_path):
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
    ctx = run[0]
    h = float(ds["min_film_thickness"].min())
    u = float(np.nanmax(ds["min_film_thickness_grid_error"]))
    assert 0 < u < 0.05 * h
    html = write_job_report(dataclasses.replace(ctx, out_dir=tmp_path), tmp_path / "r.html")
    page = html.read_text()
    assert "Journal bearings" in page and "minimum oil film" in page


def test_no_verdict_where_the_film_table_is_extrapolated():
    _, text, state = film_verdict(_verdict_ds(1.0e-6, 0.2e-6, 0.5e-6, beyond=3))
    assert state == "" and "no verdict" in text
