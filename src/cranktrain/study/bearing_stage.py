"""The ``bearings`` stage of ``cranktrain run``: main and big-end journal bearings over the sweep.

For every sweep speed of the rigid crank train (``rigid_sweep``) and every bearing of the
``[bearings]`` section, the periodic journal orbit of
:class:`~cranktrain.dynamics.multibody.journal_orbit.DynamicBearing` under the rigid model's
load over the cycle (``bearings.nc``).  Frames (all about +z, the crank's sense of rotation):

* main bearing ``k``: the shell is the block (block axes ``x, y``); the journal turns at the
  crank speed.  Load: ``main_bearing_force_x/y`` (crankshaft on bearing).
* big end ``j``: the shell is the rod's big-end eye, axes ``x`` along the rod from the big end
  to the small end and ``y`` 90° ahead; it turns at ``-rod_angular_velocity`` (the rod angle
  is positive the other way round, :mod:`cranktrain.core.forces`).  The journal is the
  crankpin, turning with the crank.  Load: the force of the crankpin on the rod, minus the
  rigid model's crankpin force.
* journal frame (the ``load_journal_*`` variables): crank-fixed axes, ``y`` outward along
  throw 1 (mains) or along the bearing's own throw (big ends).

Uncertainty: at each speed the bearing with the thinnest film is solved again with the film
table of a grid twice as coarse each way; ``min_film_thickness_grid_error`` is the difference
of the two minimum films (the error of the coarse one: an upper estimate of the default
grid's, the film solver converging at second order, ``reynolds_bearing``; NaN for the other
bearings).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from cranktrain.dynamics.multibody.journal_orbit import COARSE_GRID, TABLE_GRID, DynamicBearing
from cranktrain.errors import CranktrainError, SolverError
from cranktrain.spec.engine import Engine


def _rot(v: np.ndarray, angle) -> np.ndarray:
    """Components (n, 2) of vectors `v` (n, 2) in axes turned by `angle` (n,) [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.column_stack([c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]])


def bearing_cases(engine: Engine, rigid: xr.Dataset, k_speed: int):
    """Per bearing at sweep speed number `k_speed`: (name, kind, geometry, load in the shell
    frame (n, 2) [N], journal speed, shell speed (n,) [rad/s], shell-to-journal frame angle
    (n,) [rad])."""
    spec = engine.section("bearings")
    omega = float(rigid["speed"].values[k_speed])
    theta = np.radians(rigid["crank_angle"].values)
    n = theta.size
    out = []
    fx = rigid["main_bearing_force_x"].values[k_speed]
    fy = rigid["main_bearing_force_y"].values[k_speed]
    for k, geo in enumerate(spec.mains):
        load = np.column_stack([fx[k], fy[k]])
        out.append((f"main-{k + 1}", "main", geo, load, omega, np.zeros(n), theta))
    pistons = [p for cyl in engine.cylinders for p in cyl.pistons]
    ft = rigid["crankpin_force_tangential"].values[k_speed]
    fr = rigid["crankpin_force_radial"].values[k_speed]
    beta = rigid["rod_angle"].values
    beta_dot = rigid["rod_angular_velocity"].values[k_speed]
    for j, (p, geo) in enumerate(zip(pistons, spec.pins, strict=True)):
        a = theta - p.throw_angle
        radial = np.column_stack([-np.sin(a), np.cos(a)])
        tangential = np.column_stack([-np.cos(a), -np.sin(a)])
        on_pin = fr[j][:, None] * radial + ft[j][:, None] * tangential  # block frame
        rod = p.axis_angle + math.pi / 2 - beta[j]  # block angle of the rod's x axis
        load = _rot(-on_pin, rod)
        out.append((f"big-end-{j + 1}", "big-end", geo, load, omega, -beta_dot[j], a - rod))
    return out


def _orbit(bearing: DynamicBearing, t, load, wj, wb, start, name: str):
    try:
        return bearing.orbit(t, load, wj, wb, start=start)
    except SolverError as exc:
        raise SolverError(f"bearings: {name} at {wj * 30 / math.pi:.0f} rpm: {exc}") from None


def bearing_analysis(engine: Engine, rigid: xr.Dataset) -> xr.Dataset:
    """The ``bearings.nc`` Dataset from the rigid sweep `rigid` (dims speed, crank_angle)."""
    spec = engine.section("bearings")
    if spec is None:
        raise CranktrainError("bearings: the engine file has no [bearings] section")
    if any(len(c.pistons) != 1 for c in engine.cylinders):
        raise CranktrainError("bearings: big-end bearings need one piston per crankpin")
    speeds = rigid["speed"].values
    theta_deg = rigid["crank_angle"].values
    names, kinds, geos = [], [], []
    per_angle = {
        k: []
        for k in (
            "orbit_x",
            "orbit_y",
            "eccentricity_ratio",
            "film_thickness_min",
            "film_thickness_min_angle",
            "film_thickness_min_angle_journal",
            "peak_film_pressure",
            "friction_power",
            "load_x",
            "load_y",
            "load_journal_x",
            "load_journal_y",
        )
    }
    per_speed = {
        k: []
        for k in (
            "min_film_thickness",
            "min_film_thickness_angle",
            "min_film_thickness_grid_error",
            "max_film_pressure",
            "mean_friction_power",
            "periodicity",
            "samples_beyond_table",
        )
    }
    starts: dict[str, np.ndarray] = {}  # each bearing's orbit starts where the last speed's did
    for ks in range(speeds.size):
        rows = {k: [] for k in per_angle}
        rows_s = {k: [] for k in per_speed}
        worst = None
        for name, kind, geo, load, wj, wb, rel in bearing_cases(engine, rigid, ks):
            if ks == 0:
                names.append(name)
                kinds.append(kind)
                geos.append(geo)
            t = np.radians(theta_deg - theta_deg[0]) / wj
            fine = DynamicBearing(geo.diameter / 2, geo.width, geo.clearance, spec.viscosity)
            o = _orbit(fine, t, load, wj, wb, starts.get(name), name)
            starts[name] = o.eccentricity[0] / geo.clearance
            i = int(np.argmin(o.h_min))
            if worst is None or o.h_min[i] < worst[0]:
                worst = (o.h_min[i], len(rows_s["min_film_thickness"]), geo, t, load, wj, wb, name)
            rows["orbit_x"].append(o.eccentricity[:, 0])
            rows["orbit_y"].append(o.eccentricity[:, 1])
            rows["eccentricity_ratio"].append(o.eccentricity_ratio)
            rows["film_thickness_min"].append(o.h_min)
            rows["film_thickness_min_angle"].append(np.degrees(o.h_min_angle) % 360)
            rows["film_thickness_min_angle_journal"].append(np.degrees(o.h_min_angle - rel) % 360)
            rows["peak_film_pressure"].append(o.p_max)
            rows["friction_power"].append(o.friction_power)
            rows["load_x"].append(load[:, 0])
            rows["load_y"].append(load[:, 1])
            lj = _rot(load, rel)
            rows["load_journal_x"].append(lj[:, 0])
            rows["load_journal_y"].append(lj[:, 1])
            rows_s["min_film_thickness"].append(o.h_min[i])
            rows_s["min_film_thickness_angle"].append(theta_deg[i])
            rows_s["max_film_pressure"].append(np.max(o.p_max))
            rows_s["mean_friction_power"].append(o.mean_friction_power)
            rows_s["periodicity"].append(o.periodicity)
            rows_s["samples_beyond_table"].append(o.beyond_table)
        # the grid error of the thinnest film at this speed (the one a verdict rests on)
        h, k, geo, t, load, wj, wb, name = worst
        coarse = DynamicBearing(
            geo.diameter / 2, geo.width, geo.clearance, spec.viscosity, COARSE_GRID
        )
        oc = _orbit(coarse, t, load, wj, wb, starts[name], name)
        err = np.full(len(rows_s["min_film_thickness"]), np.nan)
        err[k] = abs(h - np.min(oc.h_min))
        rows_s["min_film_thickness_grid_error"] = list(err)
        for k in per_angle:
            per_angle[k].append(np.stack(rows[k]))
        for k in per_speed:
            per_speed[k].append(np.asarray(rows_s[k]))
    dims3, dims2 = ("speed", "bearing", "crank_angle"), ("speed", "bearing")
    data = {
        k: (dims3, np.stack(v), {"units": _UNITS[k], "long_name": _LONG[k]})
        for k, v in per_angle.items()
    }
    data.update(
        {
            k: (dims2, np.stack(v), {"units": _UNITS[k], "long_name": _LONG[k]})
            for k, v in per_speed.items()
        }
    )
    for k, attr in (("diameter", "diameter"), ("width", "width"), ("clearance", "clearance")):
        data[k] = (
            ("bearing",),
            np.array([getattr(g, attr) for g in geos]),
            {
                "units": "m",
                "long_name": f"bearing {attr}" + (" (radial)" if k == "clearance" else ""),
            },
        )
    attrs = {"oil_viscosity": spec.viscosity, "oil_viscosity_units": "Pa s"}
    if spec.min_film_thickness is not None:
        attrs["min_film_thickness_limit"] = spec.min_film_thickness
        attrs["min_film_thickness_limit_units"] = "m"
    if spec.oil_temperature is not None:
        attrs["oil_temperature"] = spec.oil_temperature
        attrs["oil_temperature_units"] = "K"
    return xr.Dataset(
        data,
        coords={
            "speed": ("speed", speeds, {"units": "rad/s", "long_name": "crank speed"}),
            "speed_rpm": (
                "speed",
                speeds * 30 / math.pi,
                {"units": "rpm", "long_name": "crank speed"},
            ),
            "crank_angle": ("crank_angle", theta_deg, dict(rigid["crank_angle"].attrs)),
            "bearing": ("bearing", names),
            "bearing_kind": ("bearing", kinds),
        },
        attrs=attrs,
    )


_UNITS = {
    "orbit_x": "m",
    "orbit_y": "m",
    "eccentricity_ratio": "1",
    "film_thickness_min": "m",
    "film_thickness_min_angle": "deg",
    "film_thickness_min_angle_journal": "deg",
    "peak_film_pressure": "Pa",
    "friction_power": "W",
    "load_x": "N",
    "load_y": "N",
    "load_journal_x": "N",
    "load_journal_y": "N",
    "min_film_thickness": "m",
    "min_film_thickness_angle": "deg",
    "min_film_thickness_grid_error": "m",
    "max_film_pressure": "Pa",
    "mean_friction_power": "W",
    "periodicity": "1",
    "samples_beyond_table": "1",
}
_LONG = {
    "orbit_x": "journal-centre displacement from the bearing centre, bearing frame x",
    "orbit_y": "journal-centre displacement from the bearing centre, bearing frame y",
    "eccentricity_ratio": "journal eccentricity over the radial clearance",
    "film_thickness_min": "minimum oil-film thickness c (1 - eps)",
    "film_thickness_min_angle": "bearing-frame angle of the minimum film from +x, about +z",
    "film_thickness_min_angle_journal": "journal-frame angle of the minimum film from +x, about +z",
    "peak_film_pressure": "peak oil-film pressure",
    "friction_power": "film shear power of the journal relative to the shell, -T_j (w_j - w_b)",
    "load_x": "force of the journal on the bearing, bearing frame x",
    "load_y": "force of the journal on the bearing, bearing frame y",
    "load_journal_x": "force of the journal on the bearing, journal frame x",
    "load_journal_y": "force of the journal on the bearing, journal frame y",
    "min_film_thickness": "minimum oil-film thickness over the cycle",
    "min_film_thickness_angle": "crank angle of the minimum film over the cycle",
    "min_film_thickness_grid_error": "|minimum film of the default film grid - that of a grid twice as coarse|, thinnest-film bearing of the speed only (else NaN)",
    "max_film_pressure": "largest peak film pressure over the cycle",
    "mean_friction_power": "cycle-mean friction power",
    "periodicity": "orbit closure |x(T) - x(0)| over the radial clearance",
    "samples_beyond_table": "crank angles with the eccentricity beyond the film table",
}


def stage_bearings(ctx) -> None:
    """``bearings.nc`` when the engine file has a ``[bearings]`` section (after the rigid
    sweep, whose loads it takes)."""
    if ctx.engine.section("bearings") is None or "rigid_sweep" not in ctx.results:
        return
    from cranktrain.study.stage_cache import dataset_stage

    dataset_stage(
        ctx,
        "bearings",
        lambda: bearing_analysis(ctx.engine, ctx.results["rigid_sweep"]),
        depends=("rigid_sweep",),
        grid=(TABLE_GRID, COARSE_GRID),
    )
