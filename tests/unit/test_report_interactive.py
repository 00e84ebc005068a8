"""The report's interactive (plotly) figures: drawn from the same data as their PNGs, embedded
with plotly.js once and inline (the file opens offline), drawn in headless Chromium with the
PNG kept for print."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr

from cranktrain.report import interactive
from cranktrain.report.browser import (
    check_html,
    external_references,
    find_chromium,
    pdf_images,
    print_pdf,
)
from cranktrain.report.html import (
    Figure,
    InteractiveFigure,
    Section,
    figure_png,
    interactive_figures,
    render_report,
    write_report,
)

ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"


@pytest.fixture(scope="module")
def torsion(engine):
    from cranktrain.dynamics.torsion.analysis import engine_torsion_analysis

    speeds = np.linspace(1000.0, 4000.0, 13) * np.pi / 30
    return engine_torsion_analysis(engine, speeds, 4.0, max_order=12.0)


@pytest.fixture(scope="module")
def durability():
    """A small durability.nc-like sweep: five speeds, one of them resonant."""
    rpm = np.array([1500.0, 2000.0, 2500.0, 3000.0, 3500.0])
    return xr.Dataset(
        {
            "min_safety_factor": ("speed", np.array([2.31, 2.05, 1.62, 1.87, 1.95])),
            "critical_node": ("speed", np.array([101, 101, 230, 230, 101])),
            "resonant": ("speed", np.array([False, False, True, False, False])),
        },
        coords={"speed": rpm * np.pi / 30, "speed_rpm": ("speed", rpm)},
    )


def _closes(trace) -> None:
    assert trace.x[0] == trace.x[-1] and trace.y[0] == trace.y[-1]


def test_crankpin_polar_is_the_rod_force_closed(rigid):
    fig = interactive.crankpin_polar(rigid)
    trace, marks = fig.data
    c = rigid.sel(cylinder=1)
    ft, fr = c["crankpin_force_tangential"].values / 1e3, c["crankpin_force_radial"].values / 1e3
    n = ft.size
    assert len(trace.x) == n + 1
    np.testing.assert_array_equal(trace.x[:n], ft)
    np.testing.assert_array_equal(trace.y[:n], fr)
    _closes(trace)
    np.testing.assert_array_equal(trace.customdata[:n], rigid["crank_angle"].values)
    assert trace.customdata[-1] == 720.0  # the closing sample at the cycle's end
    # the crank-angle marks of the PNG: points of the curve, 0° first
    assert marks.text[0].startswith("0°") and len(marks.x) >= 2
    for px, py in zip(marks.x, marks.y, strict=True):
        assert np.any((ft == px) & (fr == py))
    assert fig.layout.yaxis.scaleanchor == "x"  # equal scales, as the PNG


def test_bearing_polar_is_the_bearing_forces_closed(rigid):
    from cranktrain.report.rigid_plots import coincident_groups

    fig = interactive.bearing_polar(rigid)
    fx = rigid["main_bearing_force_x"].values / 1e3
    fy = rigid["main_bearing_force_y"].values / 1e3
    groups = coincident_groups(fx, fy)
    assert len(fig.data) == len(groups) >= 2  # bearings 1 = 4 of the symmetric engine share one
    names = rigid["bearing"].values
    for trace, group in zip(fig.data, groups, strict=True):
        i = group[0]
        np.testing.assert_array_equal(trace.x[:-1], fx[i])
        np.testing.assert_array_equal(trace.y[:-1], fy[i])
        _closes(trace)
        assert trace.name == "bearing " + " = ".join(str(names[j]) for j in group)
    # every bearing is in one trace
    assert sorted(j for g in groups for j in g) == list(range(len(names)))


def test_campbell_is_the_orders_and_natural_frequencies(torsion):
    fig = interactive.campbell(torsion)
    rpm = torsion["speed_rpm"].values
    orders = torsion["order"].values
    by_name = {t.name: t for t in fig.data}
    by_order = {t.meta["order"]: t for t in fig.data if t.meta}
    assert sorted(by_order) == sorted(orders.tolist())
    for q, major in zip(orders, torsion["major_order"].values, strict=True):
        t = by_order[float(q)]
        assert t.name == (f"order {q:g} (major)" if major else "minor orders")
        np.testing.assert_array_equal(t.x, rpm)
        np.testing.assert_allclose(t.y, q * rpm / 60.0, rtol=1e-15)
    # the minor orders share one legend entry
    minor = [t for t in by_order.values() if t.name == "minor orders"]
    assert minor and sum(bool(t.showlegend) for t in minor) == 1
    f = torsion["natural_frequency"].values
    fmax = float(orders.max() * rpm.max() / 60.0)
    shown = [i for i in range(f.size) if 0 < f[i] < fmax]
    assert shown  # the engine's first modes lie under the highest order
    for i in shown:
        t = by_name[f"mode {i + 1}: {f[i]:.0f} Hz"]
        assert list(t.y) == [f[i], f[i]]
    crit = by_name["critical speed"]
    cs = torsion["critical_speed"].values * 30 / np.pi
    mode_i, order_i = np.nonzero(np.isfinite(cs))
    np.testing.assert_array_equal(crit.x, cs[mode_i, order_i])
    np.testing.assert_array_equal(crit.y, f[mode_i])


def test_order_amplitudes_are_the_forced_response(torsion):
    fig = interactive.order_amplitudes(torsion)
    mass = torsion["mass"].values[0]
    amp = torsion["twist_amplitude"].sel(mass=mass)
    *orders, synthesis = fig.data
    assert len(orders) == min(8, torsion.sizes["order"])
    for t in orders:
        q = float(t.name.split()[-1])
        np.testing.assert_array_equal(t.x, torsion["speed_rpm"].values)
        np.testing.assert_array_equal(t.y, 1e3 * amp.sel(order=q).values)
    assert synthesis.name == "synthesis"
    np.testing.assert_array_equal(
        synthesis.y, 1e3 * torsion["twist_synthesis_peak"].sel(mass=mass).values
    )


def test_order_spectrum_is_the_twist_at_the_nearest_speeds(torsion):
    fig = interactive.order_spectrum(torsion, [1480.0, 4000.0])
    mass = torsion["mass"].values[0]
    assert [t.name for t in fig.data] == ["1500 rpm", "4000 rpm"]
    for t, k in zip(fig.data, (2, 12), strict=True):  # 1000:4000:250 rpm
        np.testing.assert_array_equal(t.x, torsion["order"].values)
        want = torsion["twist_amplitude"].sel(mass=mass).isel(speed=k)
        assert t.name == f"{float(want['speed_rpm']):.0f} rpm"
        np.testing.assert_array_equal(t.y, 1e3 * want.values)


def test_safety_factor_over_speed_is_durability_min_safety_factor(durability):
    fig = interactive.safety_factor_over_speed(durability, required=1.8)
    sf, resonant, required = fig.data
    np.testing.assert_array_equal(sf.x, durability["speed_rpm"].values)
    np.testing.assert_array_equal(sf.y, durability["min_safety_factor"].values)
    np.testing.assert_array_equal(sf.customdata, durability["critical_node"].values)
    assert list(resonant.x) == [2500.0] and list(resonant.y) == [1.62]
    assert list(required.y) == [1.8, 1.8]
    # without a criterion and resonances: the one curve
    (only,) = interactive.safety_factor_over_speed(durability.drop_vars("resonant")).data
    np.testing.assert_array_equal(only.y, durability["min_safety_factor"].values)


def test_flexible_dynamics_is_dynamics_nc_over_one_closed_cycle():
    """A dynamics.nc-like steady state on the 2-deg grid 0..718: each panel's curve is its
    variable in display units (arcmin, kN, MPa), closed at 720 deg (the first sample again),
    on the 0-720 axis in 180-deg steps with cylinder 1's TDC marks at 0, 360 and 720."""
    a = np.arange(0.0, 720.0, 2.0)
    t = np.radians(a)
    bearings = [1, 2, 3, 4]
    force = np.stack([(5e3 + 1e3 * b) * (1.5 + np.cos(t / 2 + b)) for b in bearings], axis=1)
    ds = xr.Dataset(
        {
            "free_end_twist": ("crank_angle", 1e-3 * np.sin(1.5 * t)),
            "main_bearing_force": (("crank_angle", "bearing"), force),
            "hot_spot_von_mises": ("crank_angle", 80e6 + 40e6 * np.sin(t / 2)),
        },
        coords={"crank_angle": a, "bearing": bearings},
    )
    fig = interactive.flexible_dynamics(ds, 720.0, title="t")
    twist, *forces, vm = fig.data
    closed_a = np.append(a, 720.0)
    for trace in fig.data:
        np.testing.assert_array_equal(trace.x, closed_a)
    np.testing.assert_allclose(twist.y, np.append(np.degrees(1e-3 * np.sin(1.5 * t)), 0.0) * 60)
    assert [tr.name for tr in forces] == [f"bearing {b}" for b in bearings]
    for k, trace in enumerate(forces):
        np.testing.assert_allclose(trace.y, np.append(force[:, k], force[0, k]) / 1e3)
    np.testing.assert_allclose(vm.y[[0, -1]], 80.0)  # closed: 80 MPa at 0 and 720 deg
    np.testing.assert_allclose(vm.y[:-1], ds["hot_spot_von_mises"].values / 1e6)
    assert [twist.yaxis, forces[0].yaxis, vm.yaxis] == ["y", "y2", "y3"]  # three panels
    assert list(fig.layout.xaxis3.range) == [0.0, 720.0] and fig.layout.xaxis3.dtick == 180.0
    assert sorted(sh.x0 for sh in fig.layout.shapes) == [
        0.0,
        0.0,
        0.0,
        360.0,
        360.0,
        360.0,
        720.0,
        720.0,
        720.0,
    ]


def _array(value) -> np.ndarray:
    """A plotly JSON array: a list, or a typed array ``{"dtype": "f8", "bdata": base64}``."""
    if isinstance(value, dict):
        return np.frombuffer(base64.b64decode(value["bdata"]), dtype=value["dtype"])
    return np.asarray(value)


def _png(title: str) -> bytes:
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.plot([0, 1], [0, 1])
    ax.set_title(title)
    return figure_png(fig, dpi=60)


def _all_interactive(rigid, torsion, durability) -> list[InteractiveFigure]:
    figs = [
        interactive.crankpin_polar(rigid),
        interactive.bearing_polar(rigid),
        interactive.campbell(torsion),
        interactive.order_amplitudes(torsion),
        interactive.order_spectrum(torsion, [1500.0, 2500.0]),
        interactive.safety_factor_over_speed(durability, 1.8),
    ]
    return [InteractiveFigure(_png(f"fig {k}"), f"caption {k}", f) for k, f in enumerate(figs)]


def test_report_with_interactive_figures_is_one_offline_file(tmp_path, rigid, torsion, durability):
    figs = _all_interactive(rigid, torsion, durability)
    sections = [Section("A", [], [], [*figs[:3], Figure(_png("static"), "static")])]
    sections.append(Section("B", [], [], figs[3:]))
    assert interactive_figures(sections) == 6
    html = write_report(tmp_path / "report.html", "Offline", [], sections).read_text()
    assert '<script src="http' not in html and "<script src=" not in html
    assert not external_references(html) and "<link" not in html
    # plotly.js inline exactly once, each figure's data beside its static PNG
    assert html.count("plotly.js v") == 1
    assert html.count('class="plotly-spec"') == 6
    body = html.split("</head>", 1)[1]  # after plotly.js
    assert "plotly.js v" not in body
    assert body.count('class="static"') == 6 and body.count('src="data:image/png;base64,') == 7
    assert "@media print" in html
    # the embedded JSON is the figure: parse one back
    spec = re.search(
        r'<script type="application/json" class="plotly-spec" data-target="plot-2-3">(.*?)</script>',
        html,
        re.S,
    )
    data = json.loads(spec.group(1))["data"][0]  # the third of section 2: safety factor
    assert data["name"] == "minimum safety factor"
    np.testing.assert_array_equal(_array(data["y"]), durability["min_safety_factor"].values)
    np.testing.assert_array_equal(_array(data["x"]), durability["speed_rpm"].values)
    # a report without interactive figures does not carry plotly.js
    plain = render_report("Plain", [], [Section("C", [], [], [Figure(_png("x"), "x")])])
    assert "plotly.js v" not in plain and len(plain) < 50_000


@pytest.mark.skipif(
    find_chromium() is None, reason="chromium not installed (Debian package chromium)"
)
def test_interactive_figures_draw_in_browser(tmp_path, rigid, torsion, durability):
    figs = _all_interactive(rigid, torsion, durability)
    sections = [
        Section("Interactive", [], [], [*figs, Figure(_png("static"), "static")]),
    ]
    path = write_report(tmp_path / "report.html", "Interactive", [], sections)
    res = check_html(path)
    assert (res.interactive_ok, res.interactive_total) == (6, 6)
    assert (res.figures_ok, res.figures_total) == (7, 7)
    assert res.plotly_plots == 6  # .js-plotly-plot elements with their .main-svg
    assert res.external_references == []
    # printed: the static PNGs, one per figure (plotly's SVGs hidden by @media print)
    pdf = print_pdf(path, ARTIFACTS / "report-interactive-print.pdf")
    assert pdf_images(pdf) == 7
