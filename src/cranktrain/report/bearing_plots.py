"""The report's journal-bearing section, from ``bearings.nc``
(:func:`cranktrain.study.bearing_stage.bearing_analysis`): orbits, minimum oil-film thickness
over speed against the engine file's limit, peak film pressure and friction power over speed.

The verdict on the minimum film states its uncertainty: the film-grid error of the thinnest
film (the stage's second orbit on a table twice as coarse) as a band ``h ± u``; pass only when
the whole band clears the limit, fail when the whole band is below it, otherwise "within the
uncertainty"; none either when the thinnest film lies beyond the film table's eccentricities
(extrapolated there).  Units are converted for display only (um, MPa, W, rpm).
"""

from __future__ import annotations

import math

import numpy as np

from cranktrain.dynamics.multibody.journal_orbit import TABLE_ECCENTRICITY
from cranktrain.report.html import Figure, Section, Table, figure_png

#: What the film results assume (the verdict names it).
ASSUMPTIONS = (
    "rigid-crank-train loads, rigid round shells, isoviscous oil, plain 360° bearings without "
    "feed holes or grooves, quasi-static journals (no journal mass), Reynolds cavitation"
)


def _figure(**kw):
    from matplotlib.figure import Figure as MplFigure

    return MplFigure(**kw)


def film_verdict(ds) -> tuple[str, str, str] | None:
    """Summary row of the thinnest film over speeds and bearings: value, uncertainty, limit
    and "pass" / "fail" / "" (within the uncertainty, or no limit given)."""
    h = ds["min_film_thickness"].values  # (speed, bearing)
    ks, kb = np.unravel_index(int(np.argmin(h)), h.shape)
    hmin = float(h[ks, kb])
    u = float(ds["min_film_thickness_grid_error"].values[ks, kb])
    rpm = float(ds["speed_rpm"].values[ks])
    name = str(ds["bearing"].values[kb])
    text = f"{hmin * 1e6:.3g} ± {u * 1e6:.2g} um ({name}, {rpm:.0f} rpm; ± film-grid error)"
    limit = ds.attrs.get("min_film_thickness_limit")
    if limit is None:
        return "minimum oil film", text + "; no limit given", ""
    limit = float(limit)
    beyond = "samples_beyond_table" in ds and ds["samples_beyond_table"].values[ks, kb] > 0
    if beyond:  # the film there is extrapolated from the table: no defensible verdict
        return (
            "minimum oil film",
            f"{text} (limit {limit * 1e6:.3g} um); the eccentricity passes the film table's "
            f"{TABLE_ECCENTRICITY[-1]}: extrapolated, no verdict",
            "",
        )
    if hmin - u >= limit:
        state = "pass"
    elif hmin + u < limit:
        state = "fail"
    else:
        state = ""
        text += "; within the uncertainty of the limit"
    return "minimum oil film", f"{text} (limit {limit * 1e6:.3g} um)", state


def orbit_plot(ds, speed_index: int = -1):
    """Journal-centre orbits in each bearing's frame, scaled by the clearance (polar axes:
    radius = eccentricity ratio, the clearance circle at 1)."""
    one = ds.isel(speed=speed_index)
    fig = _figure(figsize=(10, 5), layout="constrained")
    axes = fig.subplots(1, 2, subplot_kw={"projection": "polar"})
    for ax, kind, title in zip(
        axes, ("main", "big-end"), ("main bearings", "big ends"), strict=True
    ):
        pick = [i for i, k in enumerate(one["bearing_kind"].values) if k == kind]
        for n, i in enumerate(pick):
            c = float(one["clearance"].values[i])
            x, y = one["orbit_x"].values[i] / c, one["orbit_y"].values[i] / c
            ax.plot(
                np.arctan2(y, x),
                np.hypot(x, y),
                lw=1.0,
                color=f"C{n}",
                label=str(one["bearing"].values[i]),
            )
        ax.set_rmax(1.0)
        ax.set_rticks([0.25, 0.5, 0.75, 1.0])
        frame = "block axes" if kind == "main" else "rod axes, x to the small end"
        ax.set_title(f"{title} ({frame})", fontsize=9)
        ax.legend(fontsize=7, loc="lower left", bbox_to_anchor=(-0.15, -0.15))
    fig.suptitle(f"Journal orbits (eccentricity / clearance), {float(one['speed_rpm']):.0f} rpm")
    return fig


def film_over_speed_plot(ds):
    """Minimum film over speed per bearing with the limit, the film-grid error of the
    thinnest film as an error bar; peak film pressure; cycle-mean friction power."""
    rpm = ds["speed_rpm"].values
    fig = _figure(figsize=(8, 9), layout="constrained")
    a1, a2, a3 = fig.subplots(3, 1, sharex=True)
    h = ds["min_film_thickness"].values * 1e6
    err = ds["min_film_thickness_grid_error"].values * 1e6
    for i, name in enumerate(ds["bearing"].values):
        style = "-" if ds["bearing_kind"].values[i] == "main" else "--"
        a1.plot(rpm, h[:, i], style, marker=".", lw=1.0, color=f"C{i}", label=str(name))
        a2.plot(rpm, ds["max_film_pressure"].values[:, i] / 1e6, style, lw=1.0, color=f"C{i}")
        a3.plot(rpm, ds["mean_friction_power"].values[:, i], style, lw=1.0, color=f"C{i}")
    ks = np.arange(rpm.size)
    kb = np.nanargmin(h, axis=1)
    a1.errorbar(
        rpm,
        h[ks, kb],
        yerr=np.nan_to_num(err[ks, kb]),
        fmt="none",
        ecolor="k",
        capsize=3,
        lw=0.8,
        label="film-grid error",
    )
    limit = ds.attrs.get("min_film_thickness_limit")
    if limit is not None:
        a1.axhline(float(limit) * 1e6, color="r", lw=1.2, label="limit")
    a1.set_ylabel("minimum oil film [um]")
    a1.set_ylim(bottom=0)
    a1.legend(fontsize=7, ncol=2)
    a2.set_ylabel("peak film pressure [MPa]")
    total = ds["mean_friction_power"].values.sum(axis=1)
    a3.plot(rpm, total, color="k", lw=1.4, label="all bearings")
    a3.set_ylabel("friction power [W]")
    a3.set_xlabel("crank speed [rpm]")
    a3.legend(fontsize=7)
    for a in (a1, a2, a3):
        a.grid(True, lw=0.4, alpha=0.6)
    return fig


def section_bearings(ctx) -> Section | None:
    """The journal-bearing section, when the run has ``bearings`` results."""
    ds = ctx.results.get("bearings")
    if ds is None:
        return None
    rated = ctx.engine.operating.rated_speed
    k = int(np.argmin(np.abs(ds["speed"].values - rated)))
    rows = []
    for i, name in enumerate(ds["bearing"].values):
        one = ds.isel(bearing=i)
        h = one["min_film_thickness"].values
        j = int(np.argmin(h))
        rows.append(
            (
                str(name),
                f"{float(one['diameter']) * 1e3:.4g} x {float(one['width']) * 1e3:.4g}",
                f"{float(one['clearance']) * 1e6:.3g}",
                f"{h[j] * 1e6:.3g} at {float(ds['speed_rpm'][j]):.0f} rpm",
                f"{float(one['max_film_pressure'].max()) / 1e6:.1f}",
                f"{float(one['mean_friction_power'][k]):.1f}",
            )
        )
    table = Table(
        (
            "bearing",
            "D x L [mm]",
            "clearance [um]",
            "min film [um]",
            "max peak pressure [MPa]",
            f"friction at {rated * 30 / math.pi:.0f} rpm [W]",
        ),
        tuple(rows),
    )
    verdict = film_verdict(ds)
    paragraphs = [
        f"Oil viscosity {float(ds.attrs['oil_viscosity']) * 1e3:.3g} mPa s. "
        f"{verdict[1]}. Model: {ASSUMPTIONS}. The film-grid error is the difference of the "
        "thinnest film between the default film table and one twice as coarse each way; the "
        "table's interpolation (within 1 % of the squeeze velocity against direct film "
        "solutions) and the model's assumptions are not in that band."
    ]
    return Section(
        "Journal bearings",
        paragraphs,
        [table],
        [
            Figure(figure_png(orbit_plot(ds, k)), "Journal orbits at rated speed."),
            Figure(
                figure_png(film_over_speed_plot(ds)),
                "Minimum oil film, peak film pressure and cycle-mean friction power over speed "
                "(solid: main bearings, dashed: big ends).",
            ),
        ],
    )
