"""The report of ``cranktrain run``: one self-contained HTML file from the pipeline's results.

Each ``_section_*`` function turns one stage's Dataset into a :class:`~cranktrain.report.html.Section`
(tables, paragraphs, figures from the plot modules of this package); stages that did not run are
left out.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cranktrain.report.bearing_plots import section_bearings
from cranktrain.report.flex_sections import (
    engine_tdc,
    section_durability,
    section_dynamics,
    section_modes,
)
from cranktrain.report.html import (
    Figure,
    InteractiveFigure,
    Section,
    Table,
    figure_png,
    write_report,
)
from cranktrain.report.summary import summary_rows

_RPM = 30.0 / math.pi


def write_job_report(ctx, path: str | Path) -> Path:
    """Write ``report.html`` for a finished pipeline run (:class:`cranktrain.study.pipeline.RunContext`)."""
    engine = ctx.engine
    summary = summary_rows(ctx)
    sections = [_section_engine(ctx)]
    for builder in (
        _section_pressure,
        _section_rigid,
        _section_balance,
        _section_sweep,
        section_bearings,
        _section_opposed,
        _section_design,
        _section_torsion,
        _section_m53,
        section_modes,
        section_dynamics,
        section_durability,
    ):
        section = builder(ctx)
        if section is not None:
            sections.append(section)
    sections.append(_section_provenance(ctx))
    title = f"cranktrain report — {engine.name}"
    return write_report(path, title, summary, sections)


def _fmt(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}g}"


def _section_engine(ctx) -> Section:
    e = ctx.engine
    rows = []
    for c in e.cylinders:
        for p in c.pistons:
            rows.append(
                (
                    f"{c.index} {p.name}",
                    _fmt(c.bore * 1e3),
                    _fmt(p.crank_radius * 1e3),
                    _fmt(p.rod.length * 1e3),
                    _fmt(p.rod_ratio),
                    _fmt(c.compression_ratio),
                    _fmt(p.reciprocating_mass),
                    _fmt(p.rotating_mass + p.rod.big_end_mass),
                    f"{math.degrees(p.throw_angle):.1f}",
                    f"{math.degrees(c.firing_angle - e.cylinders[0].firing_angle):.1f}",
                )
            )
    table = Table(
        (
            "cylinder",
            "bore [mm]",
            "R [mm]",
            "L [mm]",
            "λ = R/L",
            "CR",
            "m_rec [kg]",
            "m_rot [kg]",
            "throw angle [deg]",
            "firing after cyl. 1 [deg]",
        ),
        tuple(rows),
        "Cylinders and masses",
    )
    mats = tuple(
        (
            part,
            m.name,
            _fmt(m.density),
            _fmt((m.youngs_modulus or math.nan) / 1e9),
            _fmt(m.poisson_ratio if m.poisson_ratio is not None else math.nan),
        )
        for part, m in e.materials.items()
    )
    return Section(
        "Engine data",
        [
            f"Firing order {'-'.join(map(str, e.firing_order))}; "
            f"flywheel inertia {e.flywheel_inertia:g} kg m²."
        ],
        [table, Table(("part", "material", "ρ [kg/m³]", "E [GPa]", "ν"), mats, "Materials")],
    )


def _section_pressure(ctx) -> Section | None:
    """Cylinder pressure over crank angle and the p-V diagram of the engine file's operating
    points (cylinder 1; the others see the same traces from their own firing TDC)."""
    e = ctx.engine
    if not e.pressure:
        return None
    from cranktrain.report.pressure_plots import operating_point_traces, pressure_plot, pv_plot

    points = ", ".join(f"{op.speed * _RPM:.0f}" for op in e.pressure)
    traces = operating_point_traces(e)  # a CSV trace read once for both figures
    return Section(
        "Cylinder pressure",
        [
            f"The engine file's pressure at its operating points ({points} rpm), cylinder 1 from "
            "its firing TDC; between the points the analyses interpolate linearly in speed."
        ],
        [],
        [
            Figure(
                figure_png(pressure_plot(e, traces=traces)), "Cylinder pressure over crank angle."
            ),
            Figure(
                figure_png(pv_plot(e, traces=traces)), "p-V diagram, linear and logarithmic axes."
            ),
        ],
    )


def _section_rigid(ctx) -> Section | None:
    ds = ctx.results.get("rigid")
    if ds is None:
        return None
    from cranktrain.report import interactive, rigid_plots

    # the polar load diagrams also interactive, from the same Dataset
    explore = {
        rigid_plots.crankpin_polar_plot: interactive.crankpin_polar,
        rigid_plots.bearing_polar_plot: interactive.bearing_polar,
    }
    figs = []
    for fig, caption, plot in rigid_plots.report_figures(ds):
        build = explore.get(plot)
        if build is None:
            figs.append(Figure(figure_png(fig), caption))
        else:
            figs.append(InteractiveFigure(figure_png(fig), caption, build(ds)))
    return Section(
        "Rigid crank train at rated speed",
        [
            f"Speed {float(ds['speed']) * _RPM:.0f} rpm; crank angle of throw 1 from top (dotted: cylinder 1's TDCs)."
        ],
        [],
        figs,
    )


def _section_balance(ctx) -> Section | None:
    ds = ctx.results.get("rigid")
    if ds is None or "free_force_amplitude" not in ds:
        return None
    table, (f_tol, m_tol) = balance_table(ds, ctx.engine)
    tables = [table]
    if ctx.engine.balance_shafts:
        tables.append(balance_shaft_load_table(ds, ctx.engine))
    return Section(
        "Balance",
        [
            "Free forces and moments on the block by engine order at rated speed. An order counts "
            f"as balanced, and prints as 0, below {f_tol:.3g} N ({m_tol:.3g} N m for moments): "
            "the threshold of `cranktrain rigid`, a millionth of Σ m_rec R ω² (times the "
            "cylinders' axial spread)."
            + (
                " With balance shafts: the crank train's own free forces and moments, then the "
                "residual with the shafts' rotating forces added (the shafts load the block, not "
                "the crankshaft)."
                if "residual_force_amplitude" in ds
                else ""
            )
        ],
        tables,
    )


def balance_shaft_load_table(ds, engine) -> Table:
    """The balance shafts' rotating loads at the speed of the rigid Dataset `ds`: on each
    bearing, or at each eccentric mass of a shaft without bearing positions."""
    from cranktrain.core.balance import balance_shaft_bearing_loads

    one = ds.isel(speed=-1) if "speed" in ds.dims else ds
    rows = tuple(
        (load.shaft, load.where, f"{load.position * 1e3:.1f}", _fmt(load.force))
        for load in balance_shaft_bearing_loads(engine, float(one["speed"]))
    )
    return Table(("balance shaft", "load on", "position [mm]", "rotating load [N]"), rows)


def balance_table(ds, engine) -> tuple[Table, tuple[float, float]]:
    """The balance table of the rigid Dataset `ds` at one speed, and the force and moment
    thresholds below which an order is balanced (:func:`cranktrain.core.balance.balance_scales`
    times :data:`~cranktrain.core.balance.BALANCE_RTOL`, the threshold of ``cranktrain rigid``).
    Amplitudes below their threshold (round-off of a balanced order) print as 0."""
    from cranktrain.core.balance import BALANCE_RTOL, balance_scales

    one = ds.isel(speed=-1) if "speed" in ds.dims else ds
    f_scale, m_scale = balance_scales(engine, float(one["speed"]))
    f_tol, m_tol = BALANCE_RTOL * f_scale, BALANCE_RTOL * m_scale
    shafts = "residual_force_amplitude" in one
    keys = ["free_force_amplitude", "free_moment_amplitude"]
    if shafts:
        keys += ["residual_force_amplitude", "residual_moment_amplitude"]
    rows = []
    for k, order in enumerate(one["order"].values):
        if order == 0:
            continue
        row = [f"{order:g}"]
        for key in keys:
            tol = f_tol if "force" in key else m_tol
            x = float(one[key][k])
            row += ["0" if x <= tol else _fmt(x), "balanced" if x <= tol else "free"]
        rows.append(tuple(row))
    header = ("order", "free force [N]", "force", "free moment [N m]", "moment")
    if shafts:
        header += (
            "with balance shafts: force [N]",
            "force",
            "with balance shafts: moment [N m]",
            "moment",
        )
    return Table(header, tuple(rows)), (f_tol, m_tol)


def _section_sweep(ctx) -> Section | None:
    ds = ctx.results.get("rigid_sweep")
    if ds is None:
        return None
    from cranktrain.report import rigid_plots

    figs = [Figure(figure_png(fig), caption) for fig, caption in rigid_plots.sweep_figures(ds)]
    return Section("Over the speed range", [f"{ds.sizes['speed']} speeds."], [], figs)


def _section_opposed(ctx) -> Section | None:
    ds = ctx.results.get("opposed")
    if ds is None:
        return None
    from cranktrain.report import opposed_plots

    rows = []
    for k, w in enumerate(ds["speed"].values):
        one = ds.isel(speed=k)
        for c in one["cylinder"].values:
            cc = one.sel(cylinder=c)
            coef = cc["torque_coefficient"].values
            rows.append(
                (
                    f"{w * _RPM:.0f}",
                    str(c),
                    *(f"{x:.1f}" for x in coef),
                    f"{float(cc['cylinder_mean_torque_exact']):.2f}",
                    f"{float(cc['cylinder_mean_torque_closed_form']):.2f}",
                    f"{100 * float(cc['closed_form_relative_error']):.3f}",
                    f"{float(cc['lambda1_Mg1']):.0f} / {float(cc['lambda2_Mg2']):.0f}",
                )
            )
    table = Table(
        (
            "speed [rpm]",
            "cylinder",
            "C0 [N]",
            "C1 [N]",
            "C2 [N]",
            "C3 [N]",
            "mean torque exact [N m]",
            "closed form [N m]",
            "error [%]",
            "λ1·Mg1 / λ2·Mg2 [N]",
        ),
        tuple(rows),
        "Mean-torque model: coefficients, closed form against the exact integral, second-order balance",
    )
    ports = ds.isel(cylinder=0)
    para = [
        f"Compression ratio {float(ports['compression_ratio']):.2f}; minimum volume at "
        f"{math.degrees(float(ports['min_volume_angle'])):.1f} deg inner crank angle; effective displacement "
        f"{float(ds['effective_displacement'].sum()) * 1e3:.3f} l."
    ]
    figs = [
        Figure(
            figure_png(opposed_plots.bearing_force_plot(ds, tdc=engine_tdc(ctx.engine))),
            "Main-bearing and block forces over crank angle.",
        )
    ]
    sweep = ctx.results.get("opposed_sweep")
    if sweep is not None:
        figs.append(
            Figure(
                figure_png(opposed_plots.sweep_plot(sweep)),
                f"Over the speed range ({sweep.sizes['speed']} speeds).",
            )
        )
    return Section("Opposed-piston crank train", para, [table], figs)


def _section_design(ctx) -> Section | None:
    ds = ctx.results.get("design")
    if ds is None:
        return None
    from cranktrain.report import opposed_plots as op

    figs = [
        Figure(figure_png(fn(ds)), caption)
        for fn, caption in (
            (op.radii_plot, "Mean torque vs crank radii."),
            (op.radii_fixed_plot, "Mean torque vs radii at fixed displacement."),
            (op.phase_plot, "Mean torque vs crank phase difference."),
            (op.offset_plot, "Mean torque vs crank-axis offset."),
            (op.sensitivity_plot, "Sensitivity ranking (total Sobol indices)."),
        )
    ]
    names = [str(v) for v in ds["variable"].values]
    ranked = sorted(zip(ds["rank"].values, names, ds["sobol_ST"].values, strict=True))
    rank_rows = tuple((str(r), n, f"{st:.3f}") for r, n, st in ranked)
    para = [
        f"{ds.attrs.get('doe', '')} DOE of {ds.attrs.get('samples', '')} designs; base design "
        f"{float(ds['base_mean_torque']):.1f} N m per cylinder, constrained optimum "
        f"{float(ds['optimum_mean_torque']):.1f} N m per cylinder "
        f"({'feasible' if bool(ds['optimum_feasible']) else 'infeasible'})."
    ]
    return Section(
        "Design study",
        para,
        [
            Table(("rank", "variable", "total Sobol index"), rank_rows, "Sensitivity"),
            design_optimum_table(ds),
        ],
        figs,
    )


def design_optimum_table(ds) -> Table:
    """The base design and the constrained optimum of the design study `ds`: lengths in mm,
    angles in degrees, each variable's unit in its row's header cell ("phase_difference [deg]")."""
    from cranktrain.spec.design import VARIABLES

    names = [str(v) for v in ds["variable"].values]
    show = {"length": ("mm", 1e3), "angle": ("deg", 180.0 / math.pi)}
    rows = []
    for j, n in enumerate(names):
        unit, scale = show.get(VARIABLES.get(n, ""), ("SI", 1.0))
        cells = [f"{n} [{unit}]"]
        for key in ("base_x", "optimum_x"):
            cells.append(f"{float(ds[key].values[j]) * scale:.4g}" if key in ds else "")
        rows.append(tuple(cells))
    return Table(("variable [unit]", "base design", "optimum"), tuple(rows), "Optimum design")


def _section_torsion(ctx) -> Section | None:
    ds = ctx.results.get("torsion")
    if ds is None:
        return None
    from cranktrain.report import interactive
    from cranktrain.report import torsion_plots as tp

    f = ds["natural_frequency"].values
    modes = tuple(
        (str(i + 1), f"{f[i]:.1f}", f"{float(ds['damping_ratio'][i]):.4f}")
        for i in range(f.size)
        if f[i] > 0
    )
    rpm_points = [p.speed * _RPM for p in ctx.engine.pressure]
    lo, hi = float(ds["speed_rpm"].min()), float(ds["speed_rpm"].max())
    spectrum = [r for r in rpm_points if lo <= r <= hi] or [lo, (lo + hi) / 2, hi]
    figs = [
        InteractiveFigure(
            figure_png(tp.campbell_plot(ds)),
            "Campbell diagram: natural frequencies and engine orders.",
            interactive.campbell(ds),
        ),
        InteractiveFigure(
            figure_png(tp.order_amplitude_plot(ds)),
            "Free-end twist by order over speed.",
            interactive.order_amplitudes(ds),
        ),
        Figure(figure_png(tp.synthesis_plot(ds)), "Synthesised response over speed."),
        Figure(figure_png(tp.mode_shape_plot(ds)), "Torsional mode shapes."),
        InteractiveFigure(
            figure_png(tp.spectrum_plot(ds, spectrum)),
            "Twist spectra at " + ", ".join(f"{r:.0f}" for r in spectrum) + " rpm.",
            interactive.order_spectrum(ds, spectrum),
        ),
        Figure(
            figure_png(tp.excitation_plot(ds, spectrum)),
            "Excitation: one cylinder's torque harmonics by order at "
            + ", ".join(f"{r:.0f}" for r in spectrum)
            + " rpm.",
        ),
        Figure(figure_png(tp.damping_power_plot(ds)), "Damping power over speed."),
    ]
    return Section(
        "Torsional vibration",
        [f"{ds.sizes['speed']} speeds from {lo:.0f} to {hi:.0f} rpm."],
        [Table(("mode", "frequency [Hz]", "damping ratio"), modes, "Natural frequencies")],
        figs,
    )


def _section_m53(ctx) -> Section | None:
    ds = ctx.results.get("m53")
    if ds is None:
        return None
    import matplotlib.pyplot as plt

    locs = [str(v) for v in ds["location"].values]
    rows = []
    k = int(np.argmin(ds["min_Q"].values))
    one = ds.isel(speed=k)
    for t in ds["throw"].values:
        for j, loc in enumerate(locs):
            rows.append(
                (
                    str(t),
                    loc,
                    f"{float(one['equivalent_stress'].sel(throw=t)[j]) / 1e6:.1f}",
                    f"{float(one['fatigue_strength'].sel(throw=t)[j]) / 1e6:.1f}",
                    f"{float(one['Q'].sel(throw=t)[j]):.3f}",
                )
            )
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for t in ds["throw"].values:
        for j, loc in enumerate(locs):
            ax.plot(
                ds["speed_rpm"],
                ds["Q"].sel(throw=t)[:, j],
                marker="o",
                ms=3,
                label=f"throw {t}, {loc}",
            )
    ax.axhline(float(ds["Q_limit"]), color="k", ls="--", lw=1, label="limit")
    ax.set_xlabel("speed [rpm]")
    ax.set_ylabel("acceptability factor Q [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("IACS UR M53 acceptability over speed")
    qmin = float(ds["min_Q"][k])
    para = [
        f"Minimum Q = {qmin:.3f} at {float(ds['speed_rpm'][k]):.0f} rpm, throw {int(ds['critical_throw'][k])}, "
        f"{locs[int(ds['critical_location'][k])]} (limit {float(ds['Q_limit']):.2f}): "
        f"{'acceptable' if qmin >= float(ds['Q_limit']) else 'NOT acceptable'}. Nominal stresses from the "
        "statically determinate throw model with the rigid crank-train loads; torsion from the [torsion] model "
        "when present."
    ]
    return Section(
        "IACS UR M53 check",
        para,
        [
            Table(
                ("throw", "location", "σ_v [MPa]", "σ_DW [MPa]", "Q"),
                tuple(rows),
                f"At the critical speed {float(ds['speed_rpm'][k]):.0f} rpm",
            )
        ],
        [Figure(figure_png(fig), "Acceptability factor Q of every throw and fillet over speed.")],
    )


def _section_provenance(ctx) -> Section:
    rows = tuple(
        (r.name, "cached" if r.cached else f"{r.seconds:.2f}", r.path.name if r.path else "")
        for r in ctx.records
    )
    e = ctx.engine
    from cranktrain import __version__

    return Section(
        "Provenance",
        [
            f"cranktrain {__version__}; engine file {e.source_path} (sha256 {e.source_hash[:16]}…); "
            f"fidelity {ctx.fidelity.name}."
        ],
        [Table(("stage", "time [s]", "file"), rows)],
    )
