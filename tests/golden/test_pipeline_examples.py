"""The README's main job, ``cranktrain run``, on both bundled examples (draft fidelity): every
result file, the report in a real browser (screenshots kept in test-artifacts/), cache reuse
when only the speeds change, and a few pinned figures.

Regenerate the pinned figures with ``cranktrain run three-cylinder -o OUT`` and read them from
``OUT/*.nc`` (mean torque from rigid.nc, first elastic frequency from modes.nc).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from cranktrain import __version__
from cranktrain.cli.main import main
from cranktrain.report.browser import check_html, find_chromium

ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"


@pytest.fixture(scope="module")
def three_cylinder_run(tmp_path_factory):
    """``cranktrain run three-cylinder`` in a process of its own, its stderr written to a log
    file (no terminal) as a user's ``2> run.log`` does; the log's lines with the moment each
    was first seen in the file (read every 0.2 s while the run goes on) in ``OUT/../log.json``."""
    import os
    import subprocess
    import sys
    import time

    folder = tmp_path_factory.mktemp("run")
    out, log = folder / "three-cylinder", folder / "run.log"
    code = "import sys; from cranktrain.cli.main import main; sys.exit(main())"
    seen: dict[str, float] = {}
    with open(log, "wb") as err:
        proc = subprocess.Popen(
            [sys.executable, "-c", code, "run", "three-cylinder", "-o", str(out)],
            stdout=subprocess.DEVNULL,
            stderr=err,
            env={**os.environ, "COLUMNS": "100"},
        )
        while True:
            done = proc.poll() is not None
            now = time.monotonic()
            for line in log.read_text(errors="replace").splitlines():
                seen.setdefault(line, now)
            if done:
                break
            time.sleep(0.2)
    assert proc.returncode == 0, log.read_text()
    (folder / "log.json").write_text(json.dumps({"exit": time.monotonic(), "seen": seen}))
    return out


def _stages(out: Path) -> dict:
    return {s["name"]: s for s in json.loads((out / "provenance.json").read_text())["stages"]}


def test_three_cylinder_results(three_cylinder_run):
    out = three_cylinder_run
    for name in (
        "rigid.nc",
        "rigid_sweep.nc",
        "torsion.nc",
        "m53.nc",
        "modes.nc",
        "modes.vtu",
        "modes.msh",
        "crankshaft.rbody.h5",
        "dynamics.nc",
        "durability.nc",
        "fillet_convergence.nc",
        "safety_factor.vtu",
        "safety_factor.pvd",
        "stress.vtu",
        "report.html",
        "provenance.json",
    ):
        assert (out / name).stat().st_size > 0, name
    assert not list(out.rglob("*.part"))
    rigid = xr.load_dataset(out / "rigid.nc")
    # golden: the bundled engine at 3800 rpm, 2 deg resolution (regenerate as in the module docstring)
    assert float(rigid["mean_torque"]) == pytest.approx(90.6, rel=0.02)
    modes = xr.load_dataset(out / "modes.nc")
    elastic = modes["frequency"].values[modes["mode_type"].values != "rigid-body"]
    assert 500 < elastic[0] < 2000  # plausible first free-free mode of a small gasoline crankshaft
    _check_modes_msh(out, modes)
    dur = xr.load_dataset(out / "durability.nc")
    # every durability speed has a finite minimum safety factor above zero; rated speed is included
    assert (
        np.all(np.isfinite(dur["min_safety_factor"])) and float(dur["min_safety_factor"].min()) > 0
    )
    assert np.any(np.isclose(dur["speed"].values, 3800 * math.pi / 30))
    # the draft's fillets (elements of twice their radius) cannot support a verdict: its
    # minimum safety factor carries its fillet-refinement error (measured 1.53 +- 0.73, the pin
    # fillet's alpha_B moving 1.95 -> 2.19 -> 2.14 from 2 to 1 fillet radii) and the verdict
    # says so rather than PASS
    conv = xr.load_dataset(out / "fillet_convergence.nc")
    assert conv.attrs["assessed_fillet_size_factor"] == 2.0
    assert dur.attrs["critical_fillet"] in ("pin", "journal")
    relative = conv.attrs[f"relative_error_{dur.attrs['critical_fillet']}"]
    assert dur.attrs["min_safety_factor_error"] == pytest.approx(
        dur.attrs["min_safety_factor"] * relative
    )
    assert dur.attrs["verdict"] == "NOT CONVERGED"
    # the safety factor over the refinement levels: the run's own at its (draft, coarsest) level
    levels = list(conv["fillet_size_factor"].values)
    by_level = np.atleast_1d(dur.attrs["min_safety_factor_by_level"])
    assert by_level[levels.index(conv.attrs["assessed_fillet_size_factor"])] == pytest.approx(
        dur.attrs["min_safety_factor"], rel=1e-12
    )
    html = (out / "report.html").read_text()
    assert "NOT CONVERGED" in html
    assert "safety_factor.pvd at every speed" in html
    assert "load introduction: bearing pressure" in html  # the assumptions beside the verdict
    assert "safety factor over fillet refinement" in html
    # the summary's bearing load is the flexible model's, as in dynamics.nc
    dyn = xr.load_dataset(out / "dynamics.nc")
    peak = float(np.hypot(dyn["main_bearing_force_x"], dyn["main_bearing_force_y"]).max())
    assert f"{peak / 1e3:.2f} kN (flexible crankshaft" in html
    # the resonance check ran at every speed, and the resonant mode carries the engine file's
    # default 2 % modal damping (free-free; about half of it on a held mode), never zero
    assert "resonant" in dur and np.all(dur["resonance_damping_ratio"].values > 0.002)
    dyn = xr.load_dataset(out / "dynamics.nc")
    # flexible steady state at rated speed: mean flywheel torque close to the rigid mean torque
    assert float(dyn["flywheel_torque"].mean()) == pytest.approx(
        float(rigid["mean_torque"]), rel=0.02
    )
    m53 = xr.load_dataset(out / "m53.nc")
    assert float(m53["min_Q"].min()) > float(m53["Q_limit"])
    _check_reduced_body(out, dur, 4 * math.pi)
    _check_durability_vtus(out, dur)


def _check_modes_msh(out: Path, modes: xr.Dataset) -> None:
    """modes.msh, re-read by meshio: the run's mesh (nodes, tet10 cells) and every mode's
    shape of modes.nc, bit-identical (the gmsh round trip: tests/unit/test_fe_cli.py)."""
    import meshio

    from cranktrain.geometry.mesh import read_mesh

    (mesh_file,) = (out / "cache").glob("mesh-*.msh")
    mesh = read_mesh(mesh_file)
    m = meshio.read(out / "modes.msh")
    np.testing.assert_array_equal(m.points, mesh.nodes)
    (tets,) = [b.data for b in m.cells if b.type == "tetra10"]
    np.testing.assert_array_equal(tets, mesh.cells)
    names = [k for k in m.point_data if k.startswith("mode_")]
    assert len(names) == modes.sizes["mode"]
    for i, name in enumerate(names):
        assert name.startswith(f"mode_{i + 1:02d}_{float(modes['frequency'][i]):.0f}Hz_")
        np.testing.assert_array_equal(m.point_data[name], modes["shape"].values[i])


def _check_durability_vtus(out: Path, dur: xr.Dataset) -> None:
    """safety_factor.vtu (critical speed) and the files of safety_factor.pvd (every speed,
    timestep = rpm) hold the fillet surface, no NaN, with durability.nc's safety factors."""
    import xml.etree.ElementTree as ET

    import meshio

    from cranktrain.durability.verdict import critical_speed_index

    sets = ET.parse(out / "safety_factor.pvd").getroot().find("Collection").findall("DataSet")
    steps = [float(d.get("timestep")) for d in sets]
    np.testing.assert_allclose(steps, dur["speed_rpm"], rtol=0, atol=1e-6)
    files = [(critical_speed_index(dur), out / "safety_factor.vtu")]
    files += [(k, out / d.get("file")) for k, d in enumerate(sets)]
    for k, path in files:
        m = meshio.read(path)
        for name, values in m.point_data.items():
            assert np.all(np.isfinite(values)), (path.name, name)
        np.testing.assert_array_equal(m.point_data["node"], dur["fillet_node"])
        one = dur.isel(speed=k)
        defined = m.point_data["defined"] == 1
        assert defined.mean() > 0.99
        for field, var in (
            ("safety_factor", "fillet_safety_factor"),
            ("stress_amplitude", "fillet_stress_amplitude"),
            ("mean_stress", "fillet_mean_stress"),
        ):
            np.testing.assert_array_equal(m.point_data[field][defined], one[var].values[defined])
        # the stress field of that speed, at every node
        assert dur["fillet_max_von_mises"].attrs["units"] == "Pa"
        np.testing.assert_array_equal(
            m.point_data["max_von_mises"], one["fillet_max_von_mises"].values
        )
        np.testing.assert_array_equal(m.point_data["fillet_spurious"], dur["fillet_spurious"])
        # the speed's minimum, at its critical node, over the nodes not set aside
        kept = m.point_data["fillet_spurious"] == 0
        sf = m.point_data["safety_factor_clipped"]
        assert float(sf[kept].min()) == pytest.approx(float(one["min_safety_factor"]), rel=1e-6)
        assert float(sf[m.point_data["critical_node"] == 1][0]) == float(sf[kept].min())
        faces = [b.data for b in m.cells if b.type == "triangle6"]
        assert len(faces) == 1 and np.unique(faces[0]).size > 0.9 * dur.sizes["fillet_node"]


def _check_reduced_body(out: Path, dur: xr.Dataset, cycle_angle: float) -> None:
    """The default reduced body (averaging spiders, bearing-pressure load path) is as stiff as
    the FE crankshaft it reduces, and its load correction is quasi-static for the sweep."""
    from cranktrain.flex.reduction.rbody_file import read_reduced_body

    modes = xr.load_dataset(out / "modes.nc")
    elastic = modes["frequency"].values[modes["mode_type"].values != "rigid-body"]
    rb = read_reduced_body(out / "crankshaft.rbody.h5", recovery=False, stress_nodes=[])
    # first five elastic free-free frequencies within 1 % of the FE model's (issue 22; measured
    # at draft fidelity, 12 fixed-interface modes: 0.05-0.8 % three-cylinder, 0.05-0.5 %
    # opposed-piston, whose sixth mode at 4.9 kHz is 1.1 % high)
    np.testing.assert_allclose(rb.frequencies[6:11], elastic[:5], rtol=0.01)
    # ... and the report shows the two side by side with their difference
    html = (out / "report.html").read_text()
    assert "FE model against the reduced body" in html
    first = f"{100 * (rb.frequencies[6] / elastic[0] - 1):+.2f}"
    assert f"{elastic[0]:.1f}</td><td>{rb.frequencies[6]:.1f}</td><td>{first}" in html
    assert rb.provenance["load"] == "bearing-pressure" and rb.bearing_loads is not None
    assert {i.kind for i in rb.interfaces} == {"average"}
    # the highest harmonic any sweep speed solved for lies well below the correction fields'
    # lowest Rayleigh frequency (measured 9.3 kHz against 1.8 kHz for the three-cylinder
    # engine; the harmonics that carry the load are far lower still)
    highest = float(np.max(dur["harmonics"].values * dur["speed"].values / cycle_angle))
    assert rb.bearing_loads.rayleigh_frequency.min() > 3 * highest


def test_run_log_shows_stage_lines_as_they_happen_and_no_traceback(three_cylinder_run):
    """The log of the run (stderr to a file): each computed stage's start line, then its end
    line in the run's records' format (provenance.json), the durability sweep's Dask count
    between, and no traceback or Dask shutdown noise; the lines reached the file while the
    run went on (the first stage's line long before the end), not all at the end."""
    from cranktrain import progress

    out = three_cylinder_run
    log = (out.parent / "run.log").read_text()
    for noise in ("Traceback", "CommClosedError", "still alive", "Port 8787"):
        assert noise not in log, log
    lines = log.splitlines()
    stages = json.loads((out / "provenance.json").read_text())["stages"]
    assert not any(s["cached"] for s in stages)  # a fresh run: every stage computed
    ends = []
    for s in stages:
        start = lines.index(progress.stage_line(s["name"], None))
        done = re.compile(rf"{re.escape(s['name'])} +(\d+\.\d\d) s  (\S.*)")
        (end,) = [i for i, ln in enumerate(lines) if done.fullmatch(ln)]
        seconds, path = done.fullmatch(lines[end]).groups()
        assert start < end, s["name"]
        # the record's time (provenance.json keeps 3 decimals) and file
        assert abs(float(seconds) - s["seconds"]) <= 0.006 and path.endswith(s["file"])
        ends.append(end)
    assert ends == sorted(ends)  # in the order of the stages
    sweep = [i for i, ln in enumerate(lines) if ln.startswith("durability sweep: ")]
    n = xr.load_dataset(out / "durability.nc").sizes["speed"]
    assert lines[sweep[0]].startswith(f"durability sweep: 0/{n} speeds")
    assert lines[sweep[-1]].startswith(f"durability sweep: {n}/{n} speeds")
    assert lines.index(progress.stage_line("durability", None)) < sweep[0]
    # as they happen: the first stage's end line was in the file while the later stages ran
    timing = json.loads((out.parent / "log.json").read_text())
    first = timing["seen"][lines[ends[0]]]
    later = sum(s["seconds"] for s in stages[1:])
    assert timing["exit"] - first > 0.5 * later, (timing["exit"] - first, later)


def test_three_cylinder_files_follow_the_conventions(three_cylinder_run):
    _check_conventions(three_cylinder_run)


def _check_conventions(out: Path) -> None:
    """Every NetCDF file of the run (published and cached, the per-speed durability files
    included) states its conventions and history, and every variable and coordinate holding
    numbers has units (string labels need none); durability.nc places its fillet nodes: their
    positions are the mesh's and their fillet labels the mesh's fillet node sets."""
    from cranktrain.geometry.mesh import read_mesh

    files = sorted(out.rglob("*.nc"))
    assert {"dynamics.nc", "durability.nc"} <= {p.name for p in files}
    assert any(p.parent.name.startswith("durability-") for p in files)  # per-speed files
    history = re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ cranktrain " + re.escape(__version__))
    for path in files:
        ds = xr.load_dataset(path, engine="h5netcdf")
        assert ds.attrs.get("Conventions") == "CF-1.10", path.name
        assert history.fullmatch(ds.attrs.get("history", "")), (path.name, ds.attrs.get("history"))
        for name, var in ds.variables.items():
            if var.dtype.kind not in "USO":  # numbers, indices and flags; not string labels
                assert "units" in var.attrs, f"{path.name}: {name} has no units"
    dur = xr.load_dataset(out / "durability.nc", engine="h5netcdf")
    assert dur["speed"].attrs["units"] == "rad/s" and dur["speed_rpm"].attrs["units"] == "rpm"
    assert xr.load_dataset(out / "dynamics.nc")["crank_angle"].attrs["units"] == "deg"
    (mesh_file,) = (out / "cache").glob("mesh-*.msh")
    mesh = read_mesh(mesh_file)
    nodes = dur["fillet_node"].values
    for axis in "xyz":
        assert dur[axis].dims == ("fillet_node",) and dur[axis].attrs["units"] == "m"
    xyz = np.stack([dur[a].values for a in "xyz"], axis=1)
    np.testing.assert_array_equal(xyz, mesh.nodes[nodes])
    fillets = {k: v for k, v in mesh.node_sets.items() if k.startswith("fillet_")}
    assert set(nodes) == set(np.concatenate(list(fillets.values())).tolist())
    labels = dur["fillet"].values
    assert set(labels) == set(fillets)  # fillet_journal_1 ... fillet_pin_3
    for name, members in fillets.items():
        assert np.isin(nodes[labels == name], members).all(), name


@pytest.mark.skipif(
    find_chromium() is None, reason="chromium not installed (Debian package chromium)"
)
def test_three_cylinder_report_in_browser(three_cylinder_run):
    res = check_html(
        three_cylinder_run / "report.html",
        screenshot=ARTIFACTS / "report-three-cylinder.png",
        height=9000,
    )
    assert res.figures_total >= 22 and res.figures_ok == res.figures_total
    for caption in ("Cylinder pressure over crank angle.", "p-V diagram"):
        assert caption in res.dom
    # interactive: the crankpin and main-bearing polar diagrams, the Campbell diagram, the
    # order amplitudes and spectra over speed, the flexible dynamics over crank angle, the
    # safety factor over speed and on the fillets (a speed slider); plotly.js inline
    assert (res.interactive_ok, res.interactive_total) == (8, 8)
    assert res.plotly_plots == 8 and res.external_references == []
    assert "Safety factor on the fillets, developed" in res.dom
    html = (three_cylinder_run / "report.html").read_text()
    assert '<script src="http' not in html and html.count("plotly.js v") == 1


@pytest.mark.slow  # reruns from the cache stay in the default suite: tests/unit/test_cache_integrity.py
def test_changing_speeds_reuses_fe_stages(three_cylinder_run):
    out = three_cylinder_run
    assert main(["run", "three-cylinder", "-o", str(out), "-q", "--speeds", "1500:3500:1000"]) == 0
    stages = _stages(out)
    assert stages["mesh"]["cached"] and stages["modes"]["cached"] and stages["reduce"]["cached"]
    assert stages["rigid"]["cached"] and not stages["rigid_sweep"]["cached"]
    sweep = xr.load_dataset(out / "rigid_sweep.nc")
    np.testing.assert_allclose(sweep["speed"].values, np.array([1500, 2500, 3500]) * math.pi / 30)
    # the files in OUT are copies of the cache entries (identical bytes, the new sweep
    # included), never hard links: editing a published file cannot change the cache
    cached = {p.read_bytes(): p.stat().st_ino for p in (out / "cache").glob("*.*")}
    for name in ("modes.nc", "crankshaft.rbody.h5", "rigid_sweep.nc"):
        published = out / name
        assert published.read_bytes() in cached
        assert published.stat().st_ino != cached[published.read_bytes()]


def test_a_damaged_durability_speed_is_recomputed_and_the_stage_not_called_cached(
    three_cylinder_run, capsys
):
    out = three_cylinder_run
    args = ["run", "three-cylinder", "-o", str(out), "-q", "--speeds", "1500:3500:1000"]
    assert main(args) == 0  # these speeds computed (or cached by an earlier test)
    before = xr.load_dataset(out / "durability.nc")
    from cranktrain.study.sweep import speed_file

    (folder,) = {p.parent for p in (out / "cache").glob("durability-*/sweep-*.nc")}
    entry = speed_file(folder, "sweep", 2500 * math.pi / 30)
    entry.write_bytes(entry.read_bytes()[:-100])  # truncated
    capsys.readouterr()
    assert main(args) == 0
    assert not _stages(out)["durability"]["cached"]
    notices = [line for line in capsys.readouterr().err.splitlines() if "is damaged" in line]
    assert len(notices) == 1 and entry.name in notices[0]
    after = xr.load_dataset(out / "durability.nc")
    # recomputed in this process, not on a Dask worker: equal to round-off
    np.testing.assert_allclose(
        after["min_safety_factor"].values, before["min_safety_factor"].values, rtol=1e-12
    )


@pytest.mark.slow  # the end-to-end run stays in the default suite as the three-cylinder tests above; opposed-piston figures: tests/golden/test_opposed_example.py
def test_opposed_piston_run(tmp_path):
    out = tmp_path / "op"
    assert main(["run", "opposed-piston", "-o", str(out), "-q"]) == 0
    for name in ("opposed.nc", "opposed_sweep.nc", "design.nc", "report.html"):
        assert (out / name).stat().st_size > 0, name
    dur = xr.load_dataset(out / "durability.nc")
    _check_reduced_body(out, dur, 2 * math.pi)
    _check_conventions(out)
    # the example's [durability]: the S-N curve fitted to the bundled bending tests (as
    # `cranktrain sn-fit 42CrMoA-bending-tests.csv` prints it), stated in durability.nc
    assert dur.attrs["sn_curve_source"] == "tests"
    assert "42CrMoA-bending-tests.csv" in dur.attrs["sn_curve"]
    assert dur.attrs["sn_SD"] == pytest.approx(473.9e6, rel=2e-4)
    assert dur.attrs["sn_TS"] == pytest.approx(1.101, rel=1e-3)
    assert dur.attrs["fatigue_strength"] == pytest.approx(451.7e6, rel=2e-4)  # 90 %, 1e7
    assert dur.attrs["survival_probability"] == 0.9 and dur.attrs["cycles"] == 1e7
    assert dur.attrs["stress_measure"] == "signed-von-mises"
    assert "Fatigue assessment" in (out / "report.html").read_text()
    if find_chromium() is not None:
        res = check_html(
            out / "report.html", screenshot=ARTIFACTS / "report-opposed-piston.png", height=6000
        )
        assert res.figures_total >= 9 and res.figures_ok == res.figures_total
        assert res.interactive_total >= 1 and res.interactive_ok == res.interactive_total
        assert res.plotly_plots == res.interactive_total and res.external_references == []
        for caption in ("Cylinder pressure over crank angle.", "p-V diagram", "S-N curve fitted"):
            assert caption in res.dom


def test_bad_engine_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("layout = 'inline'\ncycle = 'four-stroke'\n")
    assert main(["run", str(bad), "-o", str(tmp_path / "out")]) == 2
    assert "cylinder" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_mesh_too_fine_for_the_machine_is_refused_before_assembly(tmp_path, capsys, monkeypatch):
    """The FE stages check the memory estimate of the mesh first (``cranktrain.flex.footprint``):
    one line naming the mesh and the figures, exit status 2, no assembly, no modes file."""
    import cranktrain.flex.assembly as assembly
    import cranktrain.flex.solvers as solvers

    def no_assembly(*args, **kwargs):
        raise AssertionError("assembled a mesh that was to be refused")

    monkeypatch.setattr(solvers, "available_memory", lambda: 1e6)
    monkeypatch.setattr(assembly, "assemble", no_assembly)
    out = tmp_path / "out"
    assert main(["run", "three-cylinder", "-o", str(out), "-q"]) == 2
    err = capsys.readouterr().err
    assert "crankshaft mesh of --fidelity draft has" in err and "GB are available" in err
    assert "Traceback" not in err
    assert not (out / "modes.nc").exists()
