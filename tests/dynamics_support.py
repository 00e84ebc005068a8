"""A small synthetic crankshaft for the multibody tests: gmsh OCC solid (journals, webs, pins,
flange) in the three-cylinder engine's layout, coarse tet10 mesh, cranktrain's assembly and
Craig-Bampton reduction.  Cached per process (building it takes a few seconds)."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

RJ, RP, WEB_T, PIN_HALF = 0.022, 0.020, 0.012, 0.015
E_STEEL, NU_STEEL, RHO_STEEL = 206e9, 0.3, 7850.0


def _geometry(gmsh, radii, positions, throw_angles):
    occ = gmsh.model.occ
    vols = []
    zs = list(positions)
    half = PIN_HALF + WEB_T
    # journals: nose, between throws, flywheel end
    bounds = [(zs[0] - half - 0.028, zs[0] - half)]
    bounds += [(a + half, b - half) for a, b in itertools.pairwise(zs)]
    bounds += [(zs[-1] + half, zs[-1] + half + 0.028)]
    for z0, z1 in bounds:
        vols.append(occ.addCylinder(0, 0, z0, 0, 0, z1 - z0, RJ))
    zf = bounds[-1][1]
    vols.append(occ.addCylinder(0, 0, zf, 0, 0, 0.016, 0.035))  # flywheel flange
    for z, psi, radius in zip(zs, throw_angles, radii, strict=True):
        for z0 in (z - half, z + PIN_HALF):
            b = occ.addBox(-0.030, -0.030, z0, 0.060, radius + 0.054, WEB_T)
            occ.rotate([(3, b)], 0, 0, 0, 0, 0, 1, -psi)
            vols.append(b)
        px, py = radius * math.sin(psi), radius * math.cos(psi)
        vols.append(occ.addCylinder(px, py, z - PIN_HALF - 1e-3, 0, 0, 2 * PIN_HALF + 2e-3, RP))
    occ.fuse([(3, vols[0])], [(3, v) for v in vols[1:]])
    occ.synchronize()
    return bounds, zf + 0.016


@functools.lru_cache(maxsize=4)
def synthetic_crank(
    size: float = 0.011,
    n_modes: int = 8,
    damping_ratio: float = 0.03,
    radii: tuple = (0.038, 0.038, 0.038),
    throw_angles_deg: tuple = (0.0, 240.0, 120.0),
):
    """(ReducedBody, mesh, K, M) of a crankshaft with one throw per entry of ``radii`` and
    ``throw_angles_deg`` (default: three throws, R = 38 mm, throws at 0, 240, 120 deg), pitch
    82 mm, with rigid interfaces journal_1..n+1, pin_1..n, flywheel (flange face) and nose."""
    from cranktrain.flex.assembly import assemble
    from cranktrain.flex.reduction.body import reduce_body
    from cranktrain.flex.reduction.craig_bampton import ModalDamping
    from cranktrain.flex.reduction.interfaces import Interface
    from cranktrain.geometry.gmsh_session import mesh_model, session

    positions = tuple(0.082 * k for k in range(len(radii)))
    angles = tuple(math.radians(a) for a in throw_angles_deg)
    with session() as gmsh:
        bounds, z_end = _geometry(gmsh, radii, positions, angles)
        mesh = mesh_model(gmsh, size=size, curved=False, name="synthetic crank")
    K, M = assemble(mesh, E_STEEL, NU_STEEL, RHO_STEEL)
    x, y, z = mesh.nodes.T
    r = np.hypot(x, y)
    tol = 1e-6
    itfs = []
    for k, (z0, z1) in enumerate(bounds):
        sel = np.flatnonzero((r > 0.9 * RJ) & (r < RJ + tol) & (z > z0 + 2e-3) & (z < z1 - 2e-3))
        itfs.append(
            Interface(f"journal_{k + 1}", sel, reference=np.array([0.0, 0.0, 0.5 * (z0 + z1)]))
        )
    for k, (zc, psi, radius) in enumerate(zip(positions, angles, radii, strict=True)):
        c = np.array([radius * math.sin(psi), radius * math.cos(psi)])
        rp = np.hypot(x - c[0], y - c[1])
        sel = np.flatnonzero((rp > 0.9 * RP) & (rp < RP + tol) & (np.abs(z - zc) < PIN_HALF - 2e-3))
        itfs.append(Interface(f"pin_{k + 1}", sel, reference=np.array([c[0], c[1], zc])))
    face = np.flatnonzero(np.abs(z - z_end) < tol)
    itfs.append(Interface("flywheel", face, reference=np.array([0.0, 0.0, z_end])))
    nose_z = bounds[0][0]
    face = np.flatnonzero(np.abs(z - nose_z) < tol)
    itfs.append(Interface("nose", face, reference=np.array([0.0, 0.0, nose_z])))
    body = reduce_body(
        mesh.nodes,
        mesh.cells,
        K,
        M,
        itfs,
        E_STEEL,
        NU_STEEL,
        RHO_STEEL,
        n_modes=n_modes,
        damping=ModalDamping(ratio=damping_ratio),
    )
    return body, mesh, K, M


def drive_dataset(model, res):
    """``dynamics_dataset`` of a free-rotation run (:func:`integrate_drive` result `res`)."""
    from cranktrain.dynamics.multibody.outputs import dynamics_dataset

    return dynamics_dataset(
        model,
        res.t,
        res.q,
        res.qd,
        res.qdd,
        angle=res.angle,
        speed=res.speed,
        acceleration=res.acceleration,
    )
