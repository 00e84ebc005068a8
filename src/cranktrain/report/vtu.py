"""Mode shapes and the rated-speed stress field to VTU files for ParaView (via meshio), and the
mesh with its mode shapes as a gmsh ``.msh`` file for FE pre-processors (:func:`write_modes_msh`).

Mode shapes (:func:`write_modes_vtu`) are on the whole tet10 mesh; the stress field
(:func:`write_stress_vtu`) is on the surface where stresses are recovered, as quadratic
triangles (:func:`write_surface_vtu`), so that no field has a value where there is no result.

Each mode is a point-data vector ``mode_<NN>_<f>Hz`` (mass-normalised shape, scaled so that
its largest displacement is `scale_length` metres, so that "Warp By Vector" with factor 1
shows a visible shape), plus the unscaled fields with the suffix ``_raw`` when asked.
Node sets are written as integer point data ``set:<name>``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from cranktrain.errors import MeshError


def mode_field_name(number: int, frequency: float, mode_type: str) -> str:
    return f"mode_{number:02d}_{frequency:.0f}Hz_{mode_type}"


def write_modes_vtu(
    mesh,
    modes,
    path: str | os.PathLike,
    *,
    scale_length: float | None = None,
    raw: bool = False,
    modes_to_write=None,
) -> Path:
    """Write `mesh` with the shapes of `modes` to `path` (``.vtu``).

    Parameters
    ----------
    mesh : Mesh
    modes : cranktrain.flex.modal.Modes
    path : path
        Output file (``.vtu``).
    scale_length : float, optional
        Largest displacement of each written field [m]; default 5 % of the mesh extent.
    raw : bool
        Also write the mass-normalised fields unscaled.
    modes_to_write : iterable of int, optional
        0-based mode indices; default all.

    Notes
    -----
    Fields are stored in single precision (7 significant digits).
    """
    from cranktrain.geometry.mesh import write_mesh

    extent = float(np.ptp(mesh.nodes, axis=0).max())
    scale_length = 0.05 * extent if scale_length is None else scale_length
    idx = range(modes.n_modes) if modes_to_write is None else modes_to_write
    data = {}
    for i in idx:
        u = modes.shapes[:, i].reshape(mesh.n_nodes, 3)
        peak = np.abs(u).max()
        name = mode_field_name(i + 1, modes.frequencies[i], modes.mode_type[i])
        # single precision: fields to look at (half the file and the time to write it)
        data[name] = (u * (scale_length / peak if peak > 0 else 0.0)).astype(np.float32)
        if raw:
            data[name + "_raw"] = u.astype(np.float32)
    return write_mesh(mesh, path, point_data=data)


def write_modes_msh(mesh, modes, path: str | os.PathLike) -> Path:
    """Write `mesh` with the shapes of `modes` to `path` (gmsh ``.msh``, format 2.2 binary),
    a file gmsh and the FE pre-processors that read gmsh meshes open: the tet10 cells, the
    node sets as physical groups of points, and one ``$NodeData`` vector field per mode named
    as in ``modes.vtu`` (``mode_07_606Hz_bending``: number, frequency [Hz], type) holding the
    mass-normalised shape (``φᵀ M φ = 1``, [m/√kg]) unscaled, in double precision, so that
    the file carries the modes themselves (``modes.nc`` has the exact frequencies)."""
    from cranktrain.geometry.mesh import write_mesh

    if Path(path).suffix.lower() != ".msh":
        raise MeshError(f"mode-shape mesh output {path}: the extension must be .msh")
    data = {
        mode_field_name(i + 1, modes.frequencies[i], modes.mode_type[i]): modes.shapes[:, i]
        .reshape(mesh.n_nodes, 3)
        .astype(np.float64)
        for i in range(modes.n_modes)
    }
    return write_mesh(mesh, path, point_data=data)


#: Reorder the FE Voigt components ``(xx, yy, zz, yz, xz, xy)`` to the VTK order of symmetric
#: tensors ``(xx, yy, zz, xy, yz, xz)`` that ParaView assumes for 6-component arrays.
_FE_TO_VTK = [0, 1, 2, 5, 3, 4]


def surface_faces(mesh, nodes) -> np.ndarray:
    """The 6-node boundary faces of `mesh` whose six nodes are all in `nodes` (mesh node
    numbers), numbered by position in `nodes`: (F, 6) ``(c0, c1, c2, m01, m12, m20)``, the
    node order of VTK's quadratic triangle."""
    from cranktrain.flex.surface_load import boundary_faces

    nodes = np.asarray(nodes, dtype=np.int64)
    faces = boundary_faces(mesh.cells, nodes, mesh.n_nodes)
    local = np.full(mesh.n_nodes, -1, dtype=np.int64)
    local[nodes] = np.arange(nodes.size)
    return local[faces]


def write_surface_vtu(
    points, faces, point_data, path: str | os.PathLike, *, field_data=None
) -> Path:
    """Write a quadratic-triangle surface (``.vtu``, binary, uncompressed, atomically).

    `points` (n, 3) [m], `faces` (F, 6) indices into them (points on no face are written as
    ``vertex`` cells, which ParaView draws as points), `point_data` name -> (n, ...)
    arrays, `field_data` name -> number (a 1-value array of the file's ``<FieldData>``; the
    non-finite left out)."""
    import meshio

    from cranktrain.results import atomic_path

    points = np.asarray(points, dtype=float)
    faces = np.asarray(faces, dtype=np.int64).reshape(-1, 6)
    alone = np.setdiff1d(np.arange(len(points)), faces)
    cells = [("triangle6", faces)] if len(faces) else []  # (meshio fails on an empty block)
    if alone.size:  # drawn as points, so that every value can be seen
        cells.append(("vertex", alone.reshape(-1, 1)))
    m = meshio.Mesh(points, cells, point_data=dict(point_data))
    path = Path(path)
    with atomic_path(path) as tmp:
        m.write(tmp, file_format="vtu", compression=None)
        if field_data:
            _add_field_data(Path(tmp), field_data)
    return path


def _add_field_data(path: Path, field_data) -> None:
    """Add a ``<FieldData>`` block of 1-value Float64 arrays to meshio's VTU at `path` (meshio
    5 writes none); its binary arrays are inline base64, so the file is text."""
    from xml.sax.saxutils import quoteattr

    arrays = "".join(  # non-finite values left out (VTK reads no "nan" in ASCII arrays)
        f'<DataArray type="Float64" Name={quoteattr(str(k))} NumberOfTuples="1" '
        f'format="ascii">{float(v)!r}</DataArray>\n'
        for k, v in field_data.items()
        if np.isfinite(v)
    )
    text = path.read_text(encoding="ascii")
    head = "<UnstructuredGrid>\n"
    if head not in text:
        raise ValueError(f"{path}: no {head.strip()} element to add field data to")
    text = text.replace(head, f"{head}<FieldData>\n{arrays}</FieldData>\n", 1)
    path.write_text(text, encoding="ascii")


def write_stress_vtu(mesh, dynamics, path: str | os.PathLike) -> Path:
    """Write the stress field of the rated-speed dynamics stage on the surface of `mesh` where
    stresses are recovered (``.vtu``, ParaView).

    Parameters
    ----------
    mesh : Mesh
        The crankshaft mesh whose node numbers the ``stress_node`` coordinate refers to.
    dynamics : xarray.Dataset
        With ``stress_field (stress_node, component, snapshot)`` [Pa] in the FE Voigt order
        ``(xx, yy, zz, yz, xz, xy)``, ``von_mises_max (stress_node)`` [Pa] and the
        ``snapshot_angle`` coordinate [deg] (first snapshot: the hot spot's critical angle), as
        written by the pipeline's dynamics stage.
    path : path

    The file holds the stress nodes only (point ``i`` is ``stress_node[i]``) and the 6-node
    boundary faces of the mesh whose nodes are all stress nodes (the pipeline's dynamics stage
    recovers stresses at the fillet nodes: the fillet surface; stress nodes on no such face are
    ``vertex`` cells): stresses are recovered at those nodes and no other,
    and a solid mesh would carry NaN (or a made-up fill value) at the interior nodes, which
    ParaView draws in its NaN colour on any Clip or Slice and blends into the faces next to
    them.  Every field is finite at every point.

    Point data (Pa):

    * ``von_mises_max``: largest von Mises stress over the engine cycle;
    * ``von_mises_hot_spot`` and ``stress_hot_spot``: von Mises and the tensor at the crank angle
      where the hot spot's von Mises stress peaks;
    * ``von_mises_<angle>deg`` and ``stress_<angle>deg`` at each further snapshot angle;
    * ``node`` (the mesh node number) and ``set:<name>`` (1 at the nodes of each mesh node set).

    Tensors are 6-component arrays in ParaView's symmetric order (xx, yy, zz, xy, yz, xz), in
    crank-fixed axes.  Field data: ``hot_spot_angle`` [deg].
    """
    from cranktrain.dynamics.multibody.stress_recovery import von_mises

    n = mesh.n_nodes
    idx = np.asarray(dynamics["stress_node"].values, dtype=np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= n):
        raise ValueError(f"stress results refer to node {idx.max()} but the mesh has {n} nodes")
    field = dynamics["stress_field"].transpose("stress_node", "component", "snapshot").values
    angles = dynamics["snapshot_angle"].values

    data = {"von_mises_max": np.asarray(dynamics["von_mises_max"].values)}
    for k, angle in enumerate(angles):
        label = "hot_spot" if k == 0 else f"{float(angle):05.1f}deg"
        tensor = field[:, :, k].astype(float)
        data[f"von_mises_{label}"] = von_mises(tensor, axis=1)
        data[f"stress_{label}"] = tensor[:, _FE_TO_VTK]
    data["node"] = idx.astype(np.int32)
    for key, members in sorted(mesh.node_sets.items()):
        data[f"set:{key}"] = np.isin(idx, members).astype(np.int32)
    field_data = {"hot_spot_angle": float(angles[0])} if len(angles) else {}
    return write_surface_vtu(
        mesh.nodes[idx], surface_faces(mesh, idx), data, path, field_data=field_data
    )
