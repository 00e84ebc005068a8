"""Flexible connecting rods for the multibody tests: the parametric rod of
:mod:`cranktrain.geometry.connecting_rod` (three-cylinder engine's rod length, 42 mm crankpin,
18 mm piston pin) and a prismatic bar of the same length, coarse tet10 meshes, cranktrain's
assembly and Craig-Bampton reduction.  Cached per process."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np

ROD_LENGTH = 0.128
E_ROD, NU_ROD, RHO_ROD = 206e9, 0.3, 8000.0
BAR_HEIGHT, BAR_THICKNESS = 0.020, 0.016


@functools.lru_cache(maxsize=4)
def rod_mesh(size: float = 0.007):
    from cranktrain.geometry.connecting_rod import ConnectingRodGeometry, mesh_connecting_rod

    return mesh_connecting_rod(ConnectingRodGeometry(ROD_LENGTH, 0.042, 0.018), size)


@functools.lru_cache(maxsize=4)
def reduced_rod(size: float = 0.007, n_modes: int = 6, kind: str = "rigid"):
    """(ReducedBody, mesh, K, M) of the connecting rod, spiders at the bore centres."""
    from cranktrain.dynamics.multibody.flexible_rod import reduce_rod_mesh
    from cranktrain.flex.assembly import assemble

    mesh = rod_mesh(size)
    refs = {"big_end": (0.0, 0.0, 0.0), "small_end": (ROD_LENGTH, 0.0, 0.0)}
    rb = reduce_rod_mesh(mesh, E_ROD, NU_ROD, RHO_ROD, n_modes, kind, references=refs)
    K, M = assemble(mesh, E_ROD, NU_ROD, RHO_ROD)
    return rb, mesh, K, M


@functools.lru_cache(maxsize=2)
def reduced_bar(size: float = 0.006, n_modes: int = 4):
    """(ReducedBody, mesh) of a prismatic bar (x from 0 to the rod length, section
    BAR_HEIGHT (y) x BAR_THICKNESS (z)), averaging spiders on the end faces whose node
    weights are the consistent tet10 loads of a uniform traction (6-node triangles: the
    mid-edge nodes carry a third of the face area each, the corners none; corners get 1e-9
    of that, weights must be positive).  A force at such a spider is a uniform traction."""
    from cranktrain.dynamics.multibody.flexible_rod import reduce_rod_mesh
    from cranktrain.geometry.gmsh_session import mesh_model, session

    with session() as gmsh:
        gmsh.model.occ.addBox(
            0, -BAR_HEIGHT / 2, -BAR_THICKNESS / 2, ROD_LENGTH, BAR_HEIGHT, BAR_THICKNESS
        )
        gmsh.model.occ.synchronize()
        mesh = mesh_model(gmsh, size=size, curved=False, name="bar")
    x = mesh.nodes[:, 0]
    mesh = mesh.with_node_sets(
        big_end=np.flatnonzero(np.abs(x) < 1e-9),
        small_end=np.flatnonzero(np.abs(x - ROD_LENGTH) < 1e-9),
    )
    refs = {"big_end": (0.0, 0.0, 0.0), "small_end": (ROD_LENGTH, 0.0, 0.0)}
    weights = {k: _traction_weights(mesh, mesh.node_sets[k]) for k in refs}
    rb = reduce_rod_mesh(
        mesh, E_ROD, NU_ROD, RHO_ROD, n_modes, "average", references=refs, weights=weights
    )
    return rb, mesh


_FACE_CORNERS = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]])
_FACE_MIDS = np.array([[4, 5, 6], [4, 8, 7], [6, 9, 7], [5, 9, 8]])


def _traction_weights(mesh, nodes):
    on = np.zeros(mesh.n_nodes, dtype=bool)
    on[nodes] = True
    w = np.zeros(mesh.n_nodes)
    for fc, fm in zip(_FACE_CORNERS, _FACE_MIDS, strict=True):
        corners = mesh.cells[:, fc]
        hit = np.all(on[corners], axis=1)
        p = mesh.nodes[corners[hit]]
        area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
        np.add.at(w, mesh.cells[hit][:, fm], (area / 3)[:, None])
    out = w[nodes]
    return np.where(out > 0, out, 1e-9 * out.max())


def rigid_slider_like(rod, slider):
    """`slider` (piston, bore, axis, offset, linkage) with `rod`'s rigid equivalent as its rod."""
    return rod.rigid_slider(
        slider.piston_mass,
        slider.area,
        axis_angle=slider.axis_angle,
        pin_offset=slider.pin_offset,
        linkage_sign=slider.linkage_sign,
    )


def with_rods(model, rod, flexible: bool = True, cylinders=None):
    """The model with every cylinder's rod replaced by `rod`'s rigid equivalent (mass, CG,
    inertia) and, if `flexible`, by `rod` itself (cylinders: indices, default all)."""
    cyls = []
    for k, c in enumerate(model.cylinders):
        sl = rigid_slider_like(rod, c.slider)
        use = flexible and (cylinders is None or k in cylinders)
        cyls.append(dataclasses.replace(c, slider=sl, rod=rod if use else None))
    return dataclasses.replace(model, cylinders=tuple(cyls))
