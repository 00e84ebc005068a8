"""Rigid results of an opposed-piston engine over a speed range, as one xarray Dataset.

Combines :mod:`~cranktrain.core.opposed.torque` (exact loads), the cylinder pressure of
:mod:`cranktrain.core.pressure`, the closed-form mean-torque model and the balance figures.
The crankshaft is carried on two bearings, the first (free end, nose) and the last (flywheel
end) of ``engine.main_bearing_positions``; all loads of a cylinder act at its axial
``position``, counterweights at theirs.  A push-rod outer piston sits on a second, geared
crankshaft: its torque is added at a 1:1 ratio, its crankpin force is not carried by these
bearings.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from cranktrain.core.opposed.balance import (
    order_amplitudes,
    second_order_condition,
    two_bearing_split,
)
from cranktrain.core.opposed.mean_torque import (
    closed_form_mean_torque,
    exact_mean_torque,
    torque_coefficients,
)
from cranktrain.core.opposed.model import angle_grid, extreme_volume_angles, geometry_from_cylinder
from cranktrain.core.opposed.torque import axis_vectors, piston_loads
from cranktrain.errors import EngineSpecError


def gas_force_samples(engine, cylinder, speed: float, alpha) -> np.ndarray:
    """Net gas force ``(p - p_crankcase) A`` [N] of a cylinder at ``alpha`` [rad] from its firing TDC."""
    from cranktrain.core.pressure import cylinder_pressure

    p = cylinder_pressure(engine, cylinder.index, speed, np.asarray(alpha, dtype=float))
    return (p - engine.crankcase_pressure) * cylinder.area


def opposed_analysis(engine, speeds, n: int = 720) -> xr.Dataset:
    """Exact torques, forces, bearing loads, mean torque (exact and closed form) and balance.

    Parameters
    ----------
    engine : cranktrain.spec.engine.Engine
        Layout ``"opposed-piston"``, two-stroke.
    speeds : sequence of float
        Crank speeds [rad/s].
    n : int
        Crank angles per revolution.

    Returns
    -------
    xarray.Dataset
        Dims ``speed``, ``cylinder``, ``piston`` (inner, outer), ``theta``, ``component`` (x, y),
        ``coefficient`` (C0..C3).  Variables carry ``units`` and ``long_name``.
    """
    if engine.layout != "opposed-piston":
        raise EngineSpecError(
            f"layout: opposed_analysis needs 'opposed-piston', got {engine.layout!r}"
        )
    if engine.cycle != "two-stroke":
        raise EngineSpecError("cycle: the opposed-piston model is a two-stroke model")
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    theta = angle_grid(n) + np.pi  # [0, 2π)
    cyls = engine.cylinders
    nb = len(cyls)
    z_free, z_fly = engine.main_bearing_positions[0], engine.main_bearing_positions[-1]
    shape_p = (speeds.size, nb, 2, n)
    out = {
        k: np.zeros(shape_p)
        for k in (
            "torque_p",
            "gas_torque_p",
            "inertia_torque_p",
            "rod_force",
            "side_force",
            "travel",
        )
    }
    pin_force = np.zeros((speeds.size, nb, 2, 2, n))
    torque = np.zeros((speeds.size, n))
    free = np.zeros((speeds.size, 2, n))
    fly = np.zeros((speeds.size, 2, n))
    side = np.zeros((speeds.size, 2, n))
    inertia = np.zeros((speeds.size, 2, n))
    coeffs = np.zeros((speeds.size, nb, 4))
    m_exact = np.zeros((speeds.size, nb))
    m_closed = np.zeros((speeds.size, nb))
    cond = np.zeros((speeds.size, nb, 4))
    geoms = [geometry_from_cylinder(c) for c in cyls]
    for i, w in enumerate(speeds):
        forces, positions = [], []
        for j, c in enumerate(cyls):
            gas = gas_force_samples(engine, c, w, theta - c.firing_angle)
            for k, p in enumerate(c.pistons):
                ld = piston_loads(theta, w, p, gas)
                out["torque_p"][i, j, k] = ld.torque
                out["gas_torque_p"][i, j, k] = ld.gas_torque
                out["inertia_torque_p"][i, j, k] = ld.inertia_torque
                out["rod_force"][i, j, k] = ld.rod_force
                out["side_force"][i, j, k] = ld.side_force
                out["travel"][i, j, k] = ld.travel
                pin_force[i, j, k] = ld.crankpin_force
                torque[i] += ld.torque
                side[i] -= ld.side_force_vector
                inertia[i] += ld.inertia_force
                if p.linkage == "pull" or k == 0:
                    forces.append(ld.crankpin_force + ld.centrifugal)
                    positions.append(c.position)
                    inertia[i] += ld.centrifugal
            # closed form on the cylinder's own gas force over its inner crank angle
            g = geoms[j]
            p1 = c.pistons[0]
            alpha = angle_grid(n)
            f_alpha = gas_force_samples(
                engine, c, w, alpha + p1.throw_angle + p1.axis_angle - c.firing_angle
            )
            tc = torque_coefficients(f_alpha)
            coeffs[i, j] = tc.C
            m_exact[i, j] = exact_mean_torque(g, f_alpha)
            m_closed[i, j] = closed_form_mean_torque(tc, g)
            sc = second_order_condition(c, w)
            cond[i, j] = (
                sc["lambda1_Mg1"],
                sc["lambda2_Mg2"],
                sc["first_order"],
                sc["second_order"],
            )
        for cw in engine.counterweights:
            rvec = cw.radius * np.array([-np.sin(theta - cw.angle), np.cos(theta - cw.angle)])
            forces.append(cw.mass * w**2 * rvec)
            positions.append(cw.position)
            inertia[i] += cw.mass * w**2 * rvec
        free[i], fly[i] = two_bearing_split(forces, positions, z_free, z_fly)
    block = free + fly + side
    a1, b1 = axis_vectors(cyls[0].pistons[0].axis_angle)
    along = np.tensordot(a1, block, axes=(0, 1))
    across = np.tensordot(b1, block, axes=(0, 1))
    orders = np.stack(
        [order_amplitudes(along), order_amplitudes(across)], axis=-1
    )  # (order, speed, dir)
    vol = [extreme_volume_angles(g) for g in geoms]
    cr = np.array([float(v[3] / v[1]) for v in vol])
    bearing_load = np.maximum(np.hypot(*np.moveaxis(free, 1, 0)), np.hypot(*np.moveaxis(fly, 1, 0)))
    rpm = speeds * 30 / np.pi

    def var(dims, data, units, long_name):
        return (dims, data, {"units": units, "long_name": long_name})

    ports = _port_timing(engine, geoms)
    ds = xr.Dataset(
        {
            "torque": var(("speed", "theta"), torque, "N m", "crankshaft torque from all pistons"),
            "piston_torque": var(
                ("speed", "cylinder", "piston", "theta"),
                out["torque_p"],
                "N m",
                "torque of one piston",
            ),
            "piston_gas_torque": var(
                ("speed", "cylinder", "piston", "theta"),
                out["gas_torque_p"],
                "N m",
                "gas part F du/dphi",
            ),
            "piston_inertia_torque": var(
                ("speed", "cylinder", "piston", "theta"),
                out["inertia_torque_p"],
                "N m",
                "reciprocating inertia part",
            ),
            "rod_force": var(
                ("speed", "cylinder", "piston", "theta"),
                out["rod_force"],
                "N",
                "rod force, compression positive",
            ),
            "side_force": var(
                ("speed", "cylinder", "piston", "theta"),
                out["side_force"],
                "N",
                "liner force on the piston along b",
            ),
            "travel": var(
                ("speed", "cylinder", "piston", "theta"),
                out["travel"],
                "m",
                "piston travel from its chamber-side dead centre",
            ),
            "crankpin_force": var(
                ("speed", "cylinder", "piston", "component", "theta"),
                pin_force,
                "N",
                "force of the rod on the crankpin",
            ),
            "bearing_force_free_end": var(
                ("speed", "component", "theta"),
                free,
                "N",
                "force on the block at the free-end bearing",
            ),
            "bearing_force_flywheel_end": var(
                ("speed", "component", "theta"),
                fly,
                "N",
                "force on the block at the flywheel-end bearing",
            ),
            "liner_force": var(
                ("speed", "component", "theta"), side, "N", "sum of piston side forces on the block"
            ),
            "block_force": var(
                ("speed", "component", "theta"),
                block,
                "N",
                "resultant force on the block (bearings plus liners)",
            ),
            "inertia_force": var(
                ("speed", "component", "theta"),
                inertia,
                "N",
                "sum of inertia forces of the moving parts",
            ),
            "max_main_bearing_load": var(
                ("speed",), bearing_load.max(axis=-1), "N", "largest main-bearing load magnitude"
            ),
            "residual_force_order": var(
                ("order", "speed", "direction"), orders, "N", "order amplitudes of the block force"
            ),
            "mean_torque": var(
                ("speed",), torque.mean(axis=-1), "N m", "mean crankshaft torque (exact)"
            ),
            "cylinder_mean_torque_exact": var(
                ("speed", "cylinder"), m_exact, "N m", "exact mean torque of one cylinder"
            ),
            "cylinder_mean_torque_closed_form": var(
                ("speed", "cylinder"), m_closed, "N m", "closed-form mean torque of one cylinder"
            ),
            "closed_form_relative_error": var(
                ("speed", "cylinder"),
                (m_closed - m_exact) / m_exact,
                "1",
                "(closed - exact) / exact",
            ),
            "torque_coefficient": var(
                ("speed", "cylinder", "coefficient"), coeffs, "N", "closed-form coefficients C0..C3"
            ),
            "lambda1_Mg1": var(
                ("speed", "cylinder"),
                cond[..., 0],
                "N",
                "inner rod ratio times first-order inertia force amplitude",
            ),
            "lambda2_Mg2": var(
                ("speed", "cylinder"),
                cond[..., 1],
                "N",
                "outer rod ratio times first-order inertia force amplitude",
            ),
            "cylinder_first_order_residual": var(
                ("speed", "cylinder"),
                cond[..., 2],
                "N",
                "first-order inertia residual of one cylinder along its axis (series)",
            ),
            "cylinder_second_order_residual": var(
                ("speed", "cylinder"),
                cond[..., 3],
                "N",
                "second-order inertia residual of one cylinder along its axis (series)",
            ),
            "compression_ratio": var(
                ("cylinder",), cr, "1", "geometric compression ratio V_max/V_min"
            ),
            "min_volume_angle": var(
                ("cylinder",),
                np.array([float(v[0]) for v in vol]),
                "rad",
                "inner crank angle of minimum volume",
            ),
            "effective_displacement": var(
                ("cylinder",), np.array([float(v[3] - v[1]) for v in vol]), "m3", "V_max - V_min"
            ),
        },
        coords={
            "speed": ("speed", speeds, {"units": "rad/s", "long_name": "crank speed"}),
            "speed_rpm": ("speed", rpm, {"units": "rpm", "long_name": "crank speed"}),
            "crank_angle": (
                "theta",
                np.degrees(theta),
                {
                    "units": "deg",
                    "long_name": "crank angle of throw 1 from +y, 0 = cylinder 1 firing TDC (inner piston upright)",
                },
            ),
            "cylinder": (
                "cylinder",
                [c.index for c in cyls],
                {"units": "1", "long_name": "cylinder number"},
            ),
            "piston": ("piston", ["inner", "outer"]),
            "theta": (
                "theta",
                theta,
                {"units": "rad", "long_name": "crank angle from cylinder 1 firing TDC"},
            ),
            "component": ("component", ["x", "y"]),
            "coefficient": ("coefficient", ["C0", "C1", "C2", "C3"]),
            "order": ("order", [1, 2], {"units": "1", "long_name": "engine order"}),
            "direction": ("direction", ["along_axis", "across_axis"]),
        },
        attrs={
            "engine": engine.name,
            "layout": engine.layout,
            "model": "rigid opposed-piston, two-mass rods",
        },
    )
    for name, values in ports.items():
        ds[name] = (
            ("cylinder",),
            values,
            {"units": "rad", "long_name": f"{name.replace('_', ' ')} (inner crank angle)"},
        )
    return ds


def _port_timing(engine, geoms) -> dict[str, np.ndarray]:
    """Port opening/closing inner crank angles per cylinder from ``[design.ports]`` (if given)."""
    from cranktrain.core.opposed.model import port_timing

    spec = engine.section("design")
    out = {}
    if spec is None:
        return out
    other = {"inner": "outer", "outer": "inner"}
    for label, height, piston in (
        ("exhaust", spec.exhaust_height, spec.exhaust_piston),
        ("intake", spec.intake_height, other[spec.exhaust_piston]),
    ):
        if height > 0:
            times = np.array([port_timing(g, height, piston) for g in geoms])
            out[f"{label}_port_opening"] = times[:, 0]
            out[f"{label}_port_closing"] = times[:, 1]
    return out
