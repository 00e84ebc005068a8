"""The durability sweep for ParaView: fillet safety factor, amplitude, mean stress and damage
on the fillet surface, at the critical speed (``safety_factor.vtu``) and at every sweep speed
(``safety_factor.pvd``, a time series whose time is the speed in rpm).

What is written, and why
------------------------
The sweep assesses the fillet nodes only (``fillet_node`` of ``durability.nc``, about a tenth
of the mesh).  On the whole solid mesh the other nodes have no value: written as NaN, they
colour most of the crankshaft in ParaView's NaN colour and blend it into every fillet triangle
that touches a node outside the fillet, and a fill value (0, or any number) would show up as a
result where there is none and pull the automatic colour range.  So the files hold the
**fillet surface only**: the 6-node boundary faces of the tet10 mesh whose six nodes are all
fillet nodes (VTK ``quadratic triangle``), with every fillet node as a point, in the order of
``fillet_node`` (point ``i`` is ``fillet_node[i]``).  Every field is finite at every point, so
ParaView's automatic range is the range of the result and nothing is drawn in the NaN colour;
open ``stress.vtu`` or ``modes.vtu`` alongside for the rest of the crankshaft (same frame).

The safety factor spans two or three decades (1.5 at the hot spot, hundreds where the fillet
is hardly loaded), so on the linear default colour map everything but a few nodes has the
same colour.  ``safety_factor_clipped`` is the safety factor clipped at :data:`CLIP_FACTOR`
times the required safety factor (``[criteria] min_safety_factor``; without one, that many
times the sweep's minimum): its range runs from the minimum to that value, so the default
colour map resolves the critical region; the clip value is the field datum
``safety_factor_clip`` of each file.

Point data (float32 for the results, int32 for flags and numbers):

* ``safety_factor``, ``safety_factor_clipped`` [-], ``stress_amplitude``, ``mean_stress`` [Pa]
  (of the governing cycle) and ``damage`` (Miner damage per engine cycle);
* ``max_von_mises`` [Pa]: the largest von Mises stress of the node over the engine cycle
  (``fillet_max_von_mises``; a sweep from before it was kept has none), defined everywhere;
* ``defined``: 1 where all of those are finite.  0 only at a node without any damaging cycle
  (an infinite safety factor): there both safety factors carry the clip value and the
  stresses and damage 0;
* ``fillet_spurious``: 1 at a node of a degenerate element, set aside from the minimum
  (:mod:`cranktrain.durability.spurious_nodes`); ``critical_node``: 1 at the node of the
  speed's minimum; ``node``: the mesh node number; ``set:<fillet set>``: 1 at the nodes of each
  fillet node set (``fillet_pin_1``, ...), for a Threshold.

Field data: ``speed_rpm``, ``safety_factor_clip``, ``min_safety_factor``.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

__all__ = [
    "CLIP_FACTOR",
    "safety_clip",
    "write_critical_speed_vtu",
    "write_safety_series",
    "write_speed_vtu",
]

#: ``safety_factor_clipped`` is clipped at this many times the required safety factor.
CLIP_FACTOR = 3.0

_RESULTS = {
    "stress_amplitude": "fillet_stress_amplitude",
    "mean_stress": "fillet_mean_stress",
    "damage": "fillet_damage",
}


def safety_clip(ds) -> float:
    """Upper value of ``safety_factor_clipped``: :data:`CLIP_FACTOR` times the sweep's required
    safety factor (attribute ``min_safety_factor_required``), or without a criterion that many
    times the smallest ``min_safety_factor`` of the sweep."""
    required = float(ds.attrs.get("min_safety_factor_required", math.nan))
    if math.isfinite(required) and required > 0:
        return CLIP_FACTOR * required
    lowest = np.asarray(ds["min_safety_factor"].values, dtype=float)
    lowest = lowest[np.isfinite(lowest)]
    return CLIP_FACTOR * float(lowest.min()) if lowest.size else math.inf


def _speed_rpm(ds) -> np.ndarray:
    if "speed_rpm" in ds.coords or "speed_rpm" in ds:
        return np.asarray(ds["speed_rpm"].values, dtype=float)
    return np.asarray(ds["speed"].values, dtype=float) * 30 / math.pi


def _fillet_surface(ds, mesh):
    """(point indices into the mesh, faces (F, 6) in point numbering) of the fillet nodes."""
    from cranktrain.report.vtu import surface_faces

    nodes = np.asarray(ds["fillet_node"].values, dtype=np.int64)
    if nodes.size and (nodes.min() < 0 or nodes.max() >= mesh.n_nodes):
        raise ValueError(
            f"durability results refer to node {nodes.max()} but the mesh has {mesh.n_nodes} nodes"
        )
    return nodes, surface_faces(mesh, nodes)


def _point_data(one, clip: float) -> dict[str, np.ndarray]:
    """The point data of one speed of a durability sweep (``fillet_node`` order)."""
    sf = np.asarray(one["fillet_safety_factor"].values, dtype=float)
    results = {k: np.asarray(one[v].values, dtype=float) for k, v in _RESULTS.items()}
    defined = np.isfinite(sf)
    for values in results.values():
        defined &= np.isfinite(values)
    sf = np.where(defined, sf, clip)
    data = {
        "safety_factor": sf.astype(np.float32),
        "safety_factor_clipped": np.minimum(sf, clip).astype(np.float32),
        **{k: np.where(defined, v, 0.0).astype(np.float32) for k, v in results.items()},
        "defined": defined.astype(np.int32),
    }
    if "fillet_max_von_mises" in one:
        data["max_von_mises"] = np.asarray(one["fillet_max_von_mises"].values, dtype=np.float32)
    nodes = np.asarray(one["fillet_node"].values, dtype=np.int64)
    if "fillet_spurious" in one.coords or "fillet_spurious" in one:
        data["fillet_spurious"] = np.asarray(one["fillet_spurious"].values, dtype=np.int32)
    if "critical_node" in one:
        data["critical_node"] = (nodes == int(one["critical_node"])).astype(np.int32)
    data["node"] = nodes.astype(np.int32)
    if "fillet" in one.coords:
        labels = np.asarray(one["fillet"].values, dtype=str)
        for name in sorted(set(labels.tolist()) - {""}):
            data[f"set:{name}"] = (labels == name).astype(np.int32)
    return data


def write_speed_vtu(one, mesh, path: str | os.PathLike, *, clip: float, surface=None) -> Path:
    """Write one speed of a durability sweep (``durability.nc`` with ``speed`` selected) on the
    fillet surface of `mesh` to `path` (``.vtu``); `clip` is the upper value of
    ``safety_factor_clipped`` (:func:`safety_clip`).  Fields: see the module docstring.
    `surface`: the fillet surface from an earlier call, to reuse."""
    from cranktrain.report.vtu import write_surface_vtu

    nodes, faces = _fillet_surface(one, mesh) if surface is None else surface
    field = {"speed_rpm": float(_speed_rpm(one)), "safety_factor_clip": clip}
    if "min_safety_factor" in one:
        field["min_safety_factor"] = float(one["min_safety_factor"])
    return write_surface_vtu(
        mesh.nodes[nodes], faces, _point_data(one, clip), path, field_data=field
    )


def write_critical_speed_vtu(ds, mesh, path: str | os.PathLike) -> Path:
    """The speed of the sweep's smallest safety factor
    (:func:`~cranktrain.durability.verdict.critical_speed_index`) to `path` (``.vtu``)."""
    from cranktrain.durability.verdict import critical_speed_index

    k = critical_speed_index(ds)
    return write_speed_vtu(ds.isel(speed=k), mesh, path, clip=safety_clip(ds))


def series_file_name(k: int, rpm: float) -> str:
    """Name of the VTU of speed number `k` (0-based) at `rpm`: ``speed_03_2000rpm.vtu``."""
    return f"speed_{k:02d}_{rpm:.0f}rpm.vtu"


def write_safety_series(ds, mesh, path: str | os.PathLike) -> Path:
    """Every speed of the durability sweep `ds` as a ParaView time series: one VTU per speed
    in the folder next to `path` named as its stem (``OUT/safety_factor/speed_03_2000rpm.vtu``;
    VTUs of an earlier sweep there are removed) and the collection `path` (``.pvd``), whose
    ``timestep`` of each data set is the speed in rpm, in increasing order.  ParaView plays it
    with the time controls; the time shown is the speed [rpm].  All files share the upper
    value of ``safety_factor_clipped`` (one clip value for the sweep).  The time steps are
    ``speed_rpm`` rounded to 1e-6 rpm (the speeds come from rad/s: 999.9999999999999)."""
    from cranktrain.results import atomic_path

    path = Path(path)
    folder = path.with_suffix("")
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("speed_*rpm.vtu"):
        old.unlink()
    clip = safety_clip(ds)
    surface = _fillet_surface(ds, mesh)
    rpm = _speed_rpm(ds)
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    collection = ET.SubElement(root, "Collection")
    for i, k in enumerate(np.argsort(rpm, kind="stable")):
        name = series_file_name(i, float(rpm[k]))
        write_speed_vtu(ds.isel(speed=int(k)), mesh, folder / name, clip=clip, surface=surface)
        ET.SubElement(
            collection,
            "DataSet",
            timestep=repr(round(float(rpm[k]), 6)),  # 1000.0, not 999.9999999999999
            group="",
            part="0",
            file=f"{folder.name}/{name}",
        )
    ET.indent(root)
    with atomic_path(path) as tmp:
        ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    return path
