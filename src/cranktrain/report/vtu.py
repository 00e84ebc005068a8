"""Mode shapes to a VTU file for ParaView: one displacement field per mode (via meshio).

Each mode is a point-data vector ``mode_<NN>_<f>Hz`` (mass-normalised shape, scaled so that
its largest displacement is `scale_length` metres, so that "Warp By Vector" with factor 1
shows a visible shape), plus the unscaled fields with the suffix ``_raw`` when asked.
Node sets are written as integer point data ``set:<name>``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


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


#: Reorder the FE Voigt components ``(xx, yy, zz, yz, xz, xy)`` to the VTK order of symmetric
#: tensors ``(xx, yy, zz, xy, yz, xz)`` that ParaView assumes for 6-component arrays.
_FE_TO_VTK = [0, 1, 2, 5, 3, 4]


def write_stress_vtu(mesh, dynamics, path: str | os.PathLike) -> Path:
    """Write the stress field of the rated-speed dynamics stage on `mesh` (``.vtu``, ParaView).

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

    Point data (Pa; NaN at nodes without stress recovery, i.e. the interior):

    * ``von_mises_max``: largest von Mises stress over the engine cycle;
    * ``von_mises_hot_spot`` and ``stress_hot_spot``: von Mises and the tensor at the crank angle
      where the hot spot's von Mises stress peaks;
    * ``von_mises_<angle>deg`` and ``stress_<angle>deg`` at each further snapshot angle.

    Tensors are 6-component arrays in ParaView's symmetric order (xx, yy, zz, xy, yz, xz), in
    crank-fixed axes.
    """
    from cranktrain.dynamics.multibody.stress_recovery import von_mises
    from cranktrain.geometry.mesh import write_mesh

    n = mesh.n_nodes
    idx = np.asarray(dynamics["stress_node"].values, dtype=np.int64)
    if idx.size and (idx.min() < 0 or idx.max() >= n):
        raise ValueError(f"stress results refer to node {idx.max()} but the mesh has {n} nodes")
    field = dynamics["stress_field"].transpose("stress_node", "component", "snapshot").values
    angles = dynamics["snapshot_angle"].values

    def on_mesh(values: np.ndarray) -> np.ndarray:
        out = np.full((n, *values.shape[1:]), np.nan)
        out[idx] = values
        return out

    data = {"von_mises_max": on_mesh(dynamics["von_mises_max"].values)}
    for k, angle in enumerate(angles):
        label = "hot_spot" if k == 0 else f"{float(angle):05.1f}deg"
        tensor = field[:, :, k].astype(float)
        data[f"von_mises_{label}"] = on_mesh(von_mises(tensor, axis=1))
        data[f"stress_{label}"] = on_mesh(tensor[:, _FE_TO_VTK])
    return write_mesh(mesh, path, point_data=data)
