"""The report's safety-factor contour on the fillets (cranktrain.report.fillet_contour): the
developed coordinates are the angle about each node's own pin or journal axis (nodes placed at
known angles on the bundled three-cylinder crankshaft's pins and journals), and the interactive
figure holds one frame per sweep speed whose colours and hover values are durability.nc's
``fillet_safety_factor`` at that speed; in headless Chromium its slider changes the colours."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import xarray as xr

from cranktrain.report.fillet_contour import (
    developed_coordinates,
    fillet_contour,
    fillet_contour_png,
    fillet_rings,
)

RPM = np.array([3000.0, 1000.0, 2000.0])  # not sorted: the frames are in increasing speed
ANGLES = np.arange(0.0, 360.0, 30.0)  # [deg] around each fillet
REQUIRED = 1.5


@pytest.fixture(scope="module")
def sweep(engine):
    """Fillet nodes at ANGLES around every pin and journal of the engine's crankshaft, 1 mm
    outside either end (the webs), 2 mm beyond the pin or journal radius; random safety
    factors over RPM, one node without a damaging cycle, two of degenerate elements."""
    shaft = engine.crankshaft
    x, y, z, label, truth = [], [], [], [], []
    parts = [(f"fillet_pin_{t.index + 1}", t.center, t.throw_angle, t) for t in shaft.throws]
    parts += [(f"fillet_journal_{j.index + 1}", (0.0, 0.0), 0.0, j) for j in shaft.journals]
    for name, (cx, cy), psi, part in parts:
        r = part.diameter / 2 + 2e-3
        for end in (part.z_start - 1e-3, part.z_end + 1e-3):
            for phi in ANGLES:
                a = psi + math.radians(phi)
                x.append(cx + r * math.sin(a))
                y.append(cy + r * math.cos(a))
                z.append(end)
                label.append(name)
                truth.append(phi)
    n, s = len(x), RPM.size
    rng = np.random.default_rng(7)
    sf = np.exp(rng.uniform(np.log(1.6), np.log(40.0), size=(s, n))).astype(np.float32)
    sf[:, 4] = np.inf
    spurious = np.zeros(n, np.int8)
    spurious[[9, 20]] = 1
    crit = np.argmin(np.where(spurious, np.inf, sf), axis=1)
    nodes = 1000 + np.arange(n)
    ds = xr.Dataset(
        {
            "fillet_safety_factor": (("speed", "fillet_node"), sf),
            "min_safety_factor": ("speed", sf[np.arange(s), crit].astype(float)),
            "critical_node": ("speed", nodes[crit]),
        },
        coords={
            "speed": RPM * math.pi / 30,
            "speed_rpm": ("speed", RPM),
            "fillet_node": nodes,
            "fillet": ("fillet_node", np.array(label)),
            "fillet_spurious": ("fillet_node", spurious),
            "x": ("fillet_node", np.array(x)),
            "y": ("fillet_node", np.array(y)),
            "z": ("fillet_node", np.array(z)),
        },
        attrs={"min_safety_factor_required": REQUIRED},
    )
    return ds, np.array(truth)


def test_developed_coordinates_are_the_angle_about_each_fillets_own_axis(sweep, engine):
    ds, truth = sweep
    angle, axial = developed_coordinates(ds, engine.crankshaft)
    # 0 deg: pins on their outer side (away from the crank axis), journals at +y
    wrapped = (angle - truth + 180.0) % 360.0 - 180.0
    np.testing.assert_allclose(wrapped, 0.0, atol=1e-9)
    np.testing.assert_allclose(axial, 1e3 * ds["z"].values, rtol=1e-15)
    # one axis tick per fillet ring: both ends of every pin and journal
    rings = fillet_rings(ds, engine.crankshaft, axial)
    shaft = engine.crankshaft
    assert len(rings) == 2 * (len(shaft.throws) + len(shaft.journals))
    ends = sorted(1e3 * (p.z_start - 1e-3) for p in (*shaft.throws, *shaft.journals))
    ends += [1e3 * (p.z_end + 1e-3) for p in (*shaft.throws, *shaft.journals)]
    np.testing.assert_allclose([z for _, z in rings], sorted(ends), atol=1e-9)


def test_one_frame_per_speed_holds_the_safety_factors(sweep, engine):
    ds, _ = sweep
    fig = fillet_contour(ds, engine.crankshaft, REQUIRED)
    clip = 3 * REQUIRED  # the safety_factor.vtu clip value
    order = np.argsort(RPM)
    assert [f.name for f in fig.frames] == [f"{r:.0f} rpm" for r in RPM[order]]
    steps = fig.layout.sliders[0].steps
    assert [list(s.args[0]) for s in steps] == [[f.name] for f in fig.frames]
    # the slider starts at the critical speed (smallest minimum), with its data shown
    k_crit = int(np.argmin(ds["min_safety_factor"].values))
    assert steps[fig.layout.sliders[0].active].label == f"{RPM[k_crit]:.0f} rpm"
    names = [t.name for t in fig.data[:-1]]
    labels = ds["fillet"].values
    nodes = ds["fillet_node"].values
    angle, axial = developed_coordinates(ds, engine.crankshaft)
    for frame, k in zip(fig.frames, order, strict=True):
        sf = ds["fillet_safety_factor"].values[k]
        for name, trace in zip(names, frame.data, strict=False):
            rows = labels == f"fillet_{name}"
            shown = np.where(np.isfinite(sf[rows]), sf[rows], clip)
            np.testing.assert_array_equal(trace.marker.color, np.minimum(shown, clip))
            hover = np.asarray(trace.customdata)
            np.testing.assert_array_equal(
                hover[:, 0], np.where(np.isfinite(sf[rows]), sf[rows], -1)
            )
            np.testing.assert_array_equal(hover[:, 1], nodes[rows])
        star = frame.data[-1]
        at = nodes == int(ds["critical_node"].values[k])
        np.testing.assert_array_equal(star.x, angle[at])
        np.testing.assert_array_equal(star.y, axial[at])
    shown = {int(k): f for f, k in zip(fig.frames, order, strict=True)}[k_crit]
    for trace, update in zip(fig.data, shown.data, strict=True):
        np.testing.assert_array_equal(
            np.asarray(trace.marker.color if trace.name != "critical node" else trace.x),
            np.asarray(update.marker.color if trace.name != "critical node" else update.x),
        )
    assert fig.layout.coloraxis.cmax == clip
    assert fig.layout.coloraxis.cmin == pytest.approx(float(ds["min_safety_factor"].min()))
    # the degenerate elements' nodes are crosses
    for name, trace in zip(names, fig.data, strict=False):
        rows = labels == f"fillet_{name}"
        crosses = np.asarray(trace.marker.symbol) != "circle"
        np.testing.assert_array_equal(crosses, ds["fillet_spurious"].values[rows] == 1)


def test_print_figure_is_the_critical_speed(sweep, engine):
    ds, _ = sweep
    k = int(np.argmin(ds["min_safety_factor"].values))
    fig = fillet_contour_png(ds, engine.crankshaft, k, REQUIRED)
    ax = fig.axes[0]
    points = ax.collections[0]  # the nodes not set aside, coloured by the clipped factor
    sf = ds["fillet_safety_factor"].values[k]
    kept = ds["fillet_spurious"].values == 0
    shown = np.minimum(np.where(np.isfinite(sf), sf, 3 * REQUIRED), 3 * REQUIRED)
    np.testing.assert_array_equal(points.get_array(), shown[kept])
    assert f"{RPM[k]:.0f} rpm" in ax.get_title()


def test_slider_changes_the_colours_in_the_browser(sweep, engine, tmp_path):
    """The report's page passes the frames to plotly.js: animating to another speed's frame
    (what the slider does) shows that frame's colours."""
    from cranktrain.report.browser import check_html, find_chromium
    from cranktrain.report.html import InteractiveFigure, Section, figure_png, write_report

    if find_chromium() is None:
        pytest.skip("chromium not installed (Debian package chromium)")
    ds, _ = sweep
    k = int(np.argmin(ds["min_safety_factor"].values))
    fig = fillet_contour(ds, engine.crankshaft, REQUIRED)
    last = next(f for f in fig.frames if f.name != f"{RPM[k]:.0f} rpm")  # not the one shown
    trace = 0
    i = int(
        np.argmax(np.abs(np.asarray(last.data[trace].marker.color) - fig.data[trace].marker.color))
    )
    png = figure_png(fillet_contour_png(ds, engine.crankshaft, k, REQUIRED))
    section = Section("Durability", figures=[InteractiveFigure(png, "contour", fig)])
    path = write_report(tmp_path / "report.html", "t", [], [section])
    probe = f"""<script>
var wait = setInterval(function () {{
  if (!document.body.hasAttribute("data-interactive")) return;
  clearInterval(wait);
  var gd = document.querySelector(".js-plotly-plot");
  var before = gd._fullData[{trace}].marker.color[{i}];
  Plotly.animate(gd, ["{last.name}"], {{mode: "immediate", frame: {{duration: 0, redraw: true}},
      transition: {{duration: 0}}}}).then(function () {{
    document.body.setAttribute("data-probe", before + " " + gd._fullData[{trace}].marker.color[{i}]);
  }});
}}, 50);
</script></body>"""
    path.write_text(path.read_text().replace("</body>", probe))
    res = check_html(path)
    assert (res.interactive_ok, res.interactive_total) == (1, 1)
    before, after = (float(v) for v in re.search(r'data-probe="([^"]+)"', res.dom).group(1).split())
    assert before == pytest.approx(float(fig.data[trace].marker.color[i]))
    assert after == pytest.approx(float(last.data[trace].marker.color[i]))
    assert before != after
