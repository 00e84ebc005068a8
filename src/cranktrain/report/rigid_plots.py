"""Plots of a rigid crank-train Dataset (:func:`cranktrain.core.rigid.rigid_analysis`).

Each function draws on a new matplotlib figure (no pyplot: no global state, works headless) and
returns it; :func:`write_rigid_plots` saves the standard set as PNG files.  Units are converted for
display only (mm, kN, bar, rpm).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cranktrain.report.crank_angle import closed, crank_angle_axis, cycle_degrees, cylinder_1_tdc
from cranktrain.report.plain_text import plain_text

__all__ = [
    "bearing_polar_plot",
    "coincident_groups",
    "crankpin_polar_plot",
    "forces_plot",
    "kinematics_plot",
    "report_figures",
    "sweep_figures",
    "sweep_plot",
    "torque_plot",
    "write_rigid_plots",
]


def _figure(**kw):
    from matplotlib.figure import Figure

    return Figure(**kw)


def _one_speed(ds):
    if "speed" in ds.dims:
        return ds.isel(speed=-1)
    return ds


def _rpm(ds) -> float:
    return float(ds["speed"]) * 30.0 / np.pi


def _cyl_dim(ds) -> str:
    return "cylinder" if "cylinder" in ds["gas_force"].dims else "piston"


def _cycle(ds) -> float:
    return cycle_degrees(ds["crank_angle"].values, ds.attrs.get("cycle"))


def _angle_ticks(ax, ds, label_tdc: bool = True):
    tdc = cylinder_1_tdc(ds.attrs.get("cylinder_1_firing_tdc_deg", 0.0), _cycle(ds))
    crank_angle_axis(ax, _cycle(ds), tdc=tdc, label_tdc=label_tdc)


def _over_cycle(ds, values):
    """Crank angles and `values` over the whole cycle, 0 to 720 (360) deg: the periodic grid
    closed with its first sample."""
    return closed(ds["crank_angle"].values, np.asarray(values), cycle_deg=_cycle(ds))


#: Bearings whose load curves differ by less than this share of the largest load draw one
#: curve with one legend entry ("bearing 1 = 4").
COINCIDENT_RTOL = 1e-3


def kinematics_plot(ds, cylinder: int = 1):
    """Piston position, velocity, acceleration and rod angle of one cylinder over the cycle."""
    ds = _one_speed(ds)
    dim = _cyl_dim(ds)
    c = ds.sel({dim: cylinder})
    fig = _figure(figsize=(8, 8), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    rows = [
        ("piston_position", 1e3, "position [mm]"),
        ("piston_velocity", 1.0, "velocity [m/s]"),
        ("piston_acceleration", 1e-3, "acceleration [km/s²]"),
        ("rod_angle", 180.0 / np.pi, "rod angle [deg]"),
    ]
    for k, (ax, (name, scale, label)) in enumerate(zip(axes, rows, strict=True)):
        ax.plot(*_over_cycle(ds, c[name].values * scale), color="C0", lw=1.4)
        ax.set_ylabel(label)
        _angle_ticks(ax, ds, label_tdc=k == 0)
    axes[-1].set_xlabel("crank angle [deg] (throw 1 from top)")
    fig.suptitle(
        f"Piston kinematics, {dim} {cylinder}, {_rpm(ds):.0f} rpm (down the bore positive)"
    )
    return fig


def forces_plot(ds, cylinder: int = 1):
    """Gas, inertia, rod and side forces and the crankpin force components of one cylinder."""
    ds = _one_speed(ds)
    dim = _cyl_dim(ds)
    c = ds.sel({dim: cylinder})
    fig = _figure(figsize=(8, 7.5), layout="constrained")
    top, mid, bot = fig.subplots(3, 1, sharex=True)

    def line(ax, values, **kw):
        ax.plot(*_over_cycle(ds, np.asarray(values) / 1e3), **kw)

    line(top, c["gas_force"], label="gas", color="C3")
    line(top, c["inertia_force"], label="reciprocating inertia", color="C0")
    line(top, c["gas_force"] + c["inertia_force"], label="sum", color="k", lw=0.9)
    top.set_ylabel("along the bore [kN]")
    line(mid, c["rod_force"], label="rod (compression +)", color="C2")
    line(mid, c["side_force"], label="side thrust (major side +)", color="C1")
    line(mid, c["piston_pin_force"], label="piston pin |F|", color="C4", lw=0.9)
    mid.set_ylabel("[kN]")
    line(bot, c["crankpin_force_tangential"], label="crankpin tangential", color="C5")
    line(bot, c["crankpin_force_radial"], label="crankpin radial (outward +)", color="C9")
    bot.set_ylabel("[kN]")
    bot.set_xlabel("crank angle [deg] (throw 1 from top)")
    for ax in (top, mid, bot):
        _angle_ticks(ax, ds, label_tdc=ax is top)
        ax.legend(fontsize=8, loc="upper right")
    fig.suptitle(f"Forces, {dim} {cylinder}, {_rpm(ds):.0f} rpm")
    return fig


def torque_plot(ds):
    """Cylinder torques, total torque and mean torque over the cycle."""
    ds = _one_speed(ds)
    fig = _figure(figsize=(8, 4.8), layout="constrained")
    ax = fig.add_subplot()
    for k, cyl in enumerate(ds["cylinder"].values):
        ax.plot(
            *_over_cycle(ds, ds["cylinder_torque"].isel(cylinder=k).values),
            lw=0.9,
            color=f"C{k}",
            label=f"cylinder {cyl}",
        )
    ax.plot(*_over_cycle(ds, ds["torque"].values), color="k", lw=1.6, label="total")
    ax.plot(
        *_over_cycle(ds, ds["inertia_torque"].values),
        color="0.5",
        lw=0.9,
        ls="--",
        label="inertia only",
    )
    mean = float(ds["mean_torque"])
    ax.axhline(mean, color="C3", lw=1.2, label=f"mean {mean:.1f} N m")
    ax.set_xlabel("crank angle [deg] (throw 1 from top)")
    ax.set_ylabel("torque [N m] (direction of rotation +)")
    _angle_ticks(ax, ds)
    ax.legend(fontsize=8, ncol=3, loc="upper right")
    ax.set_title(
        f"Crank torque, {_rpm(ds):.0f} rpm; IMEP {float(ds['imep']) / 1e5:.2f} bar; "
        f"speed irregularity {float(ds['speed_irregularity']):.4f}"
    )
    return fig


def crankpin_polar_plot(ds, cylinder: int = 1):
    """Polar load diagram of the crankpin: the rod's force in the crank-fixed frame.

    The curve is closed (the cycle's first sample repeated at its end); crank angles are marked
    every 180 deg (four-stroke) or 90 deg (two-stroke), labels pushed outward from the middle
    of the diagram, and marks closer than a few per cent of the diagram share one label.
    """
    ds = _one_speed(ds)
    dim = _cyl_dim(ds)
    c = ds.sel({dim: cylinder})
    ft = c["crankpin_force_tangential"].values / 1e3
    fr = c["crankpin_force_radial"].values / 1e3
    ang = ds["crank_angle"].values
    fig = _figure(figsize=(6.4, 6.4), layout="constrained")
    ax = fig.add_subplot()
    _, x, y = closed(ang, ft, fr)
    ax.plot(x, y, color="C0", lw=1.2)
    for (px, py), text in _angle_labels(ang, ft, fr, _cycle(ds)):
        ax.plot(px, py, "o", color="C3", ms=4)
        centre = np.array([0.5 * (ft.max() + ft.min()), 0.5 * (fr.max() + fr.min())])
        d = np.array([px, py]) - centre
        d = d / np.hypot(*d) if np.hypot(*d) > 0 else np.array([0.0, 1.0])
        ax.annotate(
            text,
            (px, py),
            fontsize=8,
            xytext=tuple(10.0 * d),
            textcoords="offset points",
            ha="left" if d[0] > 0.3 else "right" if d[0] < -0.3 else "center",
            va="bottom" if d[1] > 0.3 else "top" if d[1] < -0.3 else "center",
        )
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("tangential force [kN] (direction of rotation +)")
    ax.set_ylabel("radial force [kN] (outward +)")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.set_title(f"Crankpin polar load diagram, {dim} {cylinder}, {_rpm(ds):.0f} rpm")
    return fig


def _angle_labels(ang, x, y, cycle_deg: float, min_gap: float = 0.06):
    """``((x, y), "180°, 540°")`` for the crank angles to mark on a polar diagram: every 180 deg
    of a 720-deg cycle (90 deg of a 360-deg one); a mark within `min_gap` of the diagram's size
    of an earlier one joins that one's label instead of overprinting it."""
    step = 180.0 if cycle_deg > 360.0 else 90.0
    size = max(float(np.ptp(x)), float(np.ptp(y)), 1e-12)
    out: list[list] = []
    for target in np.arange(0.0, cycle_deg - 1e-9, step):
        i = int(np.argmin(np.abs((ang - target + cycle_deg / 2) % cycle_deg - cycle_deg / 2)))
        p = (float(x[i]), float(y[i]))
        for item in out:
            if np.hypot(p[0] - item[0][0], p[1] - item[0][1]) < min_gap * size:
                item[1].append(ang[i])
                break
        else:
            out.append([p, [ang[i]]])
    return [(p, ", ".join(f"{a:.0f}°" for a in angles)) for p, angles in out]


def coincident_groups(fx, fy, rtol: float = COINCIDENT_RTOL) -> list[list[int]]:
    """Indices of the bearings grouped by coinciding load curves (first index of each group
    first): two polar curves coincide when one is the other shifted along the cycle (the
    symmetric bearings of an engine carry the same load at other crank angles) to within
    `rtol` times the largest load."""
    fx, fy = np.asarray(fx, dtype=float), np.asarray(fy, dtype=float)
    tol = rtol * max(float(np.max(np.hypot(fx, fy), initial=0.0)), 1e-300)
    groups: list[list[int]] = []
    for k in range(fx.shape[0]):
        for g in groups:
            i = g[0]
            shifts = np.arange(fx.shape[1])
            idx = (np.arange(fx.shape[1])[None, :] - shifts[:, None]) % fx.shape[1]
            gap = np.hypot(fx[k][None, :] - fx[i][idx], fy[k][None, :] - fy[i][idx]).max(axis=1)
            if gap.min() <= tol:
                g.append(k)
                break
        else:
            groups.append([k])
    return groups


def bearing_polar_plot(ds):
    """Main-bearing loads in the block frame (force of the crankshaft on each bearing).

    Bearings whose curves coincide (:func:`coincident_groups`, bearings 1 and 4 of a symmetric
    three-cylinder engine) draw one curve with one legend entry, "bearing 1 = 4"."""
    ds = _one_speed(ds)
    fig = _figure(figsize=(6.4, 6.4), layout="constrained")
    ax = fig.add_subplot()
    fx = ds["main_bearing_force_x"].values / 1e3
    fy = ds["main_bearing_force_y"].values / 1e3
    names = ds["bearing"].values
    for k, group in enumerate(coincident_groups(fx, fy)):
        i = group[0]
        _, x, y = closed(ds["crank_angle"].values, fx[i], fy[i])
        ax.plot(
            x, y, lw=1.0, color=f"C{k}", label="bearing " + " = ".join(str(names[j]) for j in group)
        )
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0, color="k", lw=0.6)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [kN]")
    ax.set_ylabel("y [kN] (up)")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize=8)
    ax.set_title(f"Main-bearing loads (block frame), {_rpm(ds):.0f} rpm")
    return fig


def sweep_plot(ds):
    """Mean torque (and IMEP), peak main-bearing loads, free forces and moments over speed."""
    rpm = ds["speed_rpm"].values
    fig = _figure(figsize=(8, 9.5), layout="constrained")
    a1, a2, a3, a4 = fig.subplots(4, 1, sharex=True)
    mean = ds["mean_torque"].values
    a1.plot(rpm, mean, color="C0", marker=".")
    a1.set_ylabel("mean torque [N m]")
    ratio = float(np.mean(ds["imep"].values / mean)) / 1e5 if np.all(mean != 0) else None
    if ratio and np.isfinite(ratio):
        sec = a1.secondary_yaxis("right", functions=(lambda t: t * ratio, lambda b: b / ratio))
        sec.set_ylabel("IMEP [bar]")
    peak = ds["main_bearing_force"].max("crank_angle")
    for k, b in enumerate(ds["bearing"].values):
        a2.plot(
            rpm,
            peak.isel(bearing=k) / 1e3,
            color=f"C{k}",
            ls=("-", "--", ":", "-.")[k % 4],
            lw=1.4,
            label=f"bearing {b}",
        )
    a2.set_ylabel("peak main-bearing\nload [kN]")
    a2.legend(fontsize=8, ncol=4)
    for q, style in ((1.0, "-"), (2.0, "--")):
        if q in ds["order"].values:
            a3.plot(
                rpm,
                ds["free_force_amplitude"].sel(order=q),
                color="C1",
                ls=style,
                label=f"order {q:g}",
            )
            a4.plot(
                rpm,
                ds["free_moment_amplitude"].sel(order=q),
                color="C2",
                ls=style,
                label=f"order {q:g}",
            )
    a3.set_ylabel("free force [N]")
    low = [q for q in (1.0, 2.0) if q in ds["order"].values]
    if low and float(ds["free_force_amplitude"].sel(order=low).max()) < 1e-6:
        a3.set_ylim(-0.05, 1.0)
        a3.text(
            0.5,
            0.5,
            "first and second orders balanced (< 1e-6 N)",
            transform=a3.transAxes,
            ha="center",
            va="center",
            fontsize=9,
        )
    a4.set_ylabel("free moment [N m]")
    a4.set_xlabel("speed [rpm]")
    for ax in (a1, a2, a3, a4):
        ax.grid(True, lw=0.4, alpha=0.6)
    a3.legend(fontsize=8)
    a4.legend(fontsize=8)
    fig.suptitle("Rigid crank train over speed")
    return fig


def report_figures(ds) -> list:
    """``(figure, caption, plot function)`` for one speed (the last one of a sweep); the
    function says which figure it is (the report pairs the polar ones with interactive
    versions)."""
    one = _one_speed(ds)
    plots = [
        (kinematics_plot, "Piston kinematics of cylinder 1 (exact, with pin offset)."),
        (forces_plot, "Gas, inertia, rod, side and crankpin forces of cylinder 1."),
        (torque_plot, "Cylinder torques, total and mean crank torque."),
        (
            crankpin_polar_plot,
            "Polar load diagram of crankpin 1 (force of the rod, crank-fixed frame).",
        ),
        (bearing_polar_plot, "Main-bearing loads in the block frame."),
    ]
    return [(plot(one), caption, plot) for plot, caption in plots]


def sweep_figures(ds) -> list:
    """``(figure, caption)`` pairs for a speed sweep."""
    if "speed" not in ds.dims:
        return []
    return [
        (sweep_plot(ds), "Mean torque, IMEP, peak main-bearing loads and free moments over speed.")
    ]


def write_rigid_plots(ds, directory) -> list[Path]:
    """Write the standard PNGs (kinematics, forces, torque, crankpin polar diagram, bearing loads;
    plus the speed sweep when ``ds`` has a ``speed`` dimension) to `directory`; returns the paths."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    names = ["kinematics", "forces", "torque", "crankpin_polar", "bearing_polar"]
    figs = [fig for fig, *_ in report_figures(ds)]
    if "speed" in ds.dims and ds.sizes["speed"] > 1:
        names.append("speed_sweep")
        figs.append(sweep_plot(ds))
    paths = []
    for name, fig in zip(names, figs, strict=True):
        path = directory / f"rigid_{name}.png"
        plain_text(fig).savefig(path, dpi=120)
        paths.append(path)
    return paths
