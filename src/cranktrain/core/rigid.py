"""The rigid crank-train analysis: kinematics, forces, torque, bearing loads and balance of a whole
engine over one working cycle, at one or many constant speeds, as one labelled xarray Dataset.

Everything is linear in the gas force and in ``ω²`` once the unit-speed kinematics are known, so
the whole speed sweep is a handful of broadcast array operations over
``(speed, cylinder, crank_angle)``; no time integration is involved.  The variable names, units
and sign conventions are the results contract of ``cranktrain rigid`` (see
``docs/engine-file.md`` for the frames; the docstrings of :mod:`cranktrain.core.forces`,
:mod:`cranktrain.core.bearings` and :mod:`cranktrain.core.balance` for the equations).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import xarray as xr

from cranktrain.core.balance import (
    block_loads,
    default_reference_position,
    free_inertia_loads,
    load_order_amplitudes,
    order_spectrum,
)
from cranktrain.core.bearings import main_bearing_forces
from cranktrain.core.forces import cylinder_frame, slider_crank_forces, unit_motion
from cranktrain.core.torque import indicated_work, speed_irregularity
from cranktrain.errors import CranktrainError, PressureDataError
from cranktrain.spec.engine import Engine
from cranktrain.xarray_startup import defer_dask_and_pint

defer_dask_and_pint()  # xarray's checks import neither until something else has

#: Default crank-angle resolution [deg].
DEFAULT_RESOLUTION = 1.0
#: Most crank angles of one cycle (0.05 deg in a four-stroke cycle): the analysis keeps arrays of
#: (speed, cylinder, angle), and a finer grid changes no result.
MAX_ANGLES = 14400

_ATTRS = {
    "speed": ("rad/s", "crank speed"),
    "speed_rpm": ("rpm", "crank speed"),
    "crank_angle": (
        "deg",
        "crank angle of throw 1 from +y in the direction of rotation, 0 = cylinder 1 firing TDC "
        "(of an upright cylinder 1; a tilted one fires at its axis angle)",
    ),
    "cylinder": ("1", "cylinder number"),
    "piston": ("1", "piston number"),
    "piston_cylinder": ("1", "cylinder of the piston"),
    "bearing": ("1", "main bearing number, from the free end"),
    "bearing_position": ("m", "axial position of the main bearing"),
    "order": ("1", "engine order (harmonic of the crank speed)"),
    "piston_position": ("m", "piston position from TDC, positive down the bore"),
    "piston_velocity": ("m/s", "piston velocity, positive down the bore"),
    "piston_acceleration": ("m/s^2", "piston acceleration, positive down the bore"),
    "rod_angle": (
        "rad",
        "connecting-rod angle to the cylinder axis, positive with the big end on the side the crankpin moves to after TDC",
    ),
    "rod_angular_velocity": ("rad/s", "time derivative of rod_angle"),
    "rod_angular_acceleration": ("rad/s^2", "second time derivative of rod_angle"),
    "cylinder_pressure": ("Pa", "absolute cylinder pressure"),
    "gas_force": (
        "N",
        "gas force on the piston, bore area x (cylinder - crankcase pressure), positive down the bore",
    ),
    "inertia_force": (
        "N",
        "inertia force of the reciprocating mass (piston group + rod small-end share), -m x'', positive down the bore",
    ),
    "rod_force": ("N", "connecting-rod axial force at the big end, positive in compression"),
    "side_force": (
        "N",
        "piston side thrust on the cylinder wall, positive on the major-thrust side",
    ),
    "crankpin_force_tangential": (
        "N",
        "force of the rod on the crankpin, tangential, positive in the direction of rotation",
    ),
    "crankpin_force_radial": (
        "N",
        "force of the rod on the crankpin, radial, positive outward from the crank axis",
    ),
    "piston_pin_force": ("N", "magnitude of the piston-pin force"),
    "cylinder_torque": (
        "N m",
        "torque of the cylinder on the crankshaft, positive in the direction of rotation",
    ),
    "torque": ("N m", "total crank torque (gas + inertia), positive in the direction of rotation"),
    "inertia_torque": ("N m", "total crank torque of the moving masses alone (no gas)"),
    "mean_torque": ("N m", "cycle-mean crank torque"),
    "indicated_work": ("J", "indicated work per cycle, closed integral of p dV"),
    "cylinder_imep": ("Pa", "indicated mean effective pressure of the cylinder"),
    "imep": ("Pa", "indicated mean effective pressure of the engine"),
    "speed_irregularity": (
        "1",
        "cyclic speed irregularity (w_max - w_min) / w_mean for the flywheel + crankshaft inertia",
    ),
    "main_bearing_force_x": ("N", "force of the crankshaft on the main bearing, block x"),
    "main_bearing_force_y": ("N", "force of the crankshaft on the main bearing, block y (up)"),
    "main_bearing_force": ("N", "magnitude of the main-bearing force"),
    "free_force_x": ("N", "free inertia force on the block, x"),
    "free_force_y": ("N", "free inertia force on the block, y"),
    "free_moment_x": ("N m", "free inertia moment on the block about x (pitch)"),
    "free_moment_y": ("N m", "free inertia moment on the block about y (yaw)"),
    "free_force_amplitude": (
        "N",
        "free force on the block by order (largest magnitude of the order's ellipse)",
    ),
    "free_moment_amplitude": (
        "N m",
        "free pitch/yaw moment on the block by order (largest magnitude)",
    ),
    "residual_force_amplitude": (
        "N",
        "free force on the block by order with the balance shafts (largest magnitude)",
    ),
    "residual_moment_amplitude": (
        "N m",
        "free pitch/yaw moment on the block by order with the balance shafts (largest magnitude)",
    ),
    "roll_moment_amplitude": (
        "N m",
        "roll moment on the block (reaction of the crank torque) by order",
    ),
}


def _attrs(name: str) -> dict:
    units, long_name = _ATTRS[name]
    return {"units": units, "long_name": long_name}


PressureInput = np.ndarray | Callable[[float, np.ndarray], np.ndarray] | None


def crank_angle_grid(
    engine: Engine, resolution: float = DEFAULT_RESOLUTION, field: str = "resolution"
) -> np.ndarray:
    """Uniform periodic crank-angle grid over one cycle [deg], end point excluded; errors name
    `field` (the command line passes its option)."""
    cycle_deg = math.degrees(engine.cycle_angle)
    if not (resolution > 0 and math.isfinite(resolution)):
        raise CranktrainError(f"{field}: must be positive, got {resolution!r} deg")
    if cycle_deg / resolution > MAX_ANGLES + 0.5:
        raise CranktrainError(
            f"{field}: {resolution:g} deg gives {cycle_deg / resolution:.3g} crank angles per "
            f"cycle; at most {MAX_ANGLES} ({cycle_deg / MAX_ANGLES:g} deg) are allowed"
        )
    n = round(cycle_deg / resolution)
    if n < 8 or abs(n * resolution - cycle_deg) > 1e-9 * cycle_deg:
        raise CranktrainError(
            f"{field}: {resolution:g} deg must divide the {cycle_deg:g} deg cycle into at least 8 steps"
        )
    return np.arange(n) * (cycle_deg / n)


def _pressures(
    engine: Engine, omega: np.ndarray, theta: np.ndarray, pressure: PressureInput
) -> np.ndarray:
    n_cyl = len(engine.cylinders)
    shape = (omega.size, n_cyl, theta.size)
    if pressure is None:
        from cranktrain.core.pressure import gas_pressure_traces

        p = gas_pressure_traces(engine, omega, theta)
    elif callable(pressure):
        p = np.stack([np.asarray(pressure(float(w), theta), dtype=float) for w in omega])
    else:
        p = np.asarray(pressure, dtype=float)
    p = np.broadcast_to(p, shape) if p.ndim < 3 else p
    if p.shape != shape:
        raise PressureDataError(
            f"pressure: expected shape {shape} (speed, cylinder, crank_angle), got {p.shape}"
        )
    if not np.all(np.isfinite(p)):
        raise PressureDataError("pressure: contains NaN or infinite values")
    return p


def cylinder_torque_terms(
    engine: Engine, resolution: float = DEFAULT_RESOLUTION, *, motored=()
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Each cylinder's torque on the crankshaft as terms that do not depend on the speed.

    The torque is linear in the gas force and in ``ω²`` (module docstring), and the engine
    file's pressure is linear in speed between its operating points
    (:func:`cranktrain.core.pressure.speed_weights`, constant outside them), so at any speed ω

    .. math:: T_c(\\omega, \\theta) = \\sum_j w_j(\\omega)\\, G_{c,j}(\\theta) + \\omega^2 H_c(\\theta)

    with :math:`G_{c,j}` the torque of the gas force of operating point j alone (no inertia)
    and :math:`H_c` the torque of the moving masses at 1 rad/s (no gas).  This is
    ``rigid_analysis(...)["cylinder_torque"]`` at every speed to round-off, for the price of
    one speed per operating point: a speed sweep of thousands of speeds needs no rigid
    analysis per speed (the torsional analysis takes the order harmonics of these terms).

    Parameters
    ----------
    engine : Engine
        Push-rod pistons only (as :func:`rigid_analysis`).
    resolution : float
        Crank-angle step [deg]; must divide the cycle.
    motored : collection of int
        ``Cylinder.index`` of misfiring cylinders: their gas torque is that of the motored
        pressure (:func:`cranktrain.core.pressure.motored_source_pressure`).

    Returns
    -------
    point_speeds : array (point,)
        Speeds of the engine file's pressure operating points [rad/s] (the ``w_j``'s nodes).
    gas : array (point, cylinder, crank_angle)
        :math:`G_{c,j}` [N m].
    inertia : array (cylinder, crank_angle)
        :math:`H_c` [N m s²].
    crank_angle : array (crank_angle,)
        The grid [deg], 0 = throw 1 along +y (cylinder 1's firing TDC when it is upright), end
        point excluded.
    """
    from cranktrain.core.pressure import gas_pressure_traces

    _push_rods_only(engine)
    theta_deg = crank_angle_grid(engine, resolution)
    theta = np.radians(theta_deg)
    point_speeds = np.array([op.speed for op in engine.pressure], dtype=float)
    # at its own speed an operating point's weight is 1 and every other's 0
    p_cyl = gas_pressure_traces(engine, point_speeds, theta, motored=tuple(motored))
    gas = np.zeros((point_speeds.size, len(engine.cylinders), theta.size))
    inertia = np.zeros((len(engine.cylinders), theta.size))
    zero = np.zeros(theta.size)
    for ci, cyl in enumerate(engine.cylinders):
        for p in cyl.pistons:
            phi = theta - p.throw_angle - p.axis_angle
            motion = unit_motion(p, phi)
            fg = cyl.area * (p_cyl[:, ci, :] - engine.crankcase_pressure)
            gas[:, ci, :] += slider_crank_forces(p, phi, 0.0, fg, motion=motion).torque
            inertia[ci] += slider_crank_forces(p, phi, 1.0, zero, motion=motion).torque
    return point_speeds, gas, inertia, theta_deg


def _push_rods_only(engine: Engine) -> None:
    pull = [
        f"cylinder {c.index} {p.name}"
        for c in engine.cylinders
        for p in c.pistons
        if p.linkage == "pull"
    ]
    if pull:
        raise CranktrainError(
            f"rigid_analysis handles push-rod pistons only; {', '.join(pull)} use pull rods: use "
            "cranktrain.core.opposed.analysis.opposed_analysis (the `rigid` command does so for opposed-piston engines)"
        )


def rigid_analysis(
    engine: Engine,
    speeds,
    resolution: float = DEFAULT_RESOLUTION,
    *,
    pressure: PressureInput = None,
    inertia: float | None = None,
    max_order: float = 12.0,
    reference_position: float | None = None,
) -> xr.Dataset:
    """Rigid crank-train analysis at constant crank speed(s).

    Parameters
    ----------
    engine : Engine
    speeds : float or array_like
        Crank speed(s) [rad/s].  A scalar gives a Dataset without a ``speed`` dimension (``speed``
        is then a scalar coordinate); a sequence gives a ``speed`` dimension.
    resolution : float
        Crank-angle step [deg]; must divide the cycle (720 deg four-stroke, 360 deg two-stroke).
    pressure : ndarray or callable, optional
        Absolute cylinder pressures [Pa] on the grid, shape ``(n_speed, n_cylinder, n_theta)`` or
        ``(n_cylinder, n_theta)`` (same at every speed), or ``f(omega, theta_rad) -> (n_cylinder,
        n_theta)``.  Default: the engine file's pressure source
        (:func:`cranktrain.core.pressure.gas_pressure_traces`).
    inertia : float, optional
        Rotating inertia [kg m²] for the speed irregularity (default: flywheel + crankshaft).
    max_order : float
        Highest order kept in the balance outputs.
    reference_position : float, optional
        Axial position [m] about which free moments are taken (default: middle of the cylinders).

    Returns
    -------
    xarray.Dataset
        Coordinates ``speed`` [rad/s] (+ ``speed_rpm``), ``cylinder``, ``crank_angle`` [deg],
        ``bearing`` (+ ``bearing_position`` [m]), ``order``; variables as listed in the module's
        ``_ATTRS`` table, each with ``units`` and ``long_name``.  Engines with several pistons per
        cylinder give the per-piston variables a ``piston`` dimension instead of ``cylinder``.

    Examples
    --------
    >>> from cranktrain.spec import load_engine
    >>> ds = rigid_analysis(load_engine("three-cylinder"), 3800 * np.pi / 30)
    >>> ds["cylinder_torque"].dims
    ('cylinder', 'crank_angle')
    >>> bool(ds["mean_torque"] > 0)
    True
    """
    _push_rods_only(engine)
    scalar = np.ndim(speeds) == 0
    omega = np.atleast_1d(np.asarray(speeds, dtype=float))
    if omega.ndim != 1 or omega.size == 0 or not np.all(np.isfinite(omega)) or np.any(omega <= 0):
        raise CranktrainError("speeds: need one or more positive, finite crank speeds [rad/s]")
    theta_deg = crank_angle_grid(engine, resolution)
    theta = np.radians(theta_deg)
    cycle = engine.cycle_angle
    n_s, n_t = omega.size, theta.size
    w = omega[:, None]

    cylinders = engine.cylinders
    n_cyl = len(cylinders)
    p_cyl = _pressures(engine, omega, theta, pressure)  # (n_s, n_cyl, n_t)

    pistons = [(ci, cyl, p) for ci, cyl in enumerate(cylinders) for p in cyl.pistons]
    n_p = len(pistons)
    per_piston = {
        k: np.empty((n_s, n_p, n_t))
        for k in (
            "gas_force",
            "inertia_force",
            "rod_force",
            "side_force",
            "crankpin_force_tangential",
            "crankpin_force_radial",
            "piston_pin_force",
            "piston_velocity",
            "piston_acceleration",
            "rod_angular_velocity",
            "rod_angular_acceleration",
        )
    }
    position = np.empty((n_p, n_t))
    rod_angle = np.empty((n_p, n_t))
    cyl_torque = np.zeros((n_s, n_cyl, n_t))
    inertia_torque = np.zeros((n_s, n_t))
    crankpin_xy = np.empty((n_s, n_p, 2, n_t))
    volume_rate = np.zeros((n_cyl, n_t))
    motions = []
    for j, (ci, cyl, p) in enumerate(pistons):
        phi = theta - p.throw_angle - p.axis_angle
        motion = unit_motion(p, phi)
        motions.append(motion)
        fg = cyl.area * (p_cyl[:, ci, :] - engine.crankcase_pressure)
        f = slider_crank_forces(p, phi, w, fg, motion=motion)
        f_inertia = slider_crank_forces(p, phi, 1.0, np.zeros(n_t), motion=motion)
        for key in (
            "gas_force",
            "inertia_force",
            "rod_force",
            "side_force",
            "crankpin_force_tangential",
            "crankpin_force_radial",
            "piston_pin_force",
        ):
            per_piston[key][:, j, :] = getattr(f, key)
        per_piston["piston_velocity"][:, j, :] = motion.velocity * w
        per_piston["piston_acceleration"][:, j, :] = motion.acceleration * w**2
        per_piston["rod_angular_velocity"][:, j, :] = motion.rod_angular_velocity * w
        per_piston["rod_angular_acceleration"][:, j, :] = motion.rod_angular_acceleration * w**2
        position[j] = motion.position
        rod_angle[j] = motion.rod_angle
        cyl_torque[:, ci, :] += f.torque
        inertia_torque += f_inertia.torque[None, :] * w**2
        a_vec, n_vec = cylinder_frame(p.axis_angle)
        crankpin_xy[:, j, 0, :] = (
            f.crankpin_force_axis * a_vec[0] + f.crankpin_force_normal * n_vec[0]
        )
        crankpin_xy[:, j, 1, :] = (
            f.crankpin_force_axis * a_vec[1] + f.crankpin_force_normal * n_vec[1]
        )
        volume_rate[ci] += cyl.area * motion.velocity  # dV/dθ [m³/rad]

    torque = cyl_torque.sum(axis=1)
    work = indicated_work(p_cyl, volume_rate[None], cycle)  # (n_s, n_cyl)
    swept = np.array([c.swept_volume for c in cylinders])
    j_rot = engine.flywheel_inertia + engine.crankshaft_inertia if inertia is None else inertia
    irregularity = speed_irregularity(torque, cycle, j_rot, omega)

    bearing_f = main_bearing_forces(
        engine, theta, omega, crankpin_xy, [cyl.position for _, cyl, _ in pistons]
    )

    z_ref = default_reference_position(engine) if reference_position is None else reference_position
    unit_force, unit_moment = free_inertia_loads(engine, theta, z_ref, motions)
    w2 = omega[:, None] ** 2
    orders, f_amp, m_amp = load_order_amplitudes(unit_force, unit_moment, cycle)
    if engine.balance_shafts:  # they load the block only: main bearings do not see them
        _, rf_amp, rm_amp = load_order_amplitudes(
            *block_loads(engine, theta, z_ref, motions=motions), cycle
        )
    _, roll = order_spectrum(-torque, cycle, axis=-1)
    keep = orders <= max_order + 1e-9
    roll_amp = np.abs(roll[:, keep])
    roll_amp[:, 0] = np.abs(roll[:, 0].real)

    single = n_p == n_cyl
    pdim = "cylinder" if single else "piston"
    s3, s2 = ("speed", pdim, "crank_angle"), (pdim, "crank_angle")

    def var(name, dims, values):
        if scalar and dims[0] == "speed":  # one speed given as a scalar: no speed dimension
            dims, values = dims[1:], values[0]
        return xr.Variable(dims, values, attrs=_attrs(name))

    data = {
        "piston_position": var("piston_position", s2, position),
        "piston_velocity": var("piston_velocity", s3, per_piston["piston_velocity"]),
        "piston_acceleration": var("piston_acceleration", s3, per_piston["piston_acceleration"]),
        "rod_angle": var("rod_angle", s2, rod_angle),
        "rod_angular_velocity": var("rod_angular_velocity", s3, per_piston["rod_angular_velocity"]),
        "rod_angular_acceleration": var(
            "rod_angular_acceleration", s3, per_piston["rod_angular_acceleration"]
        ),
        "cylinder_pressure": var("cylinder_pressure", ("speed", "cylinder", "crank_angle"), p_cyl),
    }
    for key in (
        "gas_force",
        "inertia_force",
        "rod_force",
        "side_force",
        "crankpin_force_tangential",
        "crankpin_force_radial",
        "piston_pin_force",
    ):
        data[key] = var(key, s3, per_piston[key])
    data.update(
        {
            "cylinder_torque": var(
                "cylinder_torque", ("speed", "cylinder", "crank_angle"), cyl_torque
            ),
            "torque": var("torque", ("speed", "crank_angle"), torque),
            "inertia_torque": var("inertia_torque", ("speed", "crank_angle"), inertia_torque),
            "mean_torque": var("mean_torque", ("speed",), torque.mean(axis=-1)),
            "indicated_work": var("indicated_work", ("speed", "cylinder"), work),
            "cylinder_imep": var("cylinder_imep", ("speed", "cylinder"), work / swept),
            "imep": var("imep", ("speed",), work.sum(axis=1) / swept.sum()),
            "speed_irregularity": var("speed_irregularity", ("speed",), irregularity),
            "main_bearing_force_x": var(
                "main_bearing_force_x", ("speed", "bearing", "crank_angle"), bearing_f[:, :, 0]
            ),
            "main_bearing_force_y": var(
                "main_bearing_force_y", ("speed", "bearing", "crank_angle"), bearing_f[:, :, 1]
            ),
            "main_bearing_force": var(
                "main_bearing_force",
                ("speed", "bearing", "crank_angle"),
                np.hypot(bearing_f[:, :, 0], bearing_f[:, :, 1]),
            ),
            "free_force_x": var("free_force_x", ("speed", "crank_angle"), w2 * unit_force[0]),
            "free_force_y": var("free_force_y", ("speed", "crank_angle"), w2 * unit_force[1]),
            "free_moment_x": var("free_moment_x", ("speed", "crank_angle"), w2 * unit_moment[0]),
            "free_moment_y": var("free_moment_y", ("speed", "crank_angle"), w2 * unit_moment[1]),
            "free_force_amplitude": var(
                "free_force_amplitude", ("speed", "order"), w2 * f_amp[keep]
            ),
            "free_moment_amplitude": var(
                "free_moment_amplitude", ("speed", "order"), w2 * m_amp[keep]
            ),
            "roll_moment_amplitude": var("roll_moment_amplitude", ("speed", "order"), roll_amp),
        }
    )
    if engine.balance_shafts:
        for key, amp in (
            ("residual_force_amplitude", rf_amp),
            ("residual_moment_amplitude", rm_amp),
        ):
            data[key] = var(key, ("speed", "order"), w2 * amp[keep])
    coords = {
        "speed": var("speed", ("speed",), omega),
        "speed_rpm": var("speed_rpm", ("speed",), omega * 30.0 / np.pi),
        "crank_angle": xr.Variable(("crank_angle",), theta_deg, attrs=_attrs("crank_angle")),
        "cylinder": xr.Variable(
            ("cylinder",), np.array([c.index for c in cylinders]), attrs=_attrs("cylinder")
        ),
        "bearing": xr.Variable(
            ("bearing",),
            np.arange(1, len(engine.main_bearing_positions) + 1),
            attrs=_attrs("bearing"),
        ),
        "bearing_position": xr.Variable(
            ("bearing",),
            np.asarray(engine.main_bearing_positions),
            attrs=_attrs("bearing_position"),
        ),
        "order": xr.Variable(("order",), orders[keep], attrs=_attrs("order")),
    }
    if not single:
        coords["piston"] = xr.Variable(("piston",), np.arange(1, n_p + 1), attrs=_attrs("piston"))
        coords["piston_cylinder"] = xr.Variable(
            ("piston",),
            np.array([cyl.index for _, cyl, _ in pistons]),
            attrs=_attrs("piston_cylinder"),
        )
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(
        {
            "title": f"cranktrain rigid crank-train analysis: {engine.name}",
            "engine": engine.name,
            "engine_source_hash": engine.source_hash,
            "cycle": engine.cycle,
            "resolution_deg": float(theta_deg[1] - theta_deg[0]),
            "rotating_inertia": float(j_rot),
            "moment_reference_position": float(z_ref),
            "cylinder_1_firing_tdc_deg": float(np.degrees(engine.cylinders[0].firing_angle)),
            "conventions": (
                "SI units; block frame: crankshaft turns at +omega about z, y up along an upright cylinder, "
                "x = y cross z; crank_angle 0 = throw 1 along +y (cylinder 1 firing TDC if upright); forces on the crankpin are those of the rod, "
                "bearing forces those of the crankshaft on the block; free forces and moments are inertia only"
            ),
        }
    )
    return ds
