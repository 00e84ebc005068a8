"""The summary at the top of the report of ``cranktrain run``: the engine, the figures an engineer
looks for first, each from the most detailed model that ran and naming it, and the verdicts
(fatigue safety factor with its error, UR M53 Q, bearing film) with the modelling choices
behind them.  ``cranktrain run`` prints the fatigue rows too.
"""

from __future__ import annotations

import math

import numpy as np

from cranktrain.report.bearing_plots import film_verdict

_RPM = 30.0 / math.pi


def summary_rows(ctx) -> list[tuple[str, str, str]]:
    """The report's summary: ``(label, value, status)`` rows, status ``""``, ``"pass"``,
    ``"fail"`` or ``"unconverged"`` (:func:`cranktrain.report.html.render_report`)."""
    e = ctx.engine
    rows = [
        ("engine", f"{e.name} — {e.description}".strip(" —"), ""),
        ("layout", f"{e.layout}, {e.cycle}, {len(e.cylinders)} cylinder(s)", ""),
        ("displacement", f"{e.displacement * 1e3:.3f} l", ""),
        ("rated speed", f"{e.operating.rated_speed * _RPM:.0f} rpm", ""),
    ]
    opposed = ctx.results.get("opposed")
    if opposed is not None:
        for k, w in enumerate(opposed["speed"].values):
            one = opposed.isel(speed=k)
            rows.append(
                (f"mean torque at {w * _RPM:.0f} rpm", f"{float(one['mean_torque']):.1f} N m", "")
            )
        rows.append(
            (
                "max main-bearing load",
                f"{float(opposed['max_main_bearing_load'].max()) / 1e3:.2f} kN",
                "",
            )
        )
        dmax = e.criteria.max_phase_difference
        if dmax is not None:
            from cranktrain.core.opposed.model import geometry_from_cylinder

            dal = max(abs(float(geometry_from_cylinder(c).phase_difference)) for c in e.cylinders)
            ok = dal <= dmax + 1e-12
            rows.append(
                (
                    "crank phase difference",
                    f"{math.degrees(dal):.1f} deg (limit {math.degrees(dmax):.0f} deg)",
                    "pass" if ok else "fail",
                )
            )
    dur = ctx.results.get("durability")
    if dur is not None:
        rows.append(fatigue_summary_row(dur, e.criteria))
        refinement = fillet_refinement_row(dur)
        if refinement is not None:
            rows.append(refinement)
        rows.append(("model behind the safety factor", verdict_assumptions(ctx), ""))
    m53 = ctx.results.get("m53")
    if m53 is not None:
        q = float(m53["min_Q"].min())
        k = int(np.argmin(m53["min_Q"].values))
        rows.append(
            (
                "UR M53 minimum Q",
                f"{q:.3f} at {float(m53['speed_rpm'][k]):.0f} rpm (limit {float(m53['Q_limit']):.2f})",
                "pass" if q >= float(m53["Q_limit"]) else "fail",
            )
        )
    rigid = ctx.results.get("rigid")
    if rigid is not None:
        rows += [
            ("mean torque at rated speed", f"{float(rigid['mean_torque']):.1f} N m", ""),
            ("IMEP at rated speed", f"{float(rigid['imep']) / 1e5:.2f} bar", ""),
            (
                "peak cylinder pressure",
                f"{float(rigid['cylinder_pressure'].max()) / 1e5:.1f} bar",
                "",
            ),
        ]
    bearing = main_bearing_summary(ctx)
    if bearing is not None:
        rows.append(bearing)
    if ctx.results.get("bearings") is not None:
        rows.append(film_verdict(ctx.results["bearings"]))
    return rows


def main_bearing_summary(ctx) -> tuple[str, str, str] | None:
    """The largest main-bearing load at rated speed from the most detailed model that ran:
    the flexible crank train (``dynamics``) if it did, else the rigid one, naming it."""
    flexible, rigid = ctx.results.get("dynamics"), ctx.results.get("rigid")

    def peak(ds) -> float:  # [N]
        return float(np.hypot(ds["main_bearing_force_x"], ds["main_bearing_force_y"]).max())

    if flexible is not None:
        force = peak(flexible)
        model = "flexible crankshaft on rigid bearings, periodic steady state"
        if rigid is not None:
            model += f"; the rigid crank train gives {peak(rigid) / 1e3:.2f} kN"
    elif rigid is not None:
        force, model = peak(rigid), "rigid crank train"
    else:
        return None
    return ("max main-bearing load at rated speed", f"{force / 1e3:.2f} kN ({model})", "")


def verdict_assumptions(ctx) -> str:
    """The modelling choices that move the fatigue safety factor, in one line: fidelity and
    mesh, load introduction, damping, pressure source, S-N curve and stress measure."""
    from cranktrain.spec.engine import CsvTrace, GaussianModel

    e, fid = ctx.engine, ctx.fidelity
    red = e.crankshaft.reduction
    dur = ctx.results["durability"]
    if red.load == "bearing-pressure":
        load = (
            f"bearing pressure ({math.degrees(red.bearing_arc):.0f}° cosine lobe, "
            f"{red.bearing_profile} axial profile) on averaging spiders"
        )
    else:
        kinds = sorted(set(red.spider_map.values())) or ["average"]
        load = f"forces on {'/'.join(kinds)} spiders at the interfaces"
    kinds = {type(op.source) for op in e.pressure}
    pressure = ", ".join(
        sorted(
            "measured trace (CSV)"
            if k is CsvTrace
            else "Gaussian fit"
            if k is GaussianModel
            else "Wiebe model"
            for k in kinds
        )
    )
    return (
        f"fidelity {fid.name} (global mesh {fid.mesh_size * 1e3:.3g} mm, fillets "
        f"{fid.fillet_size_factor:g} r, {fid.n_modes} modes, {fid.harmonics} harmonics); "
        f"load introduction: {load}; modal damping {100 * red.damping:g} %; "
        f"pressure: {pressure} at {len(e.pressure)} operating point(s); "
        f"S-N: {dur.attrs.get('sn_curve_source', '?')}, {dur.attrs.get('stress_measure', '?')}, "
        f"{dur.attrs.get('mean_stress_correction', '?')}"
    )


#: Report status (CSS class) of each verdict state.
_STATUS = {"PASS": "pass", "FAIL": "fail", "NOT CONVERGED": "unconverged", "NO CRITERION": ""}


def fatigue_summary_row(dur, criteria) -> tuple[str, str, str]:
    """The summary row of the durability sweep `dur`: the minimum safety factor with its
    discretisation-error estimate and the verdict (:mod:`cranktrain.durability.verdict`)."""
    from cranktrain.durability.verdict import critical_speed_index, sweep_verdict

    verdict = sweep_verdict(dur, criteria.min_safety_factor)
    k = critical_speed_index(dur)
    where = (
        f"at {float(dur['speed_rpm'][k]):.0f} rpm, node {int(dur['critical_node'][k])}, "
        f"{100 * criteria.survival_probability:.0f} % survival, {criteria.cycles:.0e} cycles"
    )
    return ("minimum fatigue safety factor", f"{verdict.text()} ({where})", _STATUS[verdict.state])


def fillet_refinement_row(dur) -> tuple[str, str, str] | None:
    """The minimum safety factor carried over the fillet-refinement levels of the run's error
    estimate, with its observed order and Richardson limit
    (:func:`cranktrain.durability.fillet_error.safety_factor_levels`); None without them."""
    levels = dur.attrs.get("min_safety_factor_by_level")
    if levels is None:
        return None
    sizes = "/".join(f"{f:.3g}" for f in np.atleast_1d(dur.attrs["fillet_size_factors"]))
    values = ", ".join(f"{v:.3f}" for v in np.atleast_1d(levels))
    limit = float(dur.attrs["min_safety_factor_extrapolated"])
    order = float(dur.attrs["min_safety_factor_order"])
    if np.isfinite(order):
        trend = f"observed order {order:.2f}, Richardson limit {limit:.3f}"
    else:  # the levels go up and down: no order, the limit only at the formal order 2
        trend = f"the levels oscillate (no observed order; limit at order 2: {limit:.3f})"
    state = dur.attrs.get("min_safety_factor_convergence", "")
    return (
        "safety factor over fillet refinement",
        f"fillets {sizes} r: {values}; {trend}; governed by "
        f"{dur.attrs['min_safety_factor_governing']}" + (f" ({state})" if state else ""),
        "",
    )
