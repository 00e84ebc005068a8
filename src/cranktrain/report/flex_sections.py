"""Report sections of the flexible-crankshaft stages of ``cranktrain run``: modes and reduction,
flexible dynamics at rated speed, durability over speed (split from :mod:`job_report`)."""

from __future__ import annotations

import math

import numpy as np

from cranktrain.report.crank_angle import crank_angle_axis, cylinder_1_tdc, one_cycle
from cranktrain.report.html import Figure, InteractiveFigure, Section, Table, figure_png

_RPM = 30.0 / np.pi


#: Largest number of elastic mode shapes pictured in the report (all at draft).
MODE_PICTURES = 12


def section_modes(ctx) -> Section | None:
    ds = ctx.results.get("modes")
    if ds is None:
        return None
    import tempfile

    from cranktrain.report.mode_plots import plot_mode_shapes

    rows = tuple(
        (str(int(m)), f"{float(f):.1f}", str(t), *tuple(f"{x:.2f}" for x in ef))
        for m, f, t, ef in zip(
            ds["mode"].values,
            ds["frequency"].values,
            ds["mode_type"].values,
            ds["energy_fraction"].values,
            strict=True,
        )
    )
    header = ("mode", "frequency [Hz]", "type", *(f"energy {m}" for m in ds["motion"].values))
    with tempfile.TemporaryDirectory() as tmp:
        # every elastic mode of the analysis, up to MODE_PICTURES
        paths = plot_mode_shapes(
            ctx.objects["mesh"], ctx.objects["modes"], tmp, count=MODE_PICTURES
        )
        figs = [Figure(p.read_bytes(), f"Mode shape {p.stem.split('_')[-1]}") for p in paths]
    para = [
        f"Free-free modes of the crankshaft: {ds.attrs.get('mesh_nodes', '?')} nodes, "
        f"{ds.attrs.get('mesh_cells', '?')} tet10 cells, mass {float(ds.attrs['mass']):.3f} kg "
        f"(material {ctx.engine.materials['crankshaft'].name}). Mode shapes for ParaView in modes.vtu."
    ]
    tables = [Table(header, rows, "Natural frequencies and kinetic-energy shares")]
    body = ctx.objects.get("reduced_body")
    if body is not None:
        elastic = [f for f in body.frequencies if f > 1.0][:8]
        fe = ds["frequency"].values[ds["mode_type"].values != "rigid-body"]
        tables.append(reduction_check_table(fe, np.asarray(elastic)))
        tables.append(
            Table(
                (
                    "interfaces",
                    "reduced coordinates",
                    "fixed-interface modes",
                    "first free-free frequencies [Hz]",
                ),
                (
                    (
                        str(len(body.interfaces)),
                        str(body.stiffness.shape[0]),
                        str(len(body.fixed_interface_frequencies)),
                        ", ".join(f"{f:.0f}" for f in elastic),
                    ),
                ),
                "Craig-Bampton reduced body (crankshaft.rbody.h5)",
            )
        )
    return Section("Crankshaft modes and reduction", para, tables, figs)


def reduction_check_table(fe, reduced) -> Table:
    """The first elastic free-free frequencies of the FE model (`fe`, Hz) beside the reduced
    body's (`reduced`, Hz) and their difference [%] (positive: the reduced body is stiffer)."""
    n = min(len(fe), len(reduced))
    rows = tuple(
        (str(k + 1), f"{fe[k]:.1f}", f"{reduced[k]:.1f}", f"{100 * (reduced[k] / fe[k] - 1):+.2f}")
        for k in range(n)
    )
    return Table(
        ("elastic mode", "FE model [Hz]", "reduced body [Hz]", "difference [%]"),
        rows,
        "Free-free frequencies: FE model against the reduced body the dynamics run on",
    )


def engine_tdc(engine):
    """The TDC marks of the crank-angle axes of `engine`'s report [deg]: cylinder 1's, every
    360 deg from its firing TDC (None, the default marks from 0, for an upright cylinder 1;
    :func:`~cranktrain.report.crank_angle.cylinder_1_tdc`); for an opposed-piston engine the
    inner piston's of cylinder 1, at crank angle ψ + γ of that piston."""
    if engine.layout != "opposed-piston":
        return cylinder_1_tdc(
            math.degrees(engine.cylinders[0].firing_angle), math.degrees(engine.cycle_angle)
        )
    p = engine.cylinders[0].pistons[0]
    return (math.degrees(p.throw_angle + p.axis_angle) % 360.0,)


def dynamics_figure(ds, cycle_deg: float, *, tdc=None, title: str = ""):
    """Free-end twist, main-bearing forces and hot-spot von Mises stress over one cycle."""
    from matplotlib.figure import Figure as MplFigure

    a = ds["crank_angle"].values
    fig = MplFigure(figsize=(6.4, 7.0), layout="constrained")
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    th, twist, whole = one_cycle(a, ds["free_end_twist"].values, cycle_deg=cycle_deg)
    ax1.plot(th, np.degrees(twist) * 60)
    ax1.set_ylabel("free-end twist [arcmin]")
    for b in ds["bearing"].values:
        th, f, _ = one_cycle(a, ds["main_bearing_force"].sel(bearing=b).values, cycle_deg=cycle_deg)
        ax2.plot(th, f / 1e3, label=f"bearing {b}")
    ax2.set_ylabel("main-bearing force [kN]")
    ax2.legend(fontsize=7, ncol=2)
    th, vm, _ = one_cycle(a, ds["hot_spot_von_mises"].values, cycle_deg=cycle_deg)
    ax3.plot(th, vm / 1e6, color="C3")
    ax3.set_ylabel("hot-spot von Mises [MPa]")
    ax3.set_xlabel("crank angle [deg] (throw 1 from top)")
    span = None if whole else (float(th[0]), float(th[-1]))
    for ax in (ax1, ax2, ax3):
        crank_angle_axis(ax, cycle_deg, span=span, tdc=tdc, label_tdc=ax is ax1)
    ax1.set_title(title)
    return fig


def hot_spot_history_figure(ds, k: int, cycle_deg: float, *, tdc=None):
    """Von Mises stress at the critical node of speed `k` of the durability sweep `ds`."""
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(6.4, 3.2), layout="constrained")
    ax = fig.add_subplot()
    th, vm, whole = one_cycle(
        ds["crank_angle"].values, ds["hot_spot_von_mises"].isel(speed=k).values, cycle_deg=cycle_deg
    )
    ax.plot(th, vm / 1e6)
    crank_angle_axis(ax, cycle_deg, span=None if whole else (th[0], th[-1]), tdc=tdc)
    ax.set_xlabel("crank angle [deg] (throw 1 from top)")
    ax.set_ylabel("von Mises [MPa]")
    ax.set_title(
        f"Critical node {int(ds['critical_node'][k])} at {float(ds['speed_rpm'][k]):.0f} rpm"
    )
    return fig


def section_dynamics(ctx) -> Section | None:
    ds = ctx.results.get("dynamics")
    if ds is None:
        return None
    from cranktrain.report.interactive import flexible_dynamics

    drawn = {
        "cycle_deg": math.degrees(ctx.engine.cycle_angle),
        "tdc": engine_tdc(ctx.engine),
        "title": f"Flexible crank train at {ctx.engine.operating.rated_speed * _RPM:.0f} rpm "
        "(periodic steady state)",
    }
    fig = dynamics_figure(ds, **drawn)
    para = [
        f"Reduced flexible crankshaft with rigid rods and pistons, rigid main bearings; periodic steady state "
        f"with {int(ds.attrs.get('harmonics', 0))} harmonics. Hot spot: mesh node {ds.attrs.get('hot_spot_node')}."
    ]
    if "snapshot_angle" in ds.coords:
        angles = ", ".join(f"{a:.0f}°" for a in ds["snapshot_angle"].values)
        para.append(
            "Stress field for ParaView in stress.vtu, on the surface of the stress-recovery nodes: "
            "von Mises maximum over the cycle, and von Mises "
            f"and the stress tensor at crank angles {angles} (the first is the hot spot's peak)."
        )
    return Section(
        "Flexible dynamics at rated speed",
        para,
        [],
        [
            InteractiveFigure(
                figure_png(fig),
                "Free-end twist, main-bearing forces and hot-spot stress over crank angle.",
                flexible_dynamics(ds, **drawn),
            )
        ],
    )


def _paraview_text(ds, critical_rpm: float) -> str:
    """Where the sweep's ParaView files are and what to colour by."""
    from cranktrain.report.durability_vtu import CLIP_FACTOR, safety_clip

    clip = safety_clip(ds)
    basis = (
        "the required safety factor"
        if math.isfinite(float(ds.attrs.get("min_safety_factor_required", math.nan)))
        else "the smallest safety factor"
    )
    return (
        f"For ParaView, on the fillet surface: safety_factor.vtu at the critical speed "
        f"({critical_rpm:.0f} rpm) and safety_factor.pvd at every speed (a time series whose "
        f"time is the speed in rpm); colour by safety_factor_clipped, the safety factor clipped "
        f"at {clip:.2f} ({CLIP_FACTOR:g} times {basis}); fillet_spurious marks the nodes of "
        "degenerate elements, set aside from the minimum."
    )


def fillet_minima(ds):
    """Smallest safety factor of each fillet node set over speed, ``(speed, fillet)``, the
    nodes of degenerate elements (``fillet_spurious``) left out as in the verdict."""
    sf = ds["fillet_safety_factor"]
    if "fillet_spurious" in ds.coords:
        sf = sf.where(ds["fillet_spurious"] == 0)
    return sf.groupby("fillet").min("fillet_node")


def fillet_safety_factor_figure(ds, required=None):
    """The smallest safety factor of every fillet (crankpin and journal fillets of each
    throw) over speed."""
    from matplotlib.figure import Figure as MplFigure

    minima = fillet_minima(ds)
    fig = MplFigure(figsize=(6.4, 3.8), layout="constrained")
    ax = fig.subplots()
    rpm = ds["speed_rpm"].values
    for name in minima["fillet"].values:
        ax.plot(
            rpm, minima.sel(fillet=name).values, marker=".", label=str(name).removeprefix("fillet_")
        )
    if required:
        ax.axhline(required, color="k", ls="--", lw=1, label="required")
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("minimum safety factor [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncols=2)
    ax.set_title("Safety factor of each fillet over speed")
    return fig


def section_durability(ctx) -> Section | None:
    ds = ctx.results.get("durability")
    if ds is None:
        return None
    import matplotlib.pyplot as plt

    e = ctx.engine
    rpm = ds["speed_rpm"].values
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(rpm, ds["min_safety_factor"].values, marker="o")
    resonant = ds["resonant"].values.astype(bool) if "resonant" in ds else np.zeros(rpm.size, bool)
    if resonant.any():
        ax.plot(
            rpm[resonant],
            ds["min_safety_factor"].values[resonant],
            "rs",
            mfc="none",
            ms=10,
            label="resonant (one mode dominates)",
        )
    if e.criteria.min_safety_factor:
        ax.axhline(e.criteria.min_safety_factor, color="k", ls="--", lw=1, label="required")
    if e.criteria.min_safety_factor or resonant.any():
        ax.legend()
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("minimum safety factor [-]")
    ax.grid(alpha=0.3)
    ax.set_title(
        f"Fatigue safety factor over speed ({100 * e.criteria.survival_probability:.0f} % survival)"
    )
    from cranktrain.durability.verdict import critical_speed_index

    k = critical_speed_index(ds)
    fig2 = hot_spot_history_figure(ds, k, math.degrees(e.cycle_angle), tdc=engine_tdc(e))
    rows = tuple(
        (f"{r:.0f}", f"{float(sf):.3f}", str(int(n)), str(int(h)), _resonance_text(ds, i))
        for i, (r, sf, n, h) in enumerate(
            zip(
                rpm,
                ds["min_safety_factor"].values,
                ds["critical_node"].values,
                ds["harmonics"].values,
                strict=True,
            )
        )
    )
    from cranktrain.durability.engine_fatigue import fatigue_settings

    fatigue = fatigue_settings(e)
    summary = fatigue.summary()
    if "hot_spot_stress_gradient" in ds:
        summary.append(
            (
                "at the critical node",
                f"G {float(ds['hot_spot_stress_gradient'][k]) * 1e-3:.3f} 1/mm, "
                f"n {float(ds['hot_spot_notch_support'][k]):.4f} ({rpm[k]:.0f} rpm)",
            )
        )
    para = [
        f"At every speed: periodic steady state of the flexible crank train, stress recovery at "
        f"{ds.sizes['fillet_node']} fillet nodes from the stress modes, periodic rainflow of the "
        f"{fatigue.method} stress, then the mean-stress correction and the S-N curve of "
        f"{e.materials['crankshaft'].name} of the table below, at "
        f"{100 * fatigue.criterion.survival:.0f} % survival and "
        f"{fatigue.criterion.design_cycles:.0e} cycles. "
        "Per-node safety factors in durability.nc, whose attributes repeat the table.",
        _paraview_text(ds, rpm[k]),
    ]
    from cranktrain.report.interactive import safety_factor_over_speed

    figs = [
        InteractiveFigure(
            figure_png(fig),
            "Minimum fatigue safety factor over speed.",
            safety_factor_over_speed(ds, e.criteria.min_safety_factor),
        ),
        Figure(
            figure_png(fillet_safety_factor_figure(ds, e.criteria.min_safety_factor)),
            "Safety factor of each fillet over speed (pin_k: crankpin k, journal_j: main "
            "journal j).",
        ),
        Figure(figure_png(fig2), "Stress history at the critical node at the critical speed."),
    ]
    if e.crankshaft is not None and all(c in ds.coords for c in ("fillet", "x", "y", "z")):
        from cranktrain.report.fillet_contour import fillet_contour, fillet_contour_png

        required = e.criteria.min_safety_factor
        figs.insert(
            2,
            InteractiveFigure(
                figure_png(fillet_contour_png(ds, e.crankshaft, k, required)),
                "Safety factor on the fillets, developed (angle around each fillet against "
                f"its axial position): interactive at every sweep speed (slider), printed at "
                f"the critical speed ({rpm[k]:.0f} rpm).",
                fillet_contour(ds, e.crankshaft, required),
            ),
        )
    from cranktrain.report.fatigue_plots import engine_sn_plot

    sn = engine_sn_plot(e)
    if sn is not None:
        figs.append(
            Figure(
                figure_png(sn),
                "S-N curve fitted to the engine file's fatigue tests, with the test points.",
            )
        )
    haigh = _haigh_figure(ctx, ds.isel(speed=k))
    if haigh is not None:
        figs.append(
            Figure(
                figure_png(haigh),
                f"Haigh diagram of the 50 worst fillet nodes at {rpm[k]:.0f} rpm.",
            )
        )
    return Section(
        "Durability over speed",
        para,
        [
            Table(("item", "used"), tuple(summary), "Fatigue assessment"),
            Table(
                ("speed [rpm]", "min safety factor", "critical node", "harmonics", "resonance"),
                rows,
            ),
        ],
        figs,
    )


def _resonance_text(ds, i: int) -> str:
    """'order 9 on 602 Hz (A 25)' for a speed whose response one mode dominates, else ''."""
    if "resonant" not in ds or not bool(ds["resonant"].values[i]):
        return ""
    one = ds.isel(speed=i)
    return (
        f"order {float(one['resonance_order']):g} on "
        f"{float(one['resonance_natural_frequency']):.0f} Hz "
        f"(ζ {float(one['resonance_damping_ratio']):.3f}, A {float(one['resonance_amplification']):.0f})"
    )


def _haigh_figure(ctx, one):
    """Haigh diagram of the worst fillet nodes at one speed (None without per-node results)."""
    if "fillet_stress_amplitude" not in one:
        return None
    import xarray as xr

    from cranktrain.durability.engine_fatigue import fatigue_settings
    from cranktrain.report.fatigue_plots import haigh_plot

    settings = fatigue_settings(ctx.engine)
    crit = settings.criterion
    # with notch support the strength differs per node: the critical node's is drawn
    strength = (
        float(one["hot_spot_fatigue_strength"])
        if "hot_spot_fatigue_strength" in one
        else crit.strength
    )
    nodes = xr.Dataset(
        {
            "safety_factor": ("node", one["fillet_safety_factor"].values),
            "stress_amplitude": ("node", one["fillet_stress_amplitude"].values),
            "mean_stress": ("node", one["fillet_mean_stress"].values),
        }
    )
    return haigh_plot(
        nodes,
        crit.correction,
        strength,
        tensile_strength=settings.factors.tensile_strength,
    )
