"""Interactive (plotly) versions of the report's exploratory figures.

Each function builds a :class:`plotly.graph_objects.Figure` from the same Dataset, and in the
same display units (kN, Hz, mrad, rpm), as its matplotlib counterpart in the ``*_plots``
modules; the report embeds both (:class:`cranktrain.report.html.InteractiveFigure`): the
plotly figure on screen, with zoom, hover values and series toggles in the legend, and the
PNG for print and for a browser without JavaScript.

- :func:`crankpin_polar` and :func:`bearing_polar`: polar load diagrams of the rigid crank
  train (:func:`~cranktrain.report.rigid_plots.crankpin_polar_plot`,
  :func:`~cranktrain.report.rigid_plots.bearing_polar_plot`);
- :func:`campbell`, :func:`order_amplitudes` and :func:`order_spectrum`: the torsional analysis
  (:mod:`cranktrain.report.torsion_plots`);
- :func:`safety_factor_over_speed`: the durability sweep (durability.nc's ``min_safety_factor``);
- :func:`flexible_dynamics`: the flexible crank train over crank angle (dynamics.nc,
  :func:`~cranktrain.report.flex_sections.dynamics_figure`).
"""

from __future__ import annotations

import numpy as np

from cranktrain.report.crank_angle import closed, one_cycle

__all__ = [
    "bearing_polar",
    "campbell",
    "crankpin_polar",
    "flexible_dynamics",
    "order_amplitudes",
    "order_spectrum",
    "safety_factor_over_speed",
]

#: The matplotlib default colour cycle, so a trace has its PNG curve's colour.
COLOURS = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)


def _go():
    import plotly.graph_objects as go

    return go


def _layout(fig, title: str, xaxis: str, yaxis: str, *, width=680, height=460, **kw):
    kw.setdefault("hovermode", "closest")
    fig.update_layout(
        title={"text": title, "font": {"size": 14}},
        width=width,
        height=height,
        margin={"l": 60, "r": 20, "t": 50, "b": 50},
        template="plotly_white",
        legend={"font": {"size": 10}},
        **kw,
    )
    fig.update_xaxes(title_text=xaxis, showline=True, linecolor="#444", mirror=True)
    fig.update_yaxes(title_text=yaxis, showline=True, linecolor="#444", mirror=True)
    return fig


def crankpin_polar(ds, cylinder: int = 1):
    """Polar load diagram of a crankpin: the rod's force in the crank-fixed frame [kN],
    tangential (x) against radial (y), closed over the cycle, with the PNG's crank-angle marks
    (every 180 deg of a four-stroke) as a second, toggleable trace; hover gives the angle."""
    from cranktrain.report.rigid_plots import _angle_labels, _cycle, _cyl_dim, _one_speed, _rpm

    go = _go()
    ds = _one_speed(ds)
    dim = _cyl_dim(ds)
    c = ds.sel({dim: cylinder})
    ang, x, y = closed(
        ds["crank_angle"].values,
        c["crankpin_force_tangential"].values / 1e3,
        c["crankpin_force_radial"].values / 1e3,
        cycle_deg=_cycle(ds),
    )
    marks = _angle_labels(ds["crank_angle"].values, x[:-1], y[:-1], _cycle(ds))
    fig = go.Figure(
        go.Scatter(
            x=x,
            y=y,
            customdata=ang,
            mode="lines",
            name=f"crankpin {cylinder}",
            line={"color": COLOURS[0], "width": 1.5},
            hovertemplate="crank angle %{customdata:.0f}°<br>tangential %{x:.2f} kN"
            "<br>radial %{y:.2f} kN<extra></extra>",
        )
    )
    fig.add_trace(
        go.Scatter(
            x=[p[0] for p, _ in marks],
            y=[p[1] for p, _ in marks],
            text=[t for _, t in marks],
            mode="markers+text",
            textposition="top right",
            textfont={"size": 9},
            name="crank angle marks",
            marker={"color": COLOURS[3], "size": 6},
            hovertemplate="%{text}<extra></extra>",
        )
    )
    _polar_axes(fig)
    return _layout(
        fig,
        f"Crankpin polar load diagram, {dim} {cylinder}, {_rpm(ds):.0f} rpm",
        "tangential force [kN] (direction of rotation +)",
        "radial force [kN] (outward +)",
        width=600,
        height=600,
    )


def bearing_polar(ds):
    """Main-bearing loads in the block frame [kN], one closed trace per bearing; bearings whose
    curves coincide (:func:`~cranktrain.report.rigid_plots.coincident_groups`) share one trace
    named "bearing 1 = 4", as in the PNG."""
    from cranktrain.report.rigid_plots import _cycle, _one_speed, _rpm, coincident_groups

    go = _go()
    ds = _one_speed(ds)
    fx = ds["main_bearing_force_x"].values / 1e3
    fy = ds["main_bearing_force_y"].values / 1e3
    names = ds["bearing"].values
    fig = go.Figure()
    for k, group in enumerate(coincident_groups(fx, fy)):
        i = group[0]
        ang, x, y = closed(ds["crank_angle"].values, fx[i], fy[i], cycle_deg=_cycle(ds))
        name = "bearing " + " = ".join(str(names[j]) for j in group)
        fig.add_trace(
            go.Scatter(
                x=x,
                y=y,
                customdata=ang,
                mode="lines",
                name=name,
                line={"color": COLOURS[k % len(COLOURS)], "width": 1.3},
                hovertemplate=name + "<br>crank angle %{customdata:.0f}°<br>x %{x:.2f} kN"
                "<br>y %{y:.2f} kN<extra></extra>",
            )
        )
    _polar_axes(fig)
    return _layout(
        fig,
        f"Main-bearing loads (block frame), {_rpm(ds):.0f} rpm",
        "x [kN]",
        "y [kN] (up)",
        width=600,
        height=600,
    )


def _polar_axes(fig) -> None:
    """Equal scales on both axes and the zero lines drawn, as the PNG's polar diagrams."""
    fig.update_yaxes(scaleanchor="x", scaleratio=1, zeroline=True, zerolinecolor="#222")
    fig.update_xaxes(zeroline=True, zerolinecolor="#222")


def campbell(ds):
    """Campbell diagram: engine-order lines (major orders red), natural frequencies and the
    critical speeds [rpm, Hz] of the torsional analysis Dataset `ds`."""
    go = _go()
    rpm = ds["speed_rpm"].values
    orders = ds["order"].values
    major = ds["major_order"].values.astype(bool)
    fmax = float(np.nanmax(orders) * rpm.max() / 60.0)
    fig = go.Figure()
    first_minor = True
    for q, is_major in zip(orders, major, strict=True):
        # each major order its own legend entry; the minor ones toggle together
        fig.add_trace(
            go.Scatter(
                x=rpm,
                y=q * rpm / 60.0,
                mode="lines",
                name=f"order {q:g} (major)" if is_major else "minor orders",
                legendgroup=None if is_major else "minor",
                showlegend=bool(is_major or first_minor),
                meta={"order": float(q)},
                line={
                    "color": "#d62728" if is_major else "#999",
                    "width": 1.6 if is_major else 0.8,
                },
                hovertemplate=f"order {q:g}<br>%{{x:.0f}} rpm, %{{y:.1f}} Hz<extra></extra>",
            )
        )
        first_minor = first_minor and bool(is_major)
    f = ds["natural_frequency"].values
    for i in np.nonzero((f > 0) & (f < fmax))[0]:
        fig.add_trace(
            go.Scatter(
                x=[rpm[0], rpm[-1]],
                y=[f[i], f[i]],
                mode="lines",
                name=f"mode {i + 1}: {f[i]:.0f} Hz",
                line={"color": COLOURS[0], "width": 1.3},
                hovertemplate=f"mode {i + 1}: {f[i]:.1f} Hz<extra></extra>",
            )
        )
    crit = ds["critical_speed"].values * 30 / np.pi
    mode_i, order_i = np.nonzero(np.isfinite(crit))
    fig.add_trace(
        go.Scatter(
            x=crit[mode_i, order_i],
            y=f[mode_i],
            customdata=np.stack([mode_i + 1, orders[order_i]], axis=1),
            mode="markers",
            name="critical speed",
            marker={"symbol": "circle-open", "color": "black", "size": 8},
            hovertemplate="critical speed %{x:.0f} rpm<br>mode %{customdata[0]:.0f} "
            "(%{y:.1f} Hz), order %{customdata[1]:g}<extra></extra>",
        )
    )
    fig.update_xaxes(range=[float(rpm[0]), float(rpm[-1])])
    fig.update_yaxes(range=[0.0, fmax])
    return _layout(
        fig,
        "Campbell diagram (red: major orders)",
        "engine speed [rpm]",
        "frequency [Hz]",
        width=760,
        height=520,
    )


def order_amplitudes(ds, mass=None, *, n_orders: int = 8):
    """Forced response over speed: one inertia's twist amplitude [mrad] of the `n_orders`
    largest orders and the synthesis of all orders (default inertia: the first, the free end),
    as :func:`~cranktrain.report.torsion_plots.order_amplitude_plot`."""
    go = _go()
    mass = ds["mass"].values[0] if mass is None else mass
    amp = ds["twist_amplitude"].sel(mass=mass)
    top = np.argsort(-amp.max("speed").values)[:n_orders]
    rpm = ds["speed_rpm"].values
    fig = go.Figure()
    for n, iq in enumerate(sorted(top)):
        q = float(ds["order"].values[iq])
        fig.add_trace(
            go.Scatter(
                x=rpm,
                y=1e3 * amp.values[:, iq],
                mode="lines",
                name=f"order {q:g}",
                line={"color": COLOURS[n % len(COLOURS)]},
                hovertemplate=f"order {q:g}<br>%{{x:.0f}} rpm<br>%{{y:.4g}} mrad<extra></extra>",
            )
        )
    fig.add_trace(
        go.Scatter(
            x=rpm,
            y=1e3 * ds["twist_synthesis_peak"].sel(mass=mass).values,
            mode="lines",
            name="synthesis",
            line={"color": "black", "width": 2.5},
            hovertemplate="synthesis<br>%{x:.0f} rpm<br>%{y:.4g} mrad<extra></extra>",
        )
    )
    reference = ds.attrs.get("twist_reference", "reference")
    return _layout(
        fig,
        "Order amplitudes",
        "engine speed [rpm]",
        f"twist of {mass} rel. to {reference} [mrad]",
        hovermode="x unified",
    )


def order_spectrum(ds, speeds_rpm, mass=None):
    """Order spectra of one inertia's twist [mrad] at the analysed speeds closest to
    `speeds_rpm`, one bar trace per speed (grouped; toggle speeds in the legend)."""
    go = _go()
    mass = ds["mass"].values[0] if mass is None else mass
    orders = ds["order"].values
    rpm_all = ds["speed_rpm"].values
    fig = go.Figure()
    for n, rpm in enumerate(speeds_rpm):
        i = int(np.argmin(np.abs(rpm_all - rpm)))
        fig.add_trace(
            go.Bar(
                x=orders,
                y=1e3 * ds["twist_amplitude"].sel(mass=mass).values[i],
                name=f"{rpm_all[i]:.0f} rpm",
                marker={"color": COLOURS[n % len(COLOURS)]},
                hovertemplate=f"{rpm_all[i]:.0f} rpm<br>order %{{x:g}}<br>%{{y:.4g}} mrad"
                "<extra></extra>",
            )
        )
    return _layout(
        fig,
        f"{mass} twist spectrum",
        "engine order",
        "twist amplitude [mrad]",
        barmode="group",
    )


def safety_factor_over_speed(ds, required: float | None = None):
    """Minimum fatigue safety factor over speed of the durability sweep `ds`
    (``min_safety_factor``), the resonant speeds marked and the required factor drawn;
    hover gives the critical node."""
    go = _go()
    rpm = ds["speed_rpm"].values
    sf = ds["min_safety_factor"].values
    node = ds["critical_node"].values if "critical_node" in ds else np.full(rpm.size, -1)
    fig = go.Figure(
        go.Scatter(
            x=rpm,
            y=sf,
            customdata=node,
            mode="lines+markers",
            name="minimum safety factor",
            line={"color": COLOURS[0]},
            hovertemplate="%{x:.0f} rpm<br>safety factor %{y:.3f}<br>critical node "
            "%{customdata}<extra></extra>",
        )
    )
    resonant = ds["resonant"].values.astype(bool) if "resonant" in ds else np.zeros(rpm.size, bool)
    if resonant.any():
        fig.add_trace(
            go.Scatter(
                x=rpm[resonant],
                y=sf[resonant],
                mode="markers",
                name="resonant (one mode dominates)",
                marker={"symbol": "square-open", "color": "red", "size": 12},
                hovertemplate="resonant at %{x:.0f} rpm<extra></extra>",
            )
        )
    if required:
        fig.add_trace(
            go.Scatter(
                x=[float(rpm.min()), float(rpm.max())],
                y=[required, required],
                mode="lines",
                name="required",
                line={"color": "black", "dash": "dash", "width": 1},
                hovertemplate=f"required {required:g}<extra></extra>",
            )
        )
    return _layout(
        fig, "Fatigue safety factor over speed", "speed [rpm]", "minimum safety factor [-]"
    )


def flexible_dynamics(ds, cycle_deg: float, *, tdc=None, title: str = ""):
    """Free-end twist [arcmin], main-bearing forces [kN] (one trace per bearing) and hot-spot
    von Mises stress [MPa] over one engine cycle of `ds` (dynamics.nc), three panels sharing
    the crank-angle axis (0-720 deg in 180-deg steps, 0-360 in 90 for a two-stroke) with the
    TDC marks `tdc` [deg] (default cylinder 1's, every 360 deg), as the PNG."""
    from plotly.subplots import make_subplots

    go = _go()
    a = ds["crank_angle"].values
    fig = make_subplots(rows=3, cols=1, shared_xaxes=True, vertical_spacing=0.05)
    th, twist, whole = one_cycle(a, ds["free_end_twist"].values, cycle_deg=cycle_deg)
    hover = "crank angle %{x:.1f}°<br>%{y:.4g} "
    fig.add_trace(
        go.Scatter(
            x=th,
            y=np.degrees(twist) * 60,
            name="free-end twist",
            line={"color": COLOURS[0]},
            hovertemplate=hover + "arcmin<extra>free-end twist</extra>",
        ),
        row=1,
        col=1,
    )
    for n, b in enumerate(ds["bearing"].values):
        th, f, _ = one_cycle(a, ds["main_bearing_force"].sel(bearing=b).values, cycle_deg=cycle_deg)
        fig.add_trace(
            go.Scatter(
                x=th,
                y=f / 1e3,
                name=f"bearing {b}",
                line={"color": COLOURS[n % len(COLOURS)]},
                hovertemplate=hover + f"kN<extra>bearing {b}</extra>",
            ),
            row=2,
            col=1,
        )
    th, vm, _ = one_cycle(a, ds["hot_spot_von_mises"].values, cycle_deg=cycle_deg)
    fig.add_trace(
        go.Scatter(
            x=th,
            y=vm / 1e6,
            name="hot-spot von Mises",
            line={"color": COLOURS[3]},
            hovertemplate=hover + "MPa<extra>hot-spot von Mises</extra>",
        ),
        row=3,
        col=1,
    )
    step = 180.0 if cycle_deg > 360.0 else 90.0
    lo, hi = (0.0, cycle_deg) if whole else (float(th[0]), float(th[-1]))
    marks = np.arange(np.ceil(lo / 360.0 - 1e-9) * 360.0, hi + 1e-9, 360.0) if tdc is None else tdc
    for x in marks:
        fig.add_vline(x=float(x), line={"color": "#595959", "width": 1, "dash": "dot"})
    _layout(fig, title, "", "", width=680, height=720, hovermode="x unified")
    fig.update_xaxes(range=[lo, hi], dtick=step, tick0=0.0)
    fig.update_xaxes(title_text="crank angle [deg] (throw 1 from top)", row=3, col=1)
    for row, label in (
        (1, "free-end twist [arcmin]"),
        (2, "main-bearing force [kN]"),
        (3, "hot-spot von Mises [MPa]"),
    ):
        fig.update_yaxes(title_text=label, row=row, col=1)
    return fig
