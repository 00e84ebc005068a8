"""Results of the flexible crank train as an xarray Dataset over crank angle.

Frames and signs (same contract as the rigid analysis, :mod:`cranktrain.core.rigid`):
block axes ``x, y`` (y up); crank-fixed axes are the body axes of the reduced crankshaft
(they coincide with the block axes at ``theta = 0``).  Crankpin force: force of the rod on the
crankpin, radial positive outward, tangential positive in the direction of rotation.
Main-bearing force: force of the crankshaft on the bearing (on the block).  Bearings are
numbered from the free end (``journal_1`` = bearing 1).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from cranktrain.dynamics.multibody.bearings import OcvirkBearing, RigidSupport, SpringDamperBearing
from cranktrain.dynamics.multibody.model import _S, CrankTrainModel

_ATTRS = {
    "crank_angle": ("deg", "crank angle of throw 1 from +y in the direction of rotation"),
    "time": ("s", "time"),
    "elastic_coordinates": ("1", "reduced crankshaft coordinates (m or rad per coordinate)"),
    "crankpin_force_x": ("N", "force of the rod on the crankpin, block x"),
    "crankpin_force_y": ("N", "force of the rod on the crankpin, block y"),
    "crankpin_force_radial": (
        "N",
        "force of the rod on the crankpin, radial, positive outward from the crank axis",
    ),
    "crankpin_force_tangential": (
        "N",
        "force of the rod on the crankpin, tangential, positive in the direction of rotation",
    ),
    "big_end_force_axial": (
        "N",
        "force of the crankpin on the rod big end along the rod, positive in compression",
    ),
    "main_bearing_force_x": ("N", "force of the crankshaft on the main bearing, block x"),
    "main_bearing_force_y": ("N", "force of the crankshaft on the main bearing, block y (up)"),
    "main_bearing_force_crank_x": (
        "N",
        "force of the crankshaft on the main bearing, crank-fixed x",
    ),
    "main_bearing_force_crank_y": (
        "N",
        "force of the crankshaft on the main bearing, crank-fixed y",
    ),
    "main_bearing_force": ("N", "magnitude of the main-bearing force"),
    "journal_orbit_x": ("m", "journal-centre displacement, block x"),
    "journal_orbit_y": ("m", "journal-centre displacement, block y"),
    "piston_position": (
        "m",
        "piston travel from its chamber-side dead centre (TDC), positive enlarging the chamber, with crankshaft deflection",
    ),
    "piston_elastic_displacement": (
        "m",
        "piston position minus the rigid crank train's, positive down the bore",
    ),
    "free_end_twist": (
        "rad",
        "twist of the free end relative to the flywheel, positive in the direction of rotation",
    ),
    "flywheel_torque": (
        "N m",
        "torque of the crankshaft on the flywheel/load, positive in the direction of rotation",
    ),
    "speed": ("rad/s", "crank speed (flywheel)"),
    "rod_stretch": (
        "m",
        "flexible rod: change of the big-end to small-end centre distance, positive lengthening",
    ),
    "rod_coordinates": (
        "1",
        "flexible rod coordinates: stretch [m], eye rotations [rad], modes (zero-padded)",
    ),
    "angular_acceleration": ("rad/s^2", "crank angular acceleration (flywheel)"),
}


def _a(name):
    u, ln = _ATTRS[name]
    return {"units": u, "long_name": ln}


def _bearing_forces(model: CrankTrainModel, R, r, q, qd, w, w_film) -> np.ndarray:
    """Force of the crankshaft on each main bearing in crank-fixed axes, (n_bearings, N, 2)
    [N], for rotations R (N, 2, 2), full residual rows r (N, n) and coordinates q, qd."""
    body = model.body
    qb, qdb = q[:, : body.n], qd[:, : body.n]
    out = []
    for br in model.bearings:
        bx, by = body.dof(br.reference, "ux"), body.dof(br.reference, "uy")
        u = np.stack([qb @ bx, qb @ by], -1)
        ud = np.stack([qdb @ bx, qdb @ by], -1)
        if isinstance(br, RigidSupport):
            # the residual row of a held DOF is the constraint force on the crankshaft
            rows = [body.dof_index(br.reference, c) for c in ("ux", "uy")]
            f_on_bearing = -r[:, rows]
        elif isinstance(br, SpringDamperBearing):
            f_on_bearing = br.radial_stiffness * u + br.radial_damping * (ud + w * u @ _S.T)
        elif isinstance(br, OcvirkBearing):
            e = np.einsum("tij,tj->ti", R, u)
            br.check(e)
            ve = np.einsum("tij,tj->ti", R, ud + w * u @ _S.T)
            f_on_bearing = np.einsum("tji,tj->ti", R, -br.force(e, ve, w_film))
        else:  # pragma: no cover
            raise TypeError(type(br))
        out.append(f_on_bearing)
    return np.array(out).reshape(len(out), len(q), 2)


def interface_forces(
    model: CrankTrainModel, t, q, qd, qdd, angle=None, speed=None, acceleration=None
) -> dict[str, np.ndarray]:
    """Forces on the crankshaft at its crankpin and main-journal reference points, (N, 2)
    [N] each in crank-fixed axes x, y, by reference-point name: the rods' forces on each
    crankpin (summed over the rods a pin carries) and the bearings' reactions on each journal.
    What the bearing-pressure load path (:mod:`cranktrain.flex.reduction.bearing_load`)
    spreads over the surfaces.  ``angle``, ``speed``, ``acceleration`` (N,) as in
    :func:`dynamics_dataset` for a free crank rotation."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
    if angle is not None:
        theta = np.asarray(angle, dtype=float)
        wa, aa = np.asarray(speed, dtype=float), np.asarray(acceleration, dtype=float)
        r, _ = model.residual_at(theta, wa, aa, q, qd, qdd)
        w, w_film = wa[:, None], wa
    else:
        theta, wa, aa = model.theta(t), None, None
        r = model.residual(t, q, qd, qdd)
        w = w_film = model.omega
    R = model.rotation(theta)
    out: dict[str, np.ndarray] = {}
    for k, cyl in enumerate(model.cylinders):
        p, v, a = model.pin_kinematics(k, R, q, qd, qdd, wa, aa)
        st = model.cylinder_state(k, p, v, a, q, qd, qdd, model.gas(cyl, theta), model.gravity)
        f = np.einsum("tji,tj->ti", R, st.force)
        out[cyl.pin] = out[cyl.pin] + f if cyl.pin in out else f
    fr = _bearing_forces(model, R, r, q, qd, w, w_film)
    for br, f in zip(model.bearings, fr, strict=True):
        out[br.reference] = -f
    return out


def dynamics_dataset(
    model: CrankTrainModel,
    t,
    q,
    qd,
    qdd,
    method: str = "",
    extra: dict | None = None,
    angle=None,
    speed=None,
    acceleration=None,
) -> xr.Dataset:
    """Outputs at instants ``t`` (N,) for full coordinates (N, n).

    ``angle``, ``speed`` and ``acceleration`` (N,) [rad, rad/s, rad/s²] give the crank's
    motion with a free rotation (:mod:`.drive`); the dataset then also holds ``speed`` and
    ``angular_acceleration`` and its ``crank_angle`` is the (unwrapped) flywheel angle.
    """
    t = np.asarray(t, dtype=float)
    body = model.body
    free_speed = angle is not None
    if free_speed:
        theta = np.asarray(angle, dtype=float)
        wa = np.asarray(speed, dtype=float)
        aa = np.asarray(acceleration, dtype=float)
        r, _ = model.residual_at(theta, wa, aa, q, qd, qdd)
        w = wa[:, None]
        w_film = wa
    else:
        theta = model.theta(t)
        wa, aa = None, None
        r = model.residual(t, q, qd, qdd)
        w = w_film = model.omega
    R = model.rotation(theta)
    n_cyl = len(model.cylinders)
    F = np.empty((n_cyl, len(t), 2))
    rod_axial = np.empty((n_cyl, len(t)))
    stretch = np.empty((n_cyl, len(t)))
    pos = np.empty((n_cyl, len(t)))
    pos_rigid = np.empty((n_cyl, len(t)))
    radial = np.empty((n_cyl, len(t)))
    tang = np.empty((n_cyl, len(t)))
    z = np.zeros_like(q)
    for k, cyl in enumerate(model.cylinders):
        gas = model.gas(cyl, theta)
        p, v, a = model.pin_kinematics(k, R, q, qd, qdd, wa, aa)
        st = model.cylinder_state(k, p, v, a, q, qd, qdd, gas, model.gravity)
        p0, v0, a0 = model.pin_kinematics(k, R, z, z, z, wa, aa)
        st0 = model.cylinder_state(k, p0, v0, a0, z, z, z, gas, model.gravity)
        F[k] = st.force
        idx = model.rod_coordinates(k)
        stretch[k] = 0.0 if idx is None else q[:, idx[0]]
        s_tdc = cyl.slider.dead_centre_position(float(np.linalg.norm(model.matrices.pins[k][1])))
        pos[k] = s_tdc - st.piston_position
        pos_rigid[k] = s_tdc - st0.piston_position
        er = p0 / np.linalg.norm(p0, axis=1, keepdims=True)
        et = er @ _S.T
        radial[k] = np.sum(st.force * er, axis=1)
        tang[k] = np.sum(st.force * et, axis=1)
        E = cyl.slider.axes
        pa, pb = p @ E[0], p @ E[1]
        small = np.stack([st.piston_position, np.full_like(pa, cyl.slider.pin_offset)], -1)
        d = small - np.stack([pa, pb], -1)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        rod_axial[k] = -np.sum(
            (st.force @ E.T) * d, axis=1
        )  # force on crankpin pushes away from small end
    names = [br.reference for br in model.bearings]
    fr = _bearing_forces(model, R, r, q, qd, w, w_film)  # (nb, N, 2) crank frame
    qb = q[:, : body.n]
    ox, oy = [], []
    for br in model.bearings:
        u = np.stack([qb @ body.dof(br.reference, "ux"), qb @ body.dof(br.reference, "uy")], -1)
        uo = np.einsum("tij,tj->ti", R, u)
        ox.append(uo[:, 0])
        oy.append(uo[:, 1])
    fb = np.einsum("tij,btj->bti", R, fr)
    kd = body.dof_index(model.drive, "rz")
    torque = -r[
        :, kd
    ]  # the row is the drive's torque on the crankshaft; the crank exerts minus that
    twist = (
        qb @ body.dof(model.free_end, "rz") - qb @ body.dof(model.drive, "rz")
        if model.free_end
        else None
    )
    cycle_deg = np.degrees(theta)
    n_rod = max([c.rod.n for c in model.cylinders if c.rod is not None], default=0)
    rod_coords = np.zeros((n_cyl, len(t), n_rod))
    for k in range(n_cyl):
        idx = model.rod_coordinates(k)
        if idx is not None:
            rod_coords[k, :, : idx.size] = q[:, idx]
    coords = {
        "crank_angle": ("crank_angle", cycle_deg, _a("crank_angle")),
        "time": ("crank_angle", t, _a("time")),
        "cylinder": (
            "cylinder",
            np.arange(1, n_cyl + 1),
            {"units": "1", "long_name": "cylinder (slider) number"},
        ),
        "slider": (
            "cylinder",
            np.array([c.name or f"slider {k + 1}" for k, c in enumerate(model.cylinders)]),
            {"long_name": "cylinder (and piston) of the rod and piston"},
        ),
        "bearing": (
            "bearing",
            np.arange(1, len(names) + 1),
            {"units": "1", "long_name": "main bearing number, from the free end"},
        ),
        "bearing_reference": (
            "bearing",
            np.array(names),
            {"long_name": "reference point of the bearing"},
        ),
        "coordinate": (
            "coordinate",
            np.array(body.coordinate_names or [f"q{i}" for i in range(body.n)]),
        ),
        "rod_coordinate": (
            "rod_coordinate",
            np.arange(rod_coords.shape[-1]),
            {
                "units": "1",
                "long_name": "flexible-rod coordinate number (stretch, eye rotations, modes)",
            },
        ),
    }
    ca = ("cylinder", "crank_angle")
    ba = ("bearing", "crank_angle")
    data = {
        "elastic_coordinates": (
            ("crank_angle", "coordinate"),
            q[:, : body.n],
            _a("elastic_coordinates"),
        ),
        "crankpin_force_x": (ca, F[..., 0], _a("crankpin_force_x")),
        "crankpin_force_y": (ca, F[..., 1], _a("crankpin_force_y")),
        "crankpin_force_radial": (ca, radial, _a("crankpin_force_radial")),
        "crankpin_force_tangential": (ca, tang, _a("crankpin_force_tangential")),
        "big_end_force_axial": (ca, rod_axial, _a("big_end_force_axial")),
        "main_bearing_force_x": (ba, fb[..., 0], _a("main_bearing_force_x")),
        "main_bearing_force_y": (ba, fb[..., 1], _a("main_bearing_force_y")),
        "main_bearing_force_crank_x": (ba, fr[..., 0], _a("main_bearing_force_crank_x")),
        "main_bearing_force_crank_y": (ba, fr[..., 1], _a("main_bearing_force_crank_y")),
        "main_bearing_force": (ba, np.hypot(fb[..., 0], fb[..., 1]), _a("main_bearing_force")),
        "journal_orbit_x": (ba, np.array(ox), _a("journal_orbit_x")),
        "journal_orbit_y": (ba, np.array(oy), _a("journal_orbit_y")),
        "piston_position": (ca, pos, _a("piston_position")),
        "piston_elastic_displacement": (ca, pos - pos_rigid, _a("piston_elastic_displacement")),
        "flywheel_torque": (("crank_angle",), torque, _a("flywheel_torque")),
    }
    if model.has_flexible_rods:
        data["rod_stretch"] = (ca, stretch, _a("rod_stretch"))
        data["rod_coordinates"] = (
            ("cylinder", "crank_angle", "rod_coordinate"),
            rod_coords,
            _a("rod_coordinates"),
        )
    if free_speed:
        data["speed"] = (("crank_angle",), wa, _a("speed"))
        data["angular_acceleration"] = (("crank_angle",), aa, _a("angular_acceleration"))
    if twist is not None:
        data["free_end_twist"] = (("crank_angle",), twist, _a("free_end_twist"))
    ds = xr.Dataset(
        {k: xr.DataArray(v[1], dims=v[0], attrs=v[2]) for k, v in data.items()},
        coords={
            k: xr.DataArray(v[1], dims=v[0], attrs=v[2] if len(v) > 2 else {})
            for k, v in coords.items()
        },
    )
    w_mean = float(np.mean(wa)) if free_speed else model.omega
    ds.attrs.update({"speed": w_mean, "speed_rpm": w_mean * 30 / math.pi, "method": method})
    ds.attrs.update(extra or {})
    return ds
