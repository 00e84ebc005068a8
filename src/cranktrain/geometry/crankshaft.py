"""Parametric crankshaft solid (gmsh OpenCASCADE kernel) and its tet10 mesh with named node sets.

The solid is the union of primitive solids: main-journal and crankpin cylinders (each
extended into its neighbouring webs so that no two parts merely touch), webs (the convex
hull of a circle about the main axis and one about each pin they carry, extruded),
counterweight sectors opposite the pins, nose and flange cylinders, and one fillet ring per
pin/journal end (a cylinder minus a torus: the concave quarter-round).  Undercut (recessed)
fillets are cut as the torus moved into the web.  Oil bores (optional) are straight
drillings, one per pin, from the surface of the nearest journal (opposite the pin) to the
outer surface of that pin (:func:`oil_bore_paths`), meshed at the bore radius.

Faces are then recognised by sampling points on them (type and distance to the journal or
pin axis), and become physical groups: ``journal_<j>``, ``pin_<k>``, ``fillet_pin_<k>``,
``fillet_journal_<j>``, ``nose``, ``flange`` (rim and rear face), ``flange_face`` (rear
face), ``oil_bore_<k>`` (the drilling feeding pin ``k``), volume ``crankshaft`` — these are
the node sets of the mesh, plus ``oil_bore_<k>_pin_exit`` / ``_journal_exit`` (the break-out
edges, stress hot spots) and ``fillets``.
Numbering is 1-based from the nose.  Element size in fillets is ``fillet_size_factor``
times the fillet radius (a distance/threshold size field).

The builder is hand-written on gmsh's OCC API (rather than exported from a CAD tool) so
that every geometric parameter of the engine file is a design variable of studies.
"""

from __future__ import annotations

import math

import numpy as np

from cranktrain.errors import GeometryError
from cranktrain.geometry.gmsh_session import mesh_model, session
from cranktrain.geometry.mesh import Mesh
from cranktrain.spec.crankshaft_geometry import CrankshaftGeometry


def _hull_prism(occ, c1, r1, c2, r2, z0, z1):
    """Volumes whose union is the convex hull of two circles, extruded from z0 to z1."""
    h = z1 - z0
    parts = [
        (3, occ.addCylinder(c1[0], c1[1], z0, 0, 0, h, r1)),
        (3, occ.addCylinder(c2[0], c2[1], z0, 0, 0, h, r2)),
    ]
    d = math.hypot(c2[0] - c1[0], c2[1] - c1[1])
    if d > abs(r1 - r2) + 1e-9:
        u = ((c2[0] - c1[0]) / d, (c2[1] - c1[1]) / d)
        n = (-u[1], u[0])
        sb = (r1 - r2) / d
        cb = math.sqrt(max(1.0 - sb * sb, 0.0))
        pts = []
        for sgn in (1.0, -1.0):
            dx, dy = sgn * n[0] * cb + u[0] * sb, sgn * n[1] * cb + u[1] * sb
            pts.append(((c1[0] + r1 * dx, c1[1] + r1 * dy), (c2[0] + r2 * dx, c2[1] + r2 * dy)))
        (a1, a2), (b1, b2) = pts
        ring = [a1, a2, b2, b1]
        ptags = [occ.addPoint(x, y, z0) for x, y in ring]
        lines = [occ.addLine(ptags[i], ptags[(i + 1) % 4]) for i in range(4)]
        loop = occ.addCurveLoop(lines)
        surf = occ.addPlaneSurface([loop])
        ext = occ.extrude([(2, surf)], 0, 0, h)
        parts += [e for e in ext if e[0] == 3]
    return parts


def _sector_prism(occ, radius, angle, direction, z0, z1):
    """Circular sector of `radius` and `angle`, centred on `direction` [rad from +x], extruded."""
    a0, a1 = direction - angle / 2, direction + angle / 2
    c = occ.addPoint(0, 0, z0)
    p0 = occ.addPoint(radius * math.cos(a0), radius * math.sin(a0), z0)
    p1 = occ.addPoint(radius * math.cos(a1), radius * math.sin(a1), z0)
    arc = occ.addCircleArc(p0, c, p1) if angle < math.pi else None
    if arc is None:  # arcs of gmsh are < pi: split in two
        pm = occ.addPoint(radius * math.cos(direction), radius * math.sin(direction), z0)
        arcs = [occ.addCircleArc(p0, c, pm), occ.addCircleArc(pm, c, p1)]
    else:
        arcs = [arc]
    loop = occ.addCurveLoop([occ.addLine(c, p0), *arcs, occ.addLine(p1, c)])
    surf = occ.addPlaneSurface([loop])
    ext = occ.extrude([(2, surf)], 0, 0, z1 - z0)
    return [e for e in ext if e[0] == 3]


def _fillet_ring(occ, center, r, rf, depth, z_face, side):
    """Fillet at a web face: ring (cylinder minus torus) on the shaft side and, for an
    undercut, the torus to cut.  `side` = +1 if the shaft extends towards +z from the face."""
    zc = z_face + side * (rf - depth)
    torus = occ.addTorus(center[0], center[1], zc, r + rf, rf)
    ring = []
    if rf - depth > 1e-9:
        z0, z1 = sorted((z_face, zc))
        cyl = occ.addCylinder(center[0], center[1], z0, 0, 0, z1 - z0, r + rf)
        tool = occ.copy([(3, torus)])
        out, _ = occ.cut([(3, cyl)], tool, removeObject=True, removeTool=True)
        ring = out
    return ring, (3, torus)


def build_solid(gmsh, geom: CrankshaftGeometry) -> int:
    """Build the crankshaft solid in the current gmsh model; return its volume tag."""
    occ = gmsh.model.occ
    parts: list[tuple[int, int]] = []
    cuts: list[tuple[int, int]] = []
    webs = geom.webs
    min_web = min((w.thickness for w in webs), default=0.0)
    overlap = 0.5 * min_web
    rfp, rfj = geom.fillet_radius_pin, geom.fillet_radius_journal
    rw_pin, rw_axis = geom.web_radius_pin(), geom.web_radius_axis()

    def web_at(z):
        return any(w.z_start - 1e-12 <= z <= w.z_end + 1e-12 for w in webs)

    for j in geom.journals:
        z0 = j.z_start - (overlap if web_at(j.z_start) else 0.0)
        z1 = j.z_end + (overlap if web_at(j.z_end) else 0.0)
        parts.append((3, occ.addCylinder(0, 0, z0, 0, 0, z1 - z0, j.diameter / 2)))
        for zf, side in ((j.z_start, 1), (j.z_end, -1)):
            if web_at(zf) and rfj > 0:
                ring, torus = _fillet_ring(
                    occ, (0.0, 0.0), j.diameter / 2, rfj, geom.undercut_depth_journal, zf, side
                )
                parts += ring
                if geom.undercut_depth_journal > 0:
                    cuts.append(torus)
                else:
                    occ.remove([torus])
    for t in geom.throws:
        c = t.center
        z0, z1 = t.z_start - overlap, t.z_end + overlap
        parts.append((3, occ.addCylinder(c[0], c[1], z0, 0, 0, z1 - z0, t.diameter / 2)))
        for zf, side in ((t.z_start, 1), (t.z_end, -1)):
            if rfp > 0:
                ring, torus = _fillet_ring(
                    occ, c, t.diameter / 2, rfp, geom.undercut_depth_pin, zf, side
                )
                parts += ring
                if geom.undercut_depth_pin > 0:
                    cuts.append(torus)
                else:
                    occ.remove([torus])
    for w in webs:
        dirs = np.zeros(2)
        for k in w.throws:
            c = geom.throws[k].center
            parts += _hull_prism(occ, (0.0, 0.0), rw_axis, c, rw_pin, w.z_start, w.z_end)
            dirs += np.asarray(c) / math.hypot(*c)
        if w.counterweight and geom.counterweight_radius > 0 and np.linalg.norm(dirs) > 1e-6:
            opposite = math.atan2(-dirs[1], -dirs[0])
            parts += _sector_prism(
                occ,
                geom.counterweight_radius,
                geom.counterweight_angle,
                opposite,
                w.z_start,
                w.z_end,
            )
    z_first = min(geom.journals[0].z_start, webs[0].z_start if webs else math.inf)
    if geom.nose_length > 0:
        j0 = geom.journals[0]
        ov = min(0.5 * j0.length, overlap or 0.5 * j0.length)
        parts.append(
            (
                3,
                occ.addCylinder(
                    0,
                    0,
                    z_first - geom.nose_length,
                    0,
                    0,
                    geom.nose_length + ov,
                    geom.nose_diameter / 2,
                ),
            )
        )
    if geom.flange_thickness > 0:
        zb = geom.z_body_end
        ov = 0.5 * min(geom.journals[-1].length, min_web or geom.journals[-1].length)
        parts.append(
            (
                3,
                occ.addCylinder(
                    0, 0, zb - ov, 0, 0, geom.flange_thickness + ov, geom.flange_diameter / 2
                ),
            )
        )
    if geom.oil_bore_diameter > 0:
        cuts += _oil_bores(occ, geom)

    body, _ = occ.fuse(parts[:1], parts[1:], removeObject=True, removeTool=True)
    if geom.oil_bore_diameter > 0:
        occ.synchronize()
        for k, a, b in _oil_bore_axes(geom):
            if any(gmsh.model.isInside(3, body[0][1], list(x)) for x in (a, b)):
                raise GeometryError(
                    f"crankshaft.oil_bore_diameter: the drilling into pin {k + 1} would also cut "
                    "a neighbouring part (flange, nose, web or counterweight) where it breaks out"
                )
    if cuts:
        body, _ = occ.cut(body, cuts, removeObject=True, removeTool=True)
    occ.synchronize()
    vols = gmsh.model.getEntities(3)
    if len(vols) != 1:
        raise GeometryError(
            f"crankshaft: the parts do not form one solid ({len(vols)} pieces); check the "
            "web_width, pin and journal dimensions"
        )
    return vols[0][1]


def oil_bore_paths(geom: CrankshaftGeometry) -> list[tuple[int, int, np.ndarray, np.ndarray]]:
    """(throw index, journal index, journal exit, pin exit) of each oil bore, exits in [m].

    One straight drilling feeds each crankpin from its axially nearest main journal (the
    nose-side one on a tie): it leaves the journal surface at journal mid-length on the side
    opposite the pin and breaks out on the outer side of the pin at pin mid-length, so it
    crosses the main axis and the web.  Indices are 0-based.
    """
    out = []
    tie = 1e-9 * max(geom.length, 1e-3)
    for t in geom.throws:
        gap = min(abs(t.position - j.position) for j in geom.journals)
        j = next(j for j in geom.journals if abs(t.position - j.position) <= gap + tie)
        c = np.asarray(t.center)
        d = c / np.linalg.norm(c)
        q0 = np.array([*(-j.diameter / 2 * d), j.position])
        p1 = np.array([*((np.linalg.norm(c) + t.diameter / 2) * d), t.position])
        out.append((t.index, j.index, q0, p1))
    return out


def _oil_bore_axes(geom: CrankshaftGeometry) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """(throw index, start, end) of each drilling tool [m]: the bore path extended at each end
    just beyond the oblique, curved exit (``a tan(angle to the normal) + a² / R + a / 4``), so
    that the drilling breaks out cleanly without reaching a neighbouring part."""
    a = geom.oil_bore_diameter / 2
    out = []
    for k, j, q0, p1 in oil_bore_paths(geom):
        u = (p1 - q0) / np.linalg.norm(p1 - q0)
        c = np.asarray(geom.throws[k].center)
        ext = []
        for point, centre, radius in (
            (q0, np.zeros(2), geom.journals[j].diameter / 2),
            (p1, c, geom.throws[k].diameter / 2),
        ):
            normal = (point[:2] - centre) / radius
            cos = max(abs(float(normal @ u[:2])), 0.2)
            ext.append(a * math.sqrt(1.0 - cos**2) / cos + a * a / radius + 0.25 * a)
        out.append((k, q0 - ext[0] * u, p1 + ext[1] * u))
    return out


def oil_bore_volume(geom: CrankshaftGeometry) -> float:
    """Drilled volume [m³]: ``pi d² / 4`` times the bore length between its exits, summed.

    Exact for plane exit surfaces (an oblique cut removes as much as it adds about the axis
    point); the curvature of the journal and pin surfaces at the exits changes it slightly
    (-0.09 % for a 5 mm bore in the three-cylinder crankshaft)."""
    area = np.pi * geom.oil_bore_diameter**2 / 4
    return float(sum(area * np.linalg.norm(p1 - q0) for *_, q0, p1 in oil_bore_paths(geom)))


def _oil_bores(occ, geom: CrankshaftGeometry) -> list[tuple[int, int]]:
    r_bore = geom.oil_bore_diameter / 2
    return [(3, occ.addCylinder(*a, *(b - a), r_bore)) for _, a, b in _oil_bore_axes(geom)]


def _distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    u = (b - a) / np.linalg.norm(b - a)
    rel = p - a
    return np.linalg.norm(rel - np.outer(rel @ u, u), axis=1)


# ---------------------------------------------------------------------- face recognition
def _sample(gmsh, tag: int, n: int = 5) -> np.ndarray:
    lo, hi = gmsh.model.getParametrizationBounds(2, tag)
    us = np.linspace(lo[0], hi[0], n + 2)[1:-1]
    vs = np.linspace(lo[1], hi[1], n + 2)[1:-1]
    uv = np.array([(u, v) for u in us for v in vs]).ravel()
    pts = np.asarray(gmsh.model.getValue(2, tag, uv)).reshape(-1, 3)
    inside = (
        np.asarray(gmsh.model.isInside(2, tag, uv, parametric=True))
        if hasattr(gmsh.model, "isInside")
        else None
    )
    if inside is not None and inside.size == len(pts) and inside.any():
        pts = pts[inside.astype(bool)]
    return pts


def _classify_faces(gmsh, geom: CrankshaftGeometry) -> dict[str, list[int]]:
    groups: dict[str, list[int]] = {}
    scale = max(j.diameter for j in geom.journals)
    tol = 1e-4 * scale
    rfp, rfj = geom.fillet_radius_pin, geom.fillet_radius_journal
    z_first = min(geom.journals[0].z_start, geom.webs[0].z_start if geom.webs else math.inf)
    zb = geom.z_body_end
    bores = _oil_bore_axes(geom) if geom.oil_bore_diameter > 0 else []

    def add(name, tag):
        groups.setdefault(name, []).append(tag)

    for _, tag in gmsh.model.getEntities(2):
        kind = gmsh.model.getType(2, tag)
        p = _sample(gmsh, tag)
        r_axis = np.hypot(p[:, 0], p[:, 1])
        z = p[:, 2]
        if geom.flange_thickness > 0 and np.all(z >= zb - tol):
            add("flange", tag)
            if kind == "Plane" and np.all(np.abs(z - geom.z_rear) < tol):
                add("flange_face", tag)
            continue
        if (
            geom.nose_length > 0
            and kind == "Cylinder"
            and np.all(z <= z_first + tol)
            and np.allclose(r_axis, geom.nose_diameter / 2, atol=tol)
        ):
            add("nose", tag)
            continue
        done = False
        for j in geom.journals:
            rj = j.diameter / 2
            if (
                kind == "Cylinder"
                and np.allclose(r_axis, rj, atol=tol)
                and np.all((z >= j.z_start - tol) & (z <= j.z_end + tol))
            ):
                add(f"journal_{j.index + 1}", tag)
                done = True
                break
            if (
                kind == "Torus"
                and rfj > 0
                and np.all((r_axis >= rj - tol) & (r_axis <= rj + 2 * rfj + tol))
                and np.all(np.minimum(np.abs(z - j.z_start), np.abs(z - j.z_end)) <= 2 * rfj + tol)
            ):
                add(f"fillet_journal_{j.index + 1}", tag)
                done = True
                break
        if done:
            continue
        for t in geom.throws:
            c = t.center
            rp = t.diameter / 2
            r_pin = np.hypot(p[:, 0] - c[0], p[:, 1] - c[1])
            if (
                kind == "Cylinder"
                and np.allclose(r_pin, rp, atol=tol)
                and np.all((z >= t.z_start - tol) & (z <= t.z_end + tol))
            ):
                add(f"pin_{t.index + 1}", tag)
                break
            if (
                kind == "Torus"
                and rfp > 0
                and np.all((r_pin >= rp - tol) & (r_pin <= rp + 2 * rfp + tol))
                and np.all(np.minimum(np.abs(z - t.z_start), np.abs(z - t.z_end)) <= 2 * rfp + tol)
            ):
                add(f"fillet_pin_{t.index + 1}", tag)
                break
        else:
            if geom.oil_bore_diameter > 0 and kind == "Cylinder":
                for j, a, b in bores:
                    if np.allclose(
                        _distance_to_segment(p, a, b), geom.oil_bore_diameter / 2, atol=tol
                    ):
                        add(f"oil_bore_{j + 1}", tag)  # j: the throw it feeds
                        break
    return groups


def _threshold(f, faces, fine, coarse, dist_min, dist_max) -> int:
    """A size field: `fine` within `dist_min` of `faces`, growing linearly to `coarse`."""
    dist = f.add("Distance")
    f.setNumbers(dist, "SurfacesList", faces)
    f.setNumber(dist, "Sampling", 40)
    thr = f.add("Threshold")
    f.setNumber(thr, "InField", dist)
    f.setNumber(thr, "SizeMin", fine)
    f.setNumber(thr, "SizeMax", coarse)
    f.setNumber(thr, "DistMin", dist_min)
    f.setNumber(thr, "DistMax", dist_max)
    return thr


def mesh_crankshaft(
    geom: CrankshaftGeometry,
    *,
    size: float | None = None,
    fillet_size_factor: float | None = None,
    curved: bool | None = None,
    refine_fillets: bool = True,
    threads: int = 1,
    fillet_growth: float | None = None,
    field: str = "mesh size",
) -> Mesh:
    """Build and mesh a parametric crankshaft with 10-node tetrahedra.

    Parameters
    ----------
    geom : CrankshaftGeometry
        Validated geometry (``geom.validate()`` is called again here).
    size : float, optional
        Global element size [m]; default ``geom.mesh.size``.
    fillet_size_factor : float, optional
        Element size in fillets as a fraction of the fillet radius; default from `geom`.
    curved : bool, optional
        Mid-edge nodes on the CAD surfaces; default from `geom`.
    refine_fillets : bool
        Apply the fillet size field (off: uniform `size`, for quick coarse meshes).
    threads : int
        gmsh threads.  Keep 1 for reproducible meshes: with 2 threads gmsh returned a
        different mesh of the same model (131,280 instead of 131,569 nodes at 7 mm).
    fillet_growth : float, optional
        Distance over which the element size returns from the fillet size to `size`, in
        units of ``size - fillet size`` (default 4 with refinement, 2 without).  The size
        grows by about ``1 / fillet_growth`` per unit distance: at 4 (ratio ~1.25 per element)
        and factor 0.25 on this crankshaft's 2.5 mm fillets nearly every point is graded
        (1.86M nodes at 7 mm, 236 s); 2 (ratio ~1.5) gave 1.25M nodes (200 s, shared machine).
    field : str
        How a refusal of too fine a mesh names the setting (``"--size"``), see
        :meth:`~cranktrain.spec.crankshaft_geometry.CrankshaftGeometry.check_mesh_size`.

    Returns
    -------
    Mesh
        Node sets named after the physical groups (module docstring), plus ``fillets``
        (all fillet nodes) and ``surface``-free volume.
    """
    geom.validate()
    size = geom.mesh.size if size is None else size
    factor = geom.mesh.fillet_size_factor if fillet_size_factor is None else fillet_size_factor
    curved = geom.mesh.curved if curved is None else curved
    geom.check_mesh_size(size, factor, refine_fillets, field=field)
    with session(threads=threads) as gmsh:
        gmsh.model.add("crankshaft")
        vol = build_solid(gmsh, geom)
        groups = _classify_faces(gmsh, geom)
        gmsh.model.addPhysicalGroup(3, [vol], name="crankshaft")
        for name in sorted(groups):
            gmsh.model.addPhysicalGroup(2, groups[name], name=name)
        fillet_faces = [t for k, v in groups.items() if k.startswith("fillet_") for t in v]
        for k, v in groups.items():  # drillings break out obliquely: MeshAdapt copes best
            if k.startswith("oil_bore_"):
                for t in v:
                    gmsh.model.mesh.setAlgorithm(2, t, 1)
        opt = gmsh.option
        opt.setNumber("Mesh.MeshSizeFromPoints", 0)
        opt.setNumber("Mesh.MeshSizeFromCurvature", 0)
        opt.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        rf = (
            min(x for x in (geom.fillet_radius_pin, geom.fillet_radius_journal) if x > 0)
            if (geom.fillet_radius_pin > 0 or geom.fillet_radius_journal > 0)
            else 0.0
        )
        # without refinement, still about one element across the quarter-round (arc π rf / 2):
        # coarser elements on the tori make the surface mesher fail or stall
        fine = factor * rf if refine_fillets else 2.0 * rf
        f = gmsh.model.mesh.field
        fields = []
        if fillet_faces and fine < size:
            growth = fillet_growth or (4.0 if refine_fillets else 2.0)
            fields.append(
                _threshold(f, fillet_faces, fine, size, 0.5 * rf, 0.5 * rf + growth * (size - fine))
            )
        bore_faces = [t for k, v in groups.items() if k.startswith("oil_bore_") for t in v]
        bore_size = geom.oil_bore_diameter / 2
        if bore_faces and bore_size < size:
            fields.append(_threshold(f, bore_faces, bore_size, size, 0.0, 4.0 * (size - bore_size)))
        if fields:
            fmin = f.add("Min")
            f.setNumbers(fmin, "FieldsList", fields)
            f.setAsBackgroundMesh(fmin)
        mesh = mesh_model(gmsh, size=size, curved=curved, name="crankshaft")
    fillets = [v for k, v in mesh.node_sets.items() if k.startswith("fillet_")]
    if fillets:
        mesh = mesh.with_node_sets(fillets=np.unique(np.concatenate(fillets)))
    if geom.oil_bore_diameter > 0:
        mesh = _oil_bore_exits(mesh, geom)
    return mesh


def _oil_bore_exits(mesh: Mesh, geom: CrankshaftGeometry) -> Mesh:
    """Add ``oil_bore_<k>_pin_exit`` and ``oil_bore_<k>_journal_exit``: the nodes on the edge
    where bore ``k`` breaks out of its pin and journal surfaces (the stress hot spots), i.e.
    the nodes the bore's surface mesh shares with the pin's and the journal's."""
    sets = {}
    for k, j, _, _ in oil_bore_paths(geom):
        name = f"oil_bore_{k + 1}"
        bore = mesh.node_sets.get(name)
        if bore is None:
            raise GeometryError(
                f"crankshaft.oil_bore_diameter: the drilling into pin {k + 1} left no bore "
                "surface (it misses the solid); check the pin and journal dimensions"
            )
        for part, where in ((f"pin_{k + 1}", "pin"), (f"journal_{j + 1}", "journal")):
            exit_nodes = np.intersect1d(bore, mesh.node_sets.get(part, np.empty(0, int)))
            if exit_nodes.size == 0:
                raise GeometryError(
                    f"crankshaft.oil_bore_diameter: the drilling into pin {k + 1} does not "
                    f"break out of the {part} surface (it exits into a web or fillet)"
                )
            sets[f"{name}_{where}_exit"] = exit_nodes
    return mesh.with_node_sets(**sets)


def solid_volume(geom: CrankshaftGeometry) -> tuple[float, np.ndarray]:
    """CAD volume [m³] and centroid [m] of the solid (OCC mass properties)."""
    with session() as gmsh:
        gmsh.model.add("crankshaft")
        vol = build_solid(gmsh, geom)
        v = gmsh.model.occ.getMass(3, vol)
        c = np.asarray(gmsh.model.occ.getCenterOfMass(3, vol))
    return float(v), c
