"""Cylinder pressure over the working cycle from the engine file's sources: measured traces
(CSV, :mod:`cranktrain.core.pressure_trace`), the Wiebe model, Gaussian sums.

Conventions: ``alpha`` [rad] is the crank angle relative to a cylinder's own firing TDC; the
cylinder fires at the engine crank angle ``theta = cylinder.firing_angle``, so
``alpha = theta - firing_angle``.  Every trace is periodic in the cycle angle ``C`` (``4π``
four-stroke, ``2π`` two-stroke) and is stored on ``[-C/2, C/2)``.  Pressures are absolute [Pa].

Entry points for the rigid crank train: :func:`cylinder_pressure` (one cylinder, any angles)
and :func:`gas_pressure_traces` (all cylinders on a common ``theta`` grid).  Between the
engine file's operating points the pressure is interpolated linearly in speed; outside them
the nearest point is used.  Nothing is cached: a CSV source is read at each call.
"""

from __future__ import annotations

import math

import numpy as np

from cranktrain.core.gaussian_fit import periodic_gaussian_sum
from cranktrain.core.kinematics import slider_crank
from cranktrain.core.pressure_trace import PressureTrace, read_pressure_csv, wrap_angle
from cranktrain.core.wiebe import wiebe_pressure
from cranktrain.spec.engine import CsvTrace, Cylinder, Engine, GaussianModel, WiebeModel


def cylinder_volume(cylinder: Cylinder, alpha) -> np.ndarray:
    """Cylinder volume [m³] at crank angles ``alpha`` [rad] relative to its firing TDC.

    .. math:: V = V_c + A \\sum_k x_k(\\theta - \\psi_k - \\gamma_k),\\quad \\theta = \\theta_f + \\alpha,
              \\quad V_c = V_s / (\\varepsilon - 1)

    with the exact slider-crank piston positions ``x_k`` (one piston, or both pistons of an
    opposed-piston cylinder), bore area ``A`` and ``V_s`` the sum of the pistons' swept volumes.
    A cylinder with a pull-rod piston (opposed-piston outer piston) takes its volume from
    :class:`cranktrain.core.opposed.model.OpposedGeometry`, which knows both linkages.
    """
    alpha = np.asarray(alpha, dtype=float)
    if any(p.linkage == "pull" for p in cylinder.pistons):
        from cranktrain.core.opposed.model import geometry_from_cylinder

        p1 = cylinder.pistons[0]  # the model's angle is the inner piston's local crank angle
        return geometry_from_cylinder(cylinder).volume(
            cylinder.firing_angle + alpha - p1.throw_angle - p1.axis_angle
        )
    x = np.zeros_like(alpha)
    for p in cylinder.pistons:
        phi = cylinder.firing_angle + alpha - p.throw_angle - p.axis_angle
        x = x + slider_crank(phi, p.crank_radius, p.rod.length, 1.0, p.pin_offset).position
    return cylinder.clearance_volume + cylinder.area * x


def _cylinder(engine: Engine, cylinder_index: int) -> Cylinder:
    for c in engine.cylinders:
        if c.index == cylinder_index:
            return c
    raise ValueError(
        f"no cylinder {cylinder_index!r} (cylinders are numbered 1..{len(engine.cylinders)})"
    )


def source_pressure(
    engine: Engine, cylinder: Cylinder, source, alpha, method: str = "cubic"
) -> np.ndarray:
    """Absolute pressure [Pa] of one pressure source (one operating point) at ``alpha`` [rad]."""
    cycle = engine.cycle_angle
    if isinstance(source, WiebeModel):
        return wiebe_pressure(source, alpha, lambda a: cylinder_volume(cylinder, a), cycle)
    if isinstance(source, CsvTrace):
        trace = read_pressure_csv(
            source.path,
            cycle,
            angle_column=source.angle_column,
            pressure_column=source.pressure_column,
            pressure_scale=source.pressure_scale,
            decimal=source.decimal,
        )
        return trace(alpha, method)
    if isinstance(source, GaussianModel):
        values = periodic_gaussian_sum(
            wrap_angle(alpha, cycle), source.a, source.b, source.c, cycle, source.offset
        )
        if source.quantity == "gas_force":
            return values / cylinder.area + engine.crankcase_pressure
        return values
    raise TypeError(f"unknown pressure source {type(source).__name__}")


#: Polytropic exponent of the motored trace of a measured or fitted pressure source.
MOTORED_EXPONENT = 1.35


def motored_source_pressure(
    engine: Engine, cylinder: Cylinder, source, alpha, method: str = "cubic"
) -> np.ndarray:
    r"""Absolute pressure [Pa] of a misfiring (motored) cylinder at ``alpha`` [rad]: compression
    and expansion without combustion.

    A Wiebe source is evaluated with ``heat_release = 0`` and its compression exponent for the
    expansion and the (now heat-free) combustion interval too, so that the closed part of the
    cycle is one reversible polytrope through TDC (no net work; its gas exchange, and so its
    pumping loop, stay).  Any other source (measured trace, Gaussian fit) has no model of its
    compression, so its pressure at the compression's BDC (α = −π), p_BDC, is compressed and
    re-expanded polytropically, :math:`p = p_{BDC}(V(-\pi)/V(\alpha))^{1.35}` on
    [−π, π], and held at p_BDC over the gas exchange (four-stroke)."""
    import dataclasses

    if isinstance(source, WiebeModel):
        n_c = source.polytropic_compression
        motored = dataclasses.replace(source, heat_release=0.0, polytropic_expansion=n_c, gamma=n_c)
        return source_pressure(engine, cylinder, motored, alpha, method)
    alpha = np.asarray(alpha, dtype=float)
    cycle = engine.cycle_angle
    p_bdc = float(source_pressure(engine, cylinder, source, np.array([-math.pi]), method)[0])
    v_bdc = float(cylinder_volume(cylinder, np.array([-math.pi]))[0])
    w = wrap_angle(alpha, cycle)
    p = p_bdc * (v_bdc / cylinder_volume(cylinder, w)) ** MOTORED_EXPONENT
    return np.where(np.abs(w) <= math.pi, np.maximum(p, p_bdc), p_bdc)


def speed_weights(point_speeds, speed) -> np.ndarray:
    """Weights (n_speed, n_points) interpolating linearly in speed between operating points,
    constant (nearest point) outside their range.  Speeds [rad/s]."""
    pts = np.asarray(point_speeds, dtype=float)
    s = np.atleast_1d(np.asarray(speed, dtype=float))
    eye = np.eye(pts.size)
    return np.stack([np.interp(s, pts, eye[j]) for j in range(pts.size)], axis=-1)


def cylinder_pressure(
    engine: Engine, cylinder_index: int, speed, alpha, *, method: str = "cubic", motored=False
) -> np.ndarray:
    """Absolute cylinder pressure [Pa] of one cylinder.

    Parameters
    ----------
    engine : Engine
    cylinder_index : int
        Cylinder number as in ``Cylinder.index`` (1-based, as in the firing order).
    speed : float or array_like
        Crank speed [rad/s]; pressures are interpolated linearly between the engine file's
        operating points and held constant outside them.
    alpha : array_like
        Crank angles relative to this cylinder's firing TDC [rad] (periodic in the cycle angle).
    method : {"cubic", "linear"}
        Periodic resampling of CSV traces.
    motored : bool
        The cylinder misfires: its motored pressure (:func:`motored_source_pressure`).
        Otherwise a cylinder whose ``combustion_scale`` ``s`` is not 1 has
        ``p_motored + s (p - p_motored)``: its pressure rise over the motored trace scaled
        (cylinder-to-cylinder variation, a weak cylinder; ``s = 0`` is the misfire).

    Returns
    -------
    numpy.ndarray
        Shape of ``alpha`` for a scalar speed, else ``(n_speed, *alpha.shape)``.

    Examples
    --------
    >>> from cranktrain.spec import load_engine
    >>> engine = load_engine("three-cylinder")
    >>> p = cylinder_pressure(engine, 1, 3800 * np.pi / 30, np.radians([-180.0, 0.0]))
    >>> bool(p[0] == 1e5), bool(p[1] > 20e5)
    (True, True)
    """
    cyl = _cylinder(engine, cylinder_index)
    alpha = np.asarray(alpha, dtype=float)
    points = engine.pressure
    weights = speed_weights([op.speed for op in points], speed)  # (n_speed, n_points)
    used = np.nonzero(np.any(weights != 0.0, axis=0))[0]
    source = motored_source_pressure if motored else source_pressure
    values = np.stack([source(engine, cyl, points[j].source, alpha, method) for j in used])
    if not motored and cyl.combustion_scale != 1.0:
        base = np.stack(
            [motored_source_pressure(engine, cyl, points[j].source, alpha, method) for j in used]
        )
        values = base + cyl.combustion_scale * (values - base)
    out = np.tensordot(weights[:, used], values, axes=(1, 0))
    return out[0] if np.ndim(speed) == 0 else out


def gas_pressure_traces(
    engine: Engine, speed, theta, *, method: str = "cubic", motored=()
) -> np.ndarray:
    """Absolute pressures [Pa] of all cylinders on an engine crank-angle grid.

    ``theta`` [rad] is the crank angle (throw 1 from top, :mod:`cranktrain.spec.engine`); cylinder ``k``
    (row ``k - 1``) sees ``alpha = theta - firing_angle_k``.  Returns ``(n_cylinder, n_theta)``
    for a scalar ``speed`` [rad/s], else ``(n_speed, n_cylinder, n_theta)``.  Cylinders whose
    ``index`` is in `motored` misfire (:func:`motored_source_pressure`).
    """
    theta = np.asarray(theta, dtype=float)
    rows = [
        cylinder_pressure(
            engine,
            c.index,
            speed,
            theta - c.firing_angle,
            method=method,
            motored=c.index in motored,
        )
        for c in engine.cylinders
    ]
    return np.stack(rows, axis=-2)


def pressure_trace(
    engine: Engine, cylinder_index: int, speed: float, n: int = 7200
) -> PressureTrace:
    """The cylinder pressure at one speed [rad/s] as a :class:`PressureTrace` on ``n`` uniform
    angles over one cycle (e.g. to write it with :func:`write_pressure_csv` or to fit it)."""
    cycle = engine.cycle_angle
    alpha = -cycle / 2 + cycle * np.arange(n) / n
    p = cylinder_pressure(engine, cylinder_index, speed, alpha)
    return PressureTrace(
        alpha=alpha,
        pressure=p,
        cycle_angle=cycle,
        source=f"{engine.name} cylinder {cylinder_index}",
    )


def indicated_work(engine: Engine, cylinder_index: int, speed: float, n: int = 7200) -> float:
    """Indicated work per cycle ``∮ p dV`` [J] of one cylinder (periodic trapezoidal rule on
    ``n`` uniform angles; ``dV/dalpha`` by central differences of the exact volume)."""
    cyl = _cylinder(engine, cylinder_index)
    cycle = engine.cycle_angle
    alpha = -cycle / 2 + cycle * np.arange(n) / n
    h = 1e-6
    dv = (cylinder_volume(cyl, alpha + h) - cylinder_volume(cyl, alpha - h)) / (2 * h)
    p = cylinder_pressure(engine, cylinder_index, speed, alpha)
    return float(np.sum(p * dv) * cycle / n)


def imep(engine: Engine, cylinder_index: int, speed: float, n: int = 7200) -> float:
    """Indicated mean effective pressure [Pa]: indicated work / swept volume."""
    return (
        indicated_work(engine, cylinder_index, speed, n)
        / _cylinder(engine, cylinder_index).swept_volume
    )
