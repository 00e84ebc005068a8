"""A quadratic-tetrahedron (tet10) solid mesh with named node sets, and its file exchange.

:class:`Mesh` is the one object every later stage (assembly, reduction, stress recovery) sees:
node coordinates [m], 10-node tetrahedra and named node sets (journals, pins, fillets ...).
Node order inside a cell is the VTK/meshio/Abaqus C3D10 order: vertices 0-3, then mid-edge
nodes on edges (0,1), (1,2), (0,2), (0,3), (1,3), (2,3).

Files are read and written with :mod:`meshio` (gmsh ``.msh``, Abaqus ``.inp``, Nastran
``.bdf``/``.nas``, ``.vtu``); meshio already converts each format's node order to the one
above.  Named groups come from gmsh physical groups (``gmsh:physical`` cell data plus
``field_data``), from Abaqus ``*NSET``/``*ELSET`` (``point_sets``/``cell_sets``) and, in
``.vtu`` files written here, from integer point-data arrays ``set:<name>``.

Geometric node-set selection (:func:`select_cylinder`) is hand-written: it is a three-line
filter on coordinates, and the tolerance handling matters more than the code.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from cranktrain.errors import MeshError
from cranktrain.geometry.tet10 import TET10_EDGES

#: meshio cell types we accept, and how to turn them into tet10.
_TET_TYPES = ("tetra10", "tetra")


def _frozen_array(a, dtype) -> np.ndarray:
    out = np.array(a, dtype=dtype, copy=True)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class Mesh:
    """A tet10 solid mesh.

    Attributes
    ----------
    nodes : ndarray, shape (n_nodes, 3)
        Node coordinates [m] in the crankshaft frame (``z`` along the crankshaft axis).
    cells : ndarray of int, shape (n_cells, 10)
        Node indices of each 10-node tetrahedron (order: see :data:`TET10_EDGES`).
    node_sets : mapping str -> ndarray of int
        Named, sorted, unique node indices (e.g. ``journal_1``, ``pin_2``, ``fillet_pin_2``).
    cell_sets : mapping str -> ndarray of int
        Named cell indices (volumes), possibly empty.
    name : str
        Free text (source file or geometry name).

    Notes
    -----
    Arrays are copied and made read-only on construction; use :meth:`with_node_sets` to add
    sets.  Degrees of freedom of assembled matrices are node-major: ``3 * node + component``.
    """

    nodes: np.ndarray
    cells: np.ndarray
    node_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    cell_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    name: str = ""

    def __post_init__(self) -> None:
        nodes = _frozen_array(self.nodes, float)
        cells = _frozen_array(self.cells, np.int64)
        if nodes.ndim != 2 or nodes.shape[1] != 3:
            raise MeshError(f"mesh nodes must have shape (n, 3), got {nodes.shape}")
        if cells.ndim != 2 or cells.shape[1] != 10:
            raise MeshError(
                f"mesh cells must be 10-node tetrahedra, shape (m, 10), got {cells.shape}"
            )
        if cells.size and (cells.min() < 0 or cells.max() >= len(nodes)):
            raise MeshError("mesh cells refer to nodes that do not exist")
        sets = {}
        for key, idx in dict(self.node_sets).items():
            idx = np.unique(np.asarray(idx, dtype=np.int64))
            if idx.size and (idx[0] < 0 or idx[-1] >= len(nodes)):
                raise MeshError(f"node set {key!r} refers to nodes that do not exist")
            idx.setflags(write=False)
            sets[str(key)] = idx
        csets = {}
        for key, idx in dict(self.cell_sets).items():
            idx = np.unique(np.asarray(idx, dtype=np.int64))
            idx.setflags(write=False)
            csets[str(key)] = idx
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "cells", cells)
        object.__setattr__(self, "node_sets", MappingProxyType(sets))
        object.__setattr__(self, "cell_sets", MappingProxyType(csets))

    def __repr__(self) -> str:
        sets = ", ".join(sorted(self.node_sets))
        return f"Mesh({self.name!r}, {self.n_nodes} nodes, {self.n_cells} tet10 cells, node sets: {sets})"

    def __reduce__(self):  # picklable (Dask workers) despite the read-only mapping fields
        return (
            Mesh,
            (self.nodes, self.cells, dict(self.node_sets), dict(self.cell_sets), self.name),
        )

    # ------------------------------------------------------------------ sizes
    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_cells(self) -> int:
        return int(self.cells.shape[0])

    @property
    def n_dofs(self) -> int:
        """Number of displacement degrees of freedom, ``3 * n_nodes``."""
        return 3 * self.n_nodes

    def dofs(self, node_set: str | np.ndarray) -> np.ndarray:
        """Node-major DOF indices (``3 * node + component``) of a node set or index array."""
        idx = self.node_set(node_set) if isinstance(node_set, str) else np.asarray(node_set)
        return (3 * idx[:, None] + np.arange(3)).ravel()

    def node_set(self, name: str) -> np.ndarray:
        """The node indices of set `name`; :class:`MeshError` with the known names otherwise."""
        try:
            return self.node_sets[name]
        except KeyError:
            known = ", ".join(sorted(self.node_sets)) or "none"
            raise MeshError(f"mesh has no node set {name!r} (known: {known})") from None

    def with_node_sets(self, **sets: np.ndarray) -> Mesh:
        """A copy with `sets` added (or replaced)."""
        merged = dict(self.node_sets)
        merged.update(sets)
        return dataclasses.replace(self, node_sets=merged)

    # ------------------------------------------------------------------ geometry
    def volume(self) -> float:
        """Volume [m³] integrated over the (possibly curved) tet10 cells."""
        from cranktrain.geometry.tet10 import cell_volumes

        return float(cell_volumes(self).sum())

    def mass_properties(self, density: float) -> tuple[float, np.ndarray, np.ndarray]:
        """Mass [kg], centre of gravity [m] and inertia tensor about the CG [kg m²]."""
        from cranktrain.geometry.tet10 import mass_properties

        return mass_properties(self, density)

    def summary(self) -> dict[str, float | int | str]:
        """Size and extent, for attrs of result datasets."""
        lo, hi = self.nodes.min(axis=0), self.nodes.max(axis=0)
        return {
            "mesh_name": self.name,
            "mesh_nodes": self.n_nodes,
            "mesh_cells": self.n_cells,
            "mesh_dofs": self.n_dofs,
            "mesh_extent_min": lo.tolist(),
            "mesh_extent_max": hi.tolist(),
            "mesh_node_sets": ",".join(sorted(self.node_sets)),
        }


# ---------------------------------------------------------------------- node sets
def select_cylinder(
    nodes: np.ndarray,
    radius: float,
    span: tuple[float, float],
    *,
    axis_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
    axis_direction: tuple[float, float, float] = (0.0, 0.0, 1.0),
    tolerance: float | None = None,
) -> np.ndarray:
    """Indices of nodes on a cylindrical surface.

    Parameters
    ----------
    nodes : ndarray (n, 3)
        Coordinates [m].
    radius : float
        Cylinder radius [m].
    span : (float, float)
        Axial interval [m] measured along `axis_direction` from `axis_point` (inclusive,
        widened by `tolerance`).
    axis_point, axis_direction : 3-tuples
        A point on the axis [m] and the axis direction (normalised here).
    tolerance : float, optional
        Accepted distance from the surface [m]; default ``1e-3 * radius``.  Nodes of a
        curved tet10 mesh lie on the CAD surface to within gmsh's tolerance; straight-edged
        meshes need a tolerance of about ``h² / (8 radius)``.

    Returns
    -------
    ndarray of int
        Sorted node indices.
    """
    nodes = np.asarray(nodes, dtype=float)
    d = np.asarray(axis_direction, dtype=float)
    d = d / np.linalg.norm(d)
    rel = nodes - np.asarray(axis_point, dtype=float)
    s = rel @ d
    radial = np.linalg.norm(rel - s[:, None] * d, axis=1)
    tol = 1e-3 * radius if tolerance is None else tolerance
    lo, hi = min(span), max(span)
    hit = (np.abs(radial - radius) <= tol) & (s >= lo - tol) & (s <= hi + tol)
    return np.flatnonzero(hit)


# ---------------------------------------------------------------------- conversion
def tet4_to_tet10(nodes: np.ndarray, cells4: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Add straight mid-edge nodes to a linear tetrahedral mesh.

    Returns the new node array (original nodes first) and tet10 cells.
    """
    cells4 = np.asarray(cells4, dtype=np.int64)
    edges = np.sort(cells4[:, TET10_EDGES], axis=2).reshape(-1, 2)
    uniq, inv = np.unique(edges, axis=0, return_inverse=True)
    mid = 0.5 * (nodes[uniq[:, 0]] + nodes[uniq[:, 1]])
    new_nodes = np.vstack([nodes, mid])
    cells10 = np.hstack([cells4, len(nodes) + inv.reshape(-1, 6)])
    return new_nodes, cells10


# ---------------------------------------------------------------------- file exchange
_EXTENSIONS = {
    ".msh": "gmsh",
    ".vtu": "vtu",
    ".inp": "abaqus",
    ".bdf": "nastran",
    ".nas": "nastran",
    ".vtk": "vtk",
    ".med": "med",
    ".xdmf": "xdmf",
}


def from_meshio(m, name: str = "") -> Mesh:
    """Convert a :class:`meshio.Mesh` to :class:`Mesh` (tet10, or tet4 upgraded to tet10).

    Node sets: ``point_sets`` (Abaqus ``*NSET``), cell sets of any cell type (their nodes;
    gmsh physical groups of surfaces and volumes, Abaqus ``*ELSET``), and integer point-data
    arrays named ``set:<name>``.  Nodes not used by any tetrahedron are removed.
    """
    blocks = [b for b in m.cells if b.type in _TET_TYPES]
    if not blocks:
        types = ", ".join(sorted({b.type for b in m.cells})) or "none"
        raise MeshError(f"{name or 'mesh'}: no tetrahedra found (cell types: {types})")
    types = {b.type for b in blocks}
    if len(types) > 1:
        raise MeshError(f"{name or 'mesh'}: mixes linear and quadratic tetrahedra")
    points = np.asarray(m.points, dtype=float)
    if points.shape[1] == 2:
        raise MeshError(f"{name or 'mesh'}: 2-D mesh, a solid (3-D) mesh is needed")
    tets = np.vstack([b.data for b in blocks]).astype(np.int64)

    # named groups -> node sets (in original numbering)
    sets: dict[str, np.ndarray] = {}
    for key, idx in (m.point_sets or {}).items():
        sets[key] = np.asarray(idx, dtype=np.int64)
    for key, per_block in (m.cell_sets or {}).items():
        if key.startswith("gmsh:"):
            continue
        nodes_of = [
            np.asarray(m.cells[i].data)[np.asarray(ids, dtype=np.int64)].ravel()
            for i, ids in enumerate(per_block)
            if ids is not None and len(ids)
        ]
        if nodes_of:
            sets[key] = np.unique(np.concatenate(nodes_of))
    phys = m.cell_data.get("gmsh:physical")
    if phys is not None and m.field_data:
        for key, (tag, _dim) in m.field_data.items():
            if key in sets:
                continue
            nodes_of = [
                np.asarray(b.data)[np.asarray(p) == tag].ravel()
                for b, p in zip(m.cells, phys, strict=True)
            ]
            nodes_of = [a for a in nodes_of if a.size]
            if nodes_of:
                sets[key] = np.unique(np.concatenate(nodes_of))
    for key, arr in (m.point_data or {}).items():
        if key.startswith("set:"):
            sets[key[4:]] = np.flatnonzero(np.asarray(arr).ravel() != 0)

    if blocks[0].type == "tetra":
        points, tets = tet4_to_tet10(points, tets)
    # drop unused nodes and renumber
    used = np.unique(tets)
    if used.size != len(points):
        new_index = -np.ones(len(points), dtype=np.int64)
        new_index[used] = np.arange(used.size)
        points = points[used]
        tets = new_index[tets]
        sets = {k: new_index[v[(v < len(new_index))]] for k, v in sets.items()}
        sets = {k: v[v >= 0] for k, v in sets.items()}
    return Mesh(points, tets, sets, name=name)


def to_meshio(
    mesh: Mesh, point_data: Mapping[str, np.ndarray] | None = None, *, with_sets: bool = True
):
    """A :class:`meshio.Mesh` with the tet10 cells, node sets as ``point_sets`` and, when
    `with_sets`, as integer point-data arrays ``set:<name>`` (kept by every format)."""
    import meshio

    pdata = dict(point_data or {})
    if with_sets:
        for key, idx in mesh.node_sets.items():
            flag = np.zeros(mesh.n_nodes, dtype=np.int32)
            flag[idx] = 1
            pdata[f"set:{key}"] = flag
    return meshio.Mesh(
        mesh.nodes,
        [("tetra10", mesh.cells)],
        point_data=pdata,
        point_sets={k: np.asarray(v) for k, v in mesh.node_sets.items()},
    )


def read_mesh(path: str | os.PathLike, *, scale: float = 1.0) -> Mesh:
    """Read a solid tetrahedral mesh (gmsh, Abaqus, Nastran, VTU ...) via meshio.

    Parameters
    ----------
    path : path
        Mesh file; the format follows from the extension.
    scale : float
        Factor applied to coordinates to get metres (e.g. ``1e-3`` for a mesh in mm).
    """
    import meshio

    path = Path(path)
    if not path.exists():
        raise MeshError(f"mesh file {path} does not exist")
    fmt = _EXTENSIONS.get(path.suffix.lower())
    try:
        m = meshio.read(path, file_format=fmt)
    except (Exception, SystemExit) as exc:  # meshio raises many types, and exits on unknown data
        raise MeshError(f"mesh file {path}: cannot be read ({type(exc).__name__}: {exc})") from exc
    mesh = from_meshio(m, name=path.name)
    if scale != 1.0:
        mesh = dataclasses.replace(mesh, nodes=mesh.nodes * scale)
    return mesh


def write_mesh(
    mesh: Mesh, path: str | os.PathLike, point_data: Mapping[str, np.ndarray] | None = None
) -> Path:
    """Write `mesh` to ``.msh`` (gmsh 2.2 binary), ``.vtu``, ``.inp`` or ``.bdf``, atomically,
    with `point_data` (one array per field, ``(nodes,)`` or ``(nodes, components)``; in a
    ``.msh`` file a ``$NodeData`` block each, named by its key, which gmsh opens as a view).

    Binary ``.msh``: a 192k-node tet10 mesh took 0.16 s to write and 1.0 s to read, against
    5.8 s and 5.3 s as text."""
    from cranktrain.results import atomic_path

    path = Path(path)
    fmt = _EXTENSIONS.get(path.suffix.lower())
    if fmt not in {"gmsh", "vtu", "abaqus", "nastran", "vtk", "xdmf"}:
        raise MeshError(f"mesh output {path}: unknown extension (use .msh, .vtu, .inp or .bdf)")
    m = to_meshio(mesh, point_data, with_sets=fmt in {"vtu", "vtk", "xdmf"})
    kwargs = {}
    if fmt == "gmsh":
        m = _gmsh_physical(mesh)
        m.point_data = dict(point_data or {})
        kwargs = {"file_format": "gmsh22", "binary": True}
    elif fmt == "nastran":
        m.point_sets = {}
        kwargs = {"file_format": "nastran"}
    else:
        if fmt in {"vtu", "vtk", "xdmf"}:
            m.point_sets = {}  # carried as the set:<name> point data (no meshio conversion notice)
        kwargs = {"file_format": fmt}
        if fmt == "vtu":
            # binary without zlib: 30 mode shapes of a 192k-node mesh took 0.8 s instead of
            # 7.2 s for a 20 % larger file (field data hardly compresses)
            kwargs["compression"] = None
    with atomic_path(path) as tmp:
        m.write(tmp, **kwargs)
    return path


def _gmsh_physical(mesh: Mesh):
    """A meshio mesh whose node sets are gmsh physical groups of 1-node ``vertex`` cells."""
    import meshio

    cells = [("tetra10", mesh.cells)]
    phys = [np.ones(mesh.n_cells, dtype=np.int32)]
    field_data = {"solid": np.array([1, 3])}
    for tag, (key, idx) in enumerate(sorted(mesh.node_sets.items()), start=2):
        cells.append(("vertex", np.asarray(idx).reshape(-1, 1)))
        phys.append(np.full(len(idx), tag, dtype=np.int32))
        field_data[key] = np.array([tag, 0])
    return meshio.Mesh(
        mesh.nodes,
        cells,
        cell_data={"gmsh:physical": phys, "gmsh:geometrical": phys},
        field_data=field_data,
    )


# ---------------------------------------------------------------------- quality
def quality(mesh: Mesh) -> dict[str, float]:
    """Mesh-quality statistics of the vertex tetrahedra and the curved cells.

    Returns
    -------
    dict
        ``edge_min``, ``edge_max``, ``edge_mean`` [m]; ``radius_ratio_min``/``_mean``
        (3·inradius/circumradius: 1 for a regular tetrahedron, 0 for a flat one);
        ``scaled_jacobian_min`` (min/max of the tet10 Jacobian determinant over the
        quadrature points of each cell; ≤ 0 means an inverted curved cell);
        ``n_poor`` cells with radius ratio below 0.1.
    """
    from cranktrain.geometry.tet10 import jacobian_determinants

    x = mesh.nodes[mesh.cells[:, :4]]
    e = [x[:, j] - x[:, i] for i, j in ((0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3))]
    lengths = np.stack([np.linalg.norm(v, axis=1) for v in e], axis=1)
    vol = np.abs(np.einsum("ij,ij->i", e[0], np.cross(e[2], e[3]))) / 6.0
    # face areas
    faces = ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3))
    area = sum(
        0.5 * np.linalg.norm(np.cross(x[:, b] - x[:, a], x[:, c] - x[:, a]), axis=1)
        for a, b, c in faces
    )
    inradius = 3.0 * vol / area
    # circumradius from the product of opposite edge lengths (Crelle's formula)
    a, b, c = (
        lengths[:, 0] * lengths[:, 5],
        lengths[:, 1] * lengths[:, 3],
        lengths[:, 2] * lengths[:, 4],
    )
    p = (a + b + c) * (a + b - c) * (a - b + c) * (-a + b + c)
    circum = np.sqrt(np.maximum(p, 0.0)) / (24.0 * np.maximum(vol, 1e-300))
    ratio = np.where(circum > 0, 3.0 * inradius / np.maximum(circum, 1e-300), 0.0)
    det = jacobian_determinants(mesh)
    sj = det.min(axis=1) / np.abs(det).max(axis=1)
    return {
        "edge_min": float(lengths.min()),
        "edge_max": float(lengths.max()),
        "edge_mean": float(lengths.mean()),
        "radius_ratio_min": float(ratio.min()),
        "radius_ratio_mean": float(ratio.mean()),
        "scaled_jacobian_min": float(sj.min()),
        "n_poor": int(np.count_nonzero(ratio < 0.1)),
    }
