"""Parametric connecting rod (gmsh OpenCASCADE): big-end eye, small-end eye, rectangular shank.

The rod lies in the ``x-y`` plane of its own coordinates: big-end bore centre at the origin,
small-end bore centre at ``(length, 0, 0)``, eye axes along ``z``, mid-plane ``z = 0``; this is
the chord frame of :mod:`cranktrain.dynamics.multibody.flexible_rod`.  The mesh carries the
node sets ``big_end`` and ``small_end`` (the bore surfaces, for the interface spiders).

Simplest credible shape for a reduced flexible rod (axial stiffness and the first bending
modes of the shank, the eye compliances); a user rod mesh with two bore node sets is accepted
by the reduction just as well.  Hand-written because it is a handful of OCC primitives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cranktrain.errors import GeometryError, MeshError
from cranktrain.geometry.mesh import Mesh, select_cylinder


@dataclass(frozen=True)
class ConnectingRodGeometry:
    """Dimensions [m].  Defaults (None) derive from the bores: eye outer diameter 1.45 x the
    big-end bore and 1.6 x the small-end bore, eye widths 0.55 x the big-end bore, shank height
    (in the rod plane) 0.45 x the big-end bore, shank thickness 0.8 x the eye width.

    Parameters
    ----------
    length : float
        Bore centre distance.
    big_end_bore, small_end_bore : float
        Bore diameters (crankpin and piston-pin diameters).
    big_end_outer, small_end_outer : float, optional
        Eye outer diameters.
    big_end_width, small_end_width : float, optional
        Eye widths along the pin axis.
    shank_height, shank_thickness : float, optional
        Rectangular shank section: height in the rod plane, thickness along the pin axis.
    """

    length: float
    big_end_bore: float
    small_end_bore: float
    big_end_outer: float | None = None
    small_end_outer: float | None = None
    big_end_width: float | None = None
    small_end_width: float | None = None
    shank_height: float | None = None
    shank_thickness: float | None = None

    def __post_init__(self) -> None:
        for name in ("length", "big_end_bore", "small_end_bore"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and v > 0 and math.isfinite(v)):
                raise GeometryError(f"connecting rod {name}: must be a positive length, got {v!r}")
        d = self.dimensions()
        for name, v in d.items():
            if not v > 0:
                raise GeometryError(f"connecting rod {name}: must be positive, got {v!r}")
        if d["big_end_outer"] <= self.big_end_bore:
            raise GeometryError("connecting rod big_end_outer: must exceed big_end_bore")
        if d["small_end_outer"] <= self.small_end_bore:
            raise GeometryError("connecting rod small_end_outer: must exceed small_end_bore")
        if 0.5 * (d["big_end_outer"] + d["small_end_outer"]) >= self.length:
            raise GeometryError(
                "connecting rod length: the eyes overlap (length must exceed the mean outer radius sum)"
            )
        if d["shank_height"] >= min(d["big_end_outer"], d["small_end_outer"]):
            raise GeometryError(
                "connecting rod shank_height: must be below both eye outer diameters"
            )

    def dimensions(self) -> dict[str, float]:
        """All dimensions with the defaults filled in [m]."""
        db = self.big_end_bore
        width = self.big_end_width if self.big_end_width is not None else 0.55 * db
        return {
            "length": self.length,
            "big_end_bore": db,
            "small_end_bore": self.small_end_bore,
            "big_end_outer": self.big_end_outer or 1.45 * db,
            "small_end_outer": self.small_end_outer or 1.6 * self.small_end_bore,
            "big_end_width": width,
            "small_end_width": self.small_end_width or width,
            "shank_height": self.shank_height or 0.45 * db,
            "shank_thickness": self.shank_thickness or 0.8 * width,
        }


def build_connecting_rod(gmsh, geometry: ConnectingRodGeometry) -> None:
    """Add the rod solid to the current gmsh model (OCC) and synchronise."""
    d = geometry.dimensions()
    occ = gmsh.model.occ
    L = d["length"]
    wb, ws = d["big_end_width"], d["small_end_width"]
    be = occ.addCylinder(0, 0, -wb / 2, 0, 0, wb, d["big_end_outer"] / 2)
    se = occ.addCylinder(L, 0, -ws / 2, 0, 0, ws, d["small_end_outer"] / 2)
    h, t = d["shank_height"], d["shank_thickness"]
    shank = occ.addBox(0, -h / 2, -t / 2, L, h, t)
    body, _ = occ.fuse([(3, be)], [(3, se), (3, shank)])
    w = 2 * max(wb, ws, t)
    b1 = occ.addCylinder(0, 0, -w, 0, 0, 2 * w, d["big_end_bore"] / 2)
    b2 = occ.addCylinder(L, 0, -w, 0, 0, 2 * w, d["small_end_bore"] / 2)
    occ.cut(body, [(3, b1), (3, b2)])
    occ.synchronize()


def mesh_connecting_rod(geometry: ConnectingRodGeometry, size: float) -> Mesh:
    """Tet10 mesh of the rod (curved cells) with node sets ``big_end`` and ``small_end``.

    Parameters
    ----------
    size : float
        Maximum element size [m].
    """
    from cranktrain.geometry.gmsh_session import mesh_model, session

    if not size > 0:
        raise GeometryError(f"connecting rod mesh size: must be positive, got {size!r}")
    d = geometry.dimensions()
    with session() as gmsh:
        build_connecting_rod(gmsh, geometry)
        mesh = mesh_model(gmsh, size=size, curved=True, name="connecting rod")
    sets = {}
    for name, centre, bore, width in (
        ("big_end", 0.0, d["big_end_bore"], d["big_end_width"]),
        ("small_end", d["length"], d["small_end_bore"], d["small_end_width"]),
    ):
        r = bore / 2
        nodes = select_cylinder(
            mesh.nodes,
            r,
            (-width, width),
            axis_point=(centre, 0.0, 0.0),
            tolerance=1e-4 * r,
        )
        if nodes.size < 6:
            raise MeshError(f"connecting rod: no {name} bore nodes found")
        sets[name] = np.asarray(nodes, dtype=np.int64)
    return mesh.with_node_sets(**sets)
