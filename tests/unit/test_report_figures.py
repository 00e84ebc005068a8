"""The report's figures show the data they are drawn from: closed polar curves, labels that do
not overprint, one legend entry for coinciding bearing curves, the shared crank-angle axis and
a magnitude axis from zero (issue "A report and result files an engineer can hand on").

Each test reads the plotted data back from the matplotlib objects and compares it with the
Dataset it was drawn from; no pixels."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import xarray as xr
from matplotlib.text import Annotation

from cranktrain.report import dynamics_plots, opposed_plots, rigid_plots
from cranktrain.report.crank_angle import TDC_GID, crank_angle_axis
from cranktrain.spec import load_engine


@pytest.fixture(scope="module")
def opposed():
    from cranktrain.core.opposed.analysis import opposed_analysis

    e = load_engine("opposed-piston")
    return opposed_analysis(e, e.operating.rated_speed, n=360)


def _tdc_marks(ax) -> list[float]:
    return sorted(float(line.get_xdata()[0]) for line in ax.lines if line.get_gid() == TDC_GID)


def _data_lines(ax):
    return [line for line in ax.lines if line.get_gid() != TDC_GID]


def test_crankpin_polar_curve_is_closed_and_is_the_crankpin_force(rigid):
    ax = rigid_plots.crankpin_polar_plot(rigid).axes[0]
    x, y = (np.asarray(v) for v in ax.lines[0].get_data())
    c = rigid.sel(cylinder=1)
    ft = c["crankpin_force_tangential"].values / 1e3
    fr = c["crankpin_force_radial"].values / 1e3
    assert np.hypot(ft[-1] - ft[0], fr[-1] - fr[0]) > 1.0  # the gap the open curve left [kN]
    np.testing.assert_allclose([x[-1], y[-1]], [x[0], y[0]], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(x[:-1], ft)
    np.testing.assert_array_equal(y[:-1], fr)


def test_crankpin_polar_angle_labels_do_not_overprint(rigid):
    ax = rigid_plots.crankpin_polar_plot(rigid).axes[0]
    labels = [t for t in ax.texts if isinstance(t, Annotation)]
    c = rigid.sel(cylinder=1)
    ft = c["crankpin_force_tangential"].values / 1e3
    fr = c["crankpin_force_radial"].values / 1e3
    size = max(np.ptp(ft), np.ptp(fr))
    # every 180 deg of the four-stroke cycle is labelled once, near ones share a label
    shown = [a for t in labels for a in t.get_text().split(", ")]
    assert sorted(shown, key=lambda s: float(s[:-1])) == ["0°", "180°", "360°", "540°"]
    assert len(labels) <= 4
    points = [t.xy for t in labels]
    for p, q in itertools.combinations(points, 2):
        assert math.dist(p, q) >= 0.06 * size
    # each label sits at the force of its (first) crank angle, its text offset from the point
    ang = rigid["crank_angle"].values
    for t in labels:
        i = int(np.argmin(np.abs(ang - float(t.get_text().split(", ")[0][:-1]))))
        assert t.xy == pytest.approx((ft[i], fr[i]))
        assert np.hypot(*t.xyann) >= 5.0  # points away from the marker


def test_bearing_polar_merges_coinciding_curves_in_the_legend(rigid):
    ax = rigid_plots.bearing_polar_plot(rigid).axes[0]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "bearing 1 = 4",
        "bearing 2 = 3",
    ]
    fx, fy = rigid["main_bearing_force_x"].values / 1e3, rigid["main_bearing_force_y"].values / 1e3
    lines = [line for line in ax.lines if line.get_label().startswith("bearing")]
    assert len(lines) == 2
    for line, b in zip(lines, (0, 1), strict=True):
        x, y = (np.asarray(v) for v in line.get_data())
        np.testing.assert_array_equal(x[:-1], fx[b])
        np.testing.assert_array_equal(y[:-1], fy[b])
        assert (x[-1], y[-1]) == (x[0], y[0])  # closed
    # bearing 4 carries bearing 1's load at other crank angles: the same curve, not the same
    # history
    gap = [
        np.max(np.hypot(fx[3] - np.roll(fx[0], s), fy[3] - np.roll(fy[0], s)))
        for s in range(fx.shape[1])
    ]
    assert gap[0] > 1.0 and min(gap) < 1e-9


def test_bearing_polar_keeps_curves_that_differ_apart(rigid):
    ds = rigid.copy(deep=True)
    ds["main_bearing_force_x"][3] = ds["main_bearing_force_x"][3] * 1.02  # 2 %: visibly apart
    ax = rigid_plots.bearing_polar_plot(ds).axes[0]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "bearing 1",
        "bearing 2 = 3",
        "bearing 4",
    ]


def _assert_cycle_axis(ax, cycle: float, tdc) -> None:
    step = 180.0 if cycle > 360 else 90.0
    assert ax.get_xlim() == (0.0, cycle)
    np.testing.assert_array_equal(ax.get_xticks(), np.arange(0.0, cycle + 1, step))
    assert _tdc_marks(ax) == list(tdc)


def _assert_closed_over_cycle(ax, cycle: float) -> None:
    for line in _data_lines(ax):
        x, y = (np.asarray(v, dtype=float) for v in line.get_data())
        if x.size <= 2:  # a mean line
            continue
        assert x[0] == 0.0 and x[-1] == cycle and y[-1] == y[0]


def test_rigid_crank_angle_plots_share_the_cycle_axis(rigid):
    for fig in (
        rigid_plots.kinematics_plot(rigid),
        rigid_plots.forces_plot(rigid),
        rigid_plots.torque_plot(rigid),
    ):
        for ax in fig.axes:
            _assert_cycle_axis(ax, 720.0, [0.0, 360.0, 720.0])
            _assert_closed_over_cycle(ax, 720.0)
    ax = rigid_plots.torque_plot(rigid).axes[0]
    x, y = (np.asarray(v) for v in _data_lines(ax)[3].get_data())  # total torque
    np.testing.assert_array_equal(x[:-1], rigid["crank_angle"].values)
    np.testing.assert_array_equal(y[:-1], rigid["torque"].values)


def test_a_tilted_cylinder_1_marks_its_own_top_dead_centres():
    """The v8's cylinder 1 sits 45 deg left of vertical: it fires at crank angle -45 deg, so
    its TDC marks are at 315 and 675 deg, in the rigid plots as in the flexible ones."""
    from cranktrain.core.rigid import rigid_analysis
    from cranktrain.report.flex_sections import engine_tdc
    from cranktrain.spec import load_engine

    v8 = load_engine("v8")
    assert engine_tdc(v8) == pytest.approx((315.0, 675.0))
    assert engine_tdc(load_engine("three-cylinder")) is None  # the default marks, 0 and 360
    ds = rigid_analysis(v8, 5600 * np.pi / 30, resolution=4.0)
    for ax in rigid_plots.torque_plot(ds).axes:
        assert _tdc_marks(ax) == pytest.approx([315.0, 675.0])


def _flexible_dataset(n: int = 180, cycle: float = 720.0, shift: int = 37) -> xr.Dataset:
    """A small stand-in for the flexible-dynamics Dataset: one cycle, the angles in the order a
    steady state wrapped into the cycle leaves them (not starting at 0)."""
    a = np.roll(np.arange(n) * cycle / n, -shift)
    r = np.radians(a)
    return xr.Dataset(
        {
            "free_end_twist": ("crank_angle", 1e-3 * np.sin(3 * r)),
            "hot_spot_von_mises": ("crank_angle", 1e8 * (1.2 + np.cos(r))),
            "main_bearing_force": (("bearing", "crank_angle"), 1e4 * (1 + np.sin([r, 2 * r]) ** 2)),
            "crankpin_force_radial": (("cylinder", "crank_angle"), 1e4 * np.cos([r, r + 2])),
            "crankpin_force_tangential": (("cylinder", "crank_angle"), 1e4 * np.sin([r, r + 2])),
        },
        coords={"crank_angle": a, "bearing": [1, 2], "cylinder": [1, 2]},
    )


def test_flexible_dynamics_and_hot_spot_plots_share_the_cycle_axis():
    from cranktrain.report.flex_sections import dynamics_figure, hot_spot_history_figure

    ds = _flexible_dataset()
    order = np.argsort(ds["crank_angle"].values)
    figs = [
        dynamics_figure(ds, 720.0),
        dynamics_plots.crankpin_force_plot(ds),
        dynamics_plots.free_end_twist_plot(ds),
        dynamics_plots.hot_spot_stress_plot(ds),
    ]
    for fig in figs:
        for ax in fig.axes:
            _assert_cycle_axis(ax, 720.0, [0.0, 360.0, 720.0])
            _assert_closed_over_cycle(ax, 720.0)
    # the stress panel draws the Dataset's stress in angle order, closed at 720 deg
    x, y = (np.asarray(v) for v in figs[0].axes[2].lines[0].get_data())
    np.testing.assert_array_equal(x[:-1], ds["crank_angle"].values[order])
    np.testing.assert_allclose(y[:-1], ds["hot_spot_von_mises"].values[order] / 1e6)
    # the durability sweep's critical-node history, per speed
    sweep = xr.Dataset(
        {
            "hot_spot_von_mises": (("speed", "crank_angle"), np.stack([np.sin(np.arange(8))] * 2)),
            "critical_node": ("speed", [5, 6]),
            "speed_rpm": ("speed", [1000.0, 2000.0]),
        },
        coords={"crank_angle": np.arange(8) * 45.0},
    )
    ax = hot_spot_history_figure(sweep, 1, 360.0).axes[0]
    _assert_cycle_axis(ax, 360.0, [0.0, 360.0])
    _assert_closed_over_cycle(ax, 360.0)


def test_crank_angle_axis_over_several_cycles_keeps_multiples_of_180():
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    crank_angle_axis(ax, 720.0, span=(0.0, 2880.0))
    ticks = ax.get_xticks()
    assert len(ticks) <= 11 and np.all(ticks % 180 == 0)
    assert _tdc_marks(ax) == [0.0, 360.0, 720.0, 1080.0, 1440.0, 1800.0, 2160.0, 2520.0, 2880.0]


def test_opposed_piston_plots_share_the_two_stroke_axis(opposed):
    fig = opposed_plots.bearing_force_plot(opposed, tdc=(0.0,))
    for ax in fig.axes:
        _assert_cycle_axis(ax, 360.0, [0.0])
        _assert_closed_over_cycle(ax, 360.0)


def test_opposed_block_resultant_axis_starts_at_zero(opposed):
    ax = opposed_plots.bearing_force_plot(opposed).axes[2]
    y = np.asarray(_data_lines(ax)[0].get_ydata())
    b = opposed["block_force"].isel(speed=0).values / 1e3
    np.testing.assert_allclose(y[:-1], np.hypot(b[0], b[1]))
    assert np.ptp(y) < 1e-2 * y.max()  # nearly constant: balanced inertia forces
    lo, hi = ax.get_ylim()
    assert lo == 0.0 and y.max() <= hi <= 1.1 * y.max()  # the variation is not blown up
    assert opposed_plots.resultant_limits(np.zeros(4)) == (0.0, 1.0)


def test_pressure_and_pv_plots_draw_each_operating_point(engine):
    from cranktrain.core.pressure import cylinder_volume, source_pressure
    from cranktrain.report.pressure_plots import pressure_plot, pv_plot

    cyl = engine.cylinders[0]
    alpha = engine.cycle_angle * np.arange(720) / 720
    volume = cylinder_volume(cyl, alpha) * 1e6
    ax = pressure_plot(engine).axes[0]
    lin, log = pv_plot(engine).axes
    _assert_cycle_axis(ax, 720.0, [0.0, 360.0, 720.0])
    labels = [f"{op.speed * 30 / math.pi:.0f} rpm" for op in engine.pressure]
    assert labels == ["1400 rpm", "2600 rpm", "3800 rpm"]
    for a in (ax, lin):
        assert [t.get_text() for t in a.get_legend().get_texts()] == labels
    for k, op in enumerate(engine.pressure):
        p = source_pressure(engine, cyl, op.source, alpha) / 1e5
        x, y = (np.asarray(v) for v in _data_lines(ax)[k].get_data())
        np.testing.assert_allclose(x, np.append(np.degrees(alpha), 720.0))
        np.testing.assert_allclose(y, np.append(p, p[0]))
        for a in (lin, log):
            v, pv = (np.asarray(w) for w in a.lines[k].get_data())
            np.testing.assert_allclose(v, np.append(volume, volume[0]))
            np.testing.assert_allclose(pv, np.append(p, p[0]))
    # the volume runs between the clearance volume and clearance + swept volume
    assert volume.min() == pytest.approx(cyl.clearance_volume * 1e6, rel=1e-9)
    assert log.get_xscale() == "log" and log.get_yscale() == "log"


def test_sn_plot_of_an_engine_with_fatigue_tests_shows_the_test_points(engine):
    from cranktrain.durability.fatigue_data import read_fatigue_tests
    from cranktrain.report.fatigue_plots import engine_sn_plot

    assert engine_sn_plot(engine) is None  # the three-cylinder's curve is an FKM estimate
    op = load_engine("opposed-piston")
    ax = engine_sn_plot(op).axes[0]
    tests = read_fatigue_tests(op.section("durability").sn_curve.tests)
    failed = tests.failed
    points = {line.get_label(): line for line in ax.lines}
    n, s = (np.asarray(v) for v in points["failure"].get_data())
    np.testing.assert_array_equal(n, tests.cycles[failed])
    np.testing.assert_allclose(s, tests.amplitude[failed] / 1e6)
    n, s = (np.asarray(v) for v in points["run-out"].get_data())
    np.testing.assert_array_equal(n, tests.cycles[~failed])
    assert failed.sum() > 10 and (~failed).sum() >= 1
    assert any(label.startswith("P_s = 90%") for label in points)


def test_a_time_history_shorter_or_longer_than_a_cycle_is_not_closed():
    """A time integration's unwrapped angle (0.05 or 3 cycles): drawn as computed, never
    wrapped or closed back to its first sample."""
    for n, stop in ((19, 36.0), (541, 2160.0)):
        a = np.linspace(0.0, stop, n)
        ds = xr.Dataset(
            {"free_end_twist": ("crank_angle", 1e-3 * np.sin(np.radians(a)))},
            coords={"crank_angle": a},
        )
        ds.attrs["cycle"] = "four-stroke"
        ax = dynamics_plots.free_end_twist_plot(ds).axes[0]
        x, y = (np.asarray(v) for v in _data_lines(ax)[0].get_data())
        np.testing.assert_array_equal(x, a)
        np.testing.assert_allclose(y, ds["free_end_twist"].values * 1e3)
        assert ax.get_xlim() == (0.0, stop)
    assert np.all(ax.get_xticks() % 180 == 0) and _tdc_marks(ax)[-1] == 2160.0


def test_mode_shape_pictures_cover_every_elastic_mode(box_mesh, tmp_path):
    import types

    from cranktrain.report.mode_plots import plot_mode_shapes

    mesh = box_mesh
    n = len(mesh.nodes)
    rng = np.random.default_rng(1)
    modes = types.SimpleNamespace(
        shapes=rng.normal(size=(3 * n, 9)),
        frequencies=np.r_[np.zeros(6), 500.0, 900.0, 1400.0],
        mode_type=["rigid-body"] * 6 + ["bending", "torsion", "bending"],
        elastic=lambda: np.arange(6, 9),
    )
    paths = plot_mode_shapes(mesh, modes, tmp_path)
    assert [p.name for p in paths] == ["mode_07.png", "mode_08.png", "mode_09.png"]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in paths)
    assert len(plot_mode_shapes(mesh, modes, tmp_path / "two", count=2)) == 2


@pytest.fixture(scope="module")
def torsion_ds():
    from cranktrain.dynamics.torsion.analysis import engine_torsion_analysis
    from cranktrain.spec import load_engine

    engine = load_engine("three-cylinder")
    return engine_torsion_analysis(engine, np.array([1500, 2500, 3800]) * math.pi / 30, 4.0)


def test_excitation_bars_are_the_cylinder_torque_harmonics(torsion_ds):
    from cranktrain.report.torsion_plots import excitation_plot

    fig = excitation_plot(torsion_ds, [2500])
    bars = fig.axes[0].patches
    expected = torsion_ds["cylinder_excitation_amplitude"].isel(cylinder=0, speed=1).values
    np.testing.assert_allclose([b.get_height() for b in bars], expected)
    np.testing.assert_allclose([b.get_x() + b.get_width() / 2 for b in bars], torsion_ds["order"])


def test_damping_power_lines_sum_the_orders(torsion_ds):
    from cranktrain.report.torsion_plots import damping_power_plot

    fig = damping_power_plot(torsion_ds)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    power = torsion_ds["link_power"].sum("order")
    dissipating = [str(k) for k in torsion_ds["link"].values if np.any(power.sel(link=k) > 0)]
    assert dissipating and set(dissipating) <= set(lines)
    for name in dissipating:
        np.testing.assert_allclose(lines[name].get_ydata(), power.sel(link=name).values)
        np.testing.assert_allclose(lines[name].get_xdata(), torsion_ds["speed_rpm"].values)


def test_fillet_safety_factor_figure_takes_each_fillets_minimum_without_spurious_nodes():
    from cranktrain.report.flex_sections import fillet_minima, fillet_safety_factor_figure

    sf = np.array([[3.0, 2.0, 5.0, 4.0], [2.5, 0.5, 6.0, 3.5]])  # (speed, fillet_node)
    ds = xr.Dataset(
        {"fillet_safety_factor": (("speed", "fillet_node"), sf)},
        coords={
            "speed_rpm": ("speed", [1000.0, 2000.0]),
            "fillet": (
                "fillet_node",
                ["fillet_pin_1", "fillet_pin_1", "fillet_journal_1", "fillet_journal_1"],
            ),
            "fillet_spurious": ("fillet_node", [0, 1, 0, 0]),  # node 2 on a degenerate element
        },
    )
    minima = fillet_minima(ds)
    np.testing.assert_array_equal(minima.sel(fillet="fillet_pin_1").values, [3.0, 2.5])
    np.testing.assert_array_equal(minima.sel(fillet="fillet_journal_1").values, [4.0, 3.5])
    fig = fillet_safety_factor_figure(ds, 1.5)
    lines = {ln.get_label(): ln.get_ydata() for ln in fig.axes[0].get_lines()}
    np.testing.assert_array_equal(lines["pin_1"], [3.0, 2.5])
    np.testing.assert_array_equal(lines["journal_1"], [4.0, 3.5])
