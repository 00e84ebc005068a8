"""Measurement: convergence of the peak fillet stress over fillet refinement, for several ways of
recovering the surface stress from the tet10 displacement field.

Not a timing benchmark: it prints, for each recovery, the fillet stress concentration factors
per fillet element size, the observed order, the Richardson value and Roache's grid
convergence index of every three consecutive levels (``cranktrain.flex.convergence``), and for
the stepped shaft whether the band brackets the published factor.  Cases:

``shaft``
    The stepped shaft of ``tests/validation/test_fillet_stress_convergence.py`` (D/d 1.5,
    r/d 0.1, pure bending and torsion; Pilkey & Pilkey, *Peterson's Stress Concentration
    Factors*, 3rd ed. 2008: K_t 1.743 and 1.413), fillets at ``--shaft-factors`` of r.  It
    also prints the node-to-node scatter of the torsion stress, which is axisymmetric: the
    standard deviation of the fillet nodes' stress about a smooth fit over the fillet angle
    (every node at one angle should carry the same stress).
``bay``
    The first crank bay of ``--engine`` (the ``cranktrain scf`` model: UR M53's unit load
    cases), global size ``--size``, fillets at ``--bay-factors`` of r; factors ``alpha_B``,
    ``alpha_T``, ``beta_B``, ``beta_T`` (peak over the fillet nodes, without the spurious-node
    skip of ``cranktrain.durability.scf``); the GCI with the nominal fillet sizes and with the
    achieved ones (median fillet edge length, which gmsh does not make coarser than about
    1.5 r).

Recoveries (all linear in the displacements, so that each could be applied to stress modes):

``nodal``
    The package's: exact tet10 stress at each node of every element, unweighted average over
    the elements sharing the node (``cranktrain.flex.stress.nodal_stress``).
``membrane``
    A membrane coating: plane stress from the surface strain, i.e. the tangential derivatives
    of the displacement on the 6-node boundary faces (no normal derivative), face-area
    averaged at the node; the surface-stress reading of fatigue post-processors.
``spr``
    Superconvergent patch recovery (Zienkiewicz & Zhu, Int. J. Numer. Meth. Eng. 33 (1992)
    1331): a complete quadratic least-squares fit of the stresses at the 4-point Gauss points
    of the elements round each vertex (one ring, or two for ``spr2``), evaluated at the node
    (mid-edge nodes: mean of their two vertices' fits).
``fit``
    A moving least-squares fit (Wendland C2 weight, linear in x, y, z) of the nodal-averaged
    stresses of the surface nodes within ``1.5 h`` of each node, ``h`` the mean edge length
    of the cells at that node (the patch shrinks with the mesh).

Usage::

    python benchmarks/fillet_stress_recovery.py shaft
    python benchmarks/fillet_stress_recovery.py bay --engine three-cylinder --size "16 mm"
    python benchmarks/fillet_stress_recovery.py shaft --recoveries nodal membrane
    python benchmarks/fillet_stress_recovery.py bay --bay-factors 1.02 1.01 1 0.99 0.98

The last one requests sizes a hair apart: the spread of the factors is the scatter of the
unstructured mesh at one resolution (no index is computed where the sizes do not decrease).
Measured figures: docs/fatigue.md ("Why the fillet stress does not converge").
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
import types
from pathlib import Path

import numpy as np

from cranktrain.flex.convergence import grid_convergence_index
from cranktrain.flex.stress import boundary_node_ids, nodal_stress
from cranktrain.flex.surface_stress import membrane_stress
from cranktrain.geometry.tet10 import TET10_EDGES, shape_functions, shape_gradients, tet_rule

RECOVERIES = ("nodal", "membrane", "spr", "spr2", "fit")
VOIGT = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))


def tensors(s):
    """(n, 6, k) FE Voigt -> (n, k, 3, 3)."""
    t = np.empty((s.shape[0], s.shape[2], 3, 3))
    for i, (a, b) in enumerate(VOIGT):
        t[:, :, a, b] = t[:, :, b, a] = s[:, i, :]
    return t


def voigt(t):
    """(..., 3, 3, k) -> (..., 6, k)."""
    return np.stack([t[..., a, b, :] for a, b in VOIGT], axis=-2)


def hooke(E, nu):
    return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))


def element_stress(nodes, cells, u, E, nu, elems, points):
    """Stress (e, q, 6, k) [Pa] and positions (e, q, 3) at reference `points` of cells `elems`."""
    dn = shape_gradients(points)  # (q, 10, 3)
    x = nodes[cells[elems]]  # (e, 10, 3)
    jac = np.einsum("eai,qaj->eqij", x, dn)
    dndx = np.einsum("qaj,eqji->eqai", dn, np.linalg.inv(jac))
    k = u.shape[1]
    grad = np.einsum("eqaj,eaiz->eqijz", dndx, u.reshape(-1, 3, k)[cells[elems]])
    lam, mu = hooke(E, nu)
    eps = 0.5 * (grad + grad.transpose(0, 1, 3, 2, 4))
    tr = np.einsum("eqiiz->eqz", eps)
    sig = 2 * mu * eps + lam * tr[:, :, None, None, :] * np.eye(3)[None, None, :, :, None]
    return voigt(sig), np.einsum("qa,eai->eqi", shape_functions(points), x)


def membrane(nodes, cells, u, E, nu, ids):
    """Membrane-coating stress (len(ids), 6, k) at boundary nodes `ids`: the package's
    (:func:`cranktrain.flex.surface_stress.membrane_stress`)."""
    return membrane_stress(nodes, cells, u, E, nu, ids)


def _quadratic(x):
    return np.column_stack(
        [np.ones(len(x)), x, *(x[:, i] * x[:, j] for i in range(3) for j in range(i, 3))]
    )


def spr(nodes, cells, u, E, nu, ids, rings=1):
    """Zienkiewicz-Zhu patch recovery at nodes `ids` (module docstring)."""
    corners = cells[:, :4]
    is_vertex = np.zeros(len(nodes), dtype=bool)
    is_vertex[corners.ravel()] = True
    ends = {}
    for e, (i, j) in enumerate(TET10_EDGES.tolist()):
        pairs = zip(cells[:, i].tolist(), cells[:, j].tolist(), strict=True)
        ends.update(zip(cells[:, 4 + e].tolist(), pairs, strict=True))
    order = np.argsort(corners.ravel(), kind="stable")
    start = np.searchsorted(corners.ravel()[order], np.arange(len(nodes) + 1))

    def ring(v):
        return order[start[v] : start[v + 1]] // 4

    vertices = sorted({w for v in ids.tolist() for w in ([v] if is_vertex[v] else ends[v])})
    patches = {}
    for v in vertices:
        el = ring(v)
        for _ in range(rings - 1):
            el = np.unique(np.concatenate([ring(w) for w in np.unique(corners[el])]))
        patches[v] = el
    used = np.unique(np.concatenate(list(patches.values())))
    sig, pos = element_stress(nodes, cells, u, E, nu, used, tet_rule(2)[0])
    local = np.full(len(cells), -1)
    local[used] = np.arange(len(used))
    k = u.shape[1]
    fits = {}
    for v in vertices:
        el = local[patches[v]]
        x = pos[el].reshape(-1, 3) - nodes[v]
        h = np.abs(x).max()
        coef = np.linalg.lstsq(_quadratic(x / h), sig[el].reshape(-1, 6 * k), rcond=None)[0]
        fits[v] = (coef, h)
    out = np.empty((len(ids), 6, k))
    for i, v in enumerate(ids.tolist()):
        vals = [
            _quadratic((nodes[v] - nodes[w])[None] / fits[w][1]) @ fits[w][0]
            for w in ([v] if is_vertex[v] else ends[v])
        ]
        out[i] = np.mean(vals, axis=0).reshape(6, k)
    return out


def surface_fit(nodes, cells, u, E, nu, ids, c=1.5):
    """Moving least-squares fit of the surface nodes' averaged stresses (module docstring)."""
    from scipy.spatial import cKDTree

    surface = boundary_node_ids(nodes, cells)
    s = nodal_stress(nodes, cells, u, E, nu, surface)
    edge = np.linalg.norm(
        nodes[cells[:, [0, 0, 0, 1, 1, 2]]] - nodes[cells[:, [1, 2, 3, 2, 3, 3]]], axis=2
    )
    h = np.bincount(cells.ravel(), np.repeat(edge.mean(axis=1), 10), len(nodes))
    h /= np.maximum(np.bincount(cells.ravel(), None, len(nodes)), 1)
    tree = cKDTree(nodes[surface])
    out = np.empty((len(ids), 6, u.shape[1]))
    for i, v in enumerate(ids.tolist()):
        radius = c * h[v]
        near = np.array(tree.query_ball_point(nodes[v], radius))
        x = (nodes[surface[near]] - nodes[v]) / radius
        r = np.linalg.norm(x, axis=1)
        w = (1 - r) ** 4 * (4 * r + 1)
        basis = np.column_stack([np.ones(len(x)), x])
        row = np.linalg.lstsq(basis.T @ (w[:, None] * basis), (basis * w[:, None]).T, rcond=None)[
            0
        ][0]
        out[i] = np.einsum("j,jab->ab", row, s[near])
    return out


def recover(name, nodes, cells, u, E, nu, ids):
    ids = np.asarray(ids, dtype=np.int64)
    if name == "nodal":
        return nodal_stress(nodes, cells, u, E, nu, ids)
    if name == "membrane":
        return membrane(nodes, cells, u, E, nu, ids)
    if name in ("spr", "spr2"):
        return spr(nodes, cells, u, E, nu, ids, rings=1 if name == "spr" else 2)
    return surface_fit(nodes, cells, u, E, nu, ids)


def principal(s):
    return np.linalg.eigvalsh(tensors(s))  # (n, k, 3) ascending


def gci_text(sizes, values, reference=None):
    """The index of every three consecutive levels (none where the sizes do not decrease:
    levels requested a hair apart to measure the scatter at one resolution)."""
    if any(b >= a for a, b in itertools.pairwise(sizes)):
        return "sizes do not decrease: no index"
    parts = []
    for i in range(len(values) - 2):
        g = grid_convergence_index(sizes[i : i + 3], values[i : i + 3])
        text = (
            f"[{i}-{i + 2}] p {g.order:5.2f} Richardson {g.extrapolated:.4f} "
            f"band ±{100 * g.relative_error:4.1f}% (Fs {g.safety:g})"
        )
        if reference is not None:
            text += " brackets" if abs(g.value - reference) <= g.error else " misses"
        parts.append(text)
    return " | ".join(parts)


def fillet_angle(x, rho_c, r):
    """Angle [rad] of points `x` (n, 3) on a shoulder fillet of radius `r` whose centre circle
    has the radius `rho_c` (its axial position found from the points)."""
    rho = np.hypot(x[:, 0], x[:, 1])
    half = np.sqrt(np.clip(r**2 - (rho - rho_c) ** 2, 0.0, None))
    centres = [np.median(x[:, 2] + sign * half) for sign in (1, -1)]
    z_c = min(centres, key=lambda z: np.abs(np.hypot(rho - rho_c, x[:, 2] - z) - r).max())
    return np.arctan2(x[:, 2] - z_c, rho_c - rho)


def shaft(args):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "validation"))
    import test_fillet_stress_convergence as case

    from cranktrain.flex.assembly import assemble
    from cranktrain.flex.solvers import factorize
    from cranktrain.geometry.gmsh_session import mesh_stepped_shaft

    nominal = 32 / (math.pi * case.d**3)
    levels = []
    for f in args.shaft_factors:
        mesh = mesh_stepped_shaft(
            case.d, case.D, case.r, case.SMALL, case.LARGE, size=case.SIZE, fillet_size=f * case.r
        )
        K, _ = assemble(mesh, case.E, case.NU, 7850.0)
        free = np.setdiff1d(np.arange(mesh.n_dofs), mesh.dofs("end_0"))
        u = np.zeros((mesh.n_dofs, 2))
        solver = factorize(K[free][:, free].tocsr())
        try:
            u[free] = solver.solve(case._end_loads(mesh)[free])
        finally:
            solver.free()
        levels.append((mesh, u))
        print(f"fillet {f} r: {mesh.n_nodes} nodes", flush=True)
    for name in args.recoveries:
        rows = {"bending": [], "torsion": []}
        scatter = []
        for mesh, u in levels:
            ids = mesh.node_set("fillet")
            p = principal(recover(name, mesh.nodes, mesh.cells, u, case.E, case.NU, ids))
            rows["bending"].append(float(p[:, 0, 2].max()) / nominal)
            tau = 0.5 * (p[:, 1, 2] - p[:, 1, 0]) / (nominal / 2)
            rows["torsion"].append(float(tau.max()))
            angle = fillet_angle(mesh.nodes[ids], case.d / 2 + case.r, case.r)
            scatter.append(np.std(tau - np.polyval(np.polyfit(angle, tau, 8), angle)) / tau.max())
        for load, values in rows.items():
            print(
                f"{name:9s} {load:8s} "
                + " ".join(f"{v:.4f}" for v in values)
                + f" (Peterson {case.PILKEY[load]}) "
                + gci_text([f * case.r for f in args.shaft_factors], values, case.PILKEY[load])
            )
        print(f"{name:9s} torsion node scatter " + " ".join(f"{100 * s:.2f}%" for s in scatter))


def bay(args):
    from cranktrain.cli.mesh import parse_length
    from cranktrain.durability import scf
    from cranktrain.durability.m53 import polar_section_modulus, web_section_modulus
    from cranktrain.flex.scf_load_cases import solve_load_cases
    from cranktrain.geometry.crank_bay import bay_geometry, crank_bays
    from cranktrain.geometry.crankshaft import mesh_crankshaft
    from cranktrain.spec import load_engine

    engine = load_engine(args.engine)
    geometry, material = engine.crankshaft, engine.materials["crankshaft"]
    E, nu = material.youngs_modulus, material.poisson_ratio
    first = crank_bays(geometry)[0]
    local = bay_geometry(geometry, first)
    dims = scf._dimensions(
        geometry, first.throws[0], [geometry.journals[j] for j in first.journals]
    )
    nominal = {
        "alpha_B": 1 / web_section_modulus(dims),
        "alpha_T": 1 / polar_section_modulus(dims.crankpin_diameter, dims.crankpin_bore),
        "beta_B": 1 / web_section_modulus(dims),
        "beta_T": 1 / polar_section_modulus(dims.journal_diameter, dims.journal_bore),
    }
    size = parse_length(args.size, "--size")
    levels, achieved = [], []
    for f in args.bay_factors:
        mesh = mesh_crankshaft(local, size=size, fillet_size_factor=f)
        cases = solve_load_cases(mesh, local, E, nu)
        levels.append(cases)
        edge = scf._fillet_edge_length(mesh, cases.fillets)
        achieved.append(edge / min(local.fillet_radius_pin, local.fillet_radius_journal))
        print(f"fillet {f} r: {mesh.n_nodes} nodes, fillet edge {achieved[-1]:.3f} r", flush=True)
    for name in args.recoveries:
        rows = {k: [] for k in nominal}
        for cases in levels:
            ids = np.unique(np.concatenate(list(cases.fillets.values())))
            s = recover(name, cases.mesh.nodes, cases.mesh.cells, cases.displacement, E, nu, ids)
            view = types.SimpleNamespace(
                stress={k: s[np.searchsorted(ids, v)] for k, v in cases.fillets.items()}
            )
            bending, torsion = cases.case_index("bending", 0), cases.case_index("torsion")
            for k, (kind, case, measure) in {
                "alpha_B": ("pin", bending, 0),
                "alpha_T": ("pin", torsion, 1),
                "beta_B": ("journal", bending, 0),
                "beta_T": ("journal", torsion, 1),
            }.items():
                peak = max(
                    scf._measures(v[:, :, case])[measure].max()
                    for f, v in view.stress.items()
                    if f.startswith(kind)
                )
                rows[k].append(float(peak / nominal[k]))
        for k, values in rows.items():
            print(f"{name:9s} {k:8s} " + " ".join(f"{v:.4f}" for v in values))
            print(f"{'':18s} nominal sizes:  " + gci_text(args.bay_factors, values))
            print(f"{'':18s} achieved sizes: " + gci_text(achieved, values))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case", choices=("shaft", "bay"))
    parser.add_argument("--recoveries", nargs="+", choices=RECOVERIES, default=list(RECOVERIES))
    parser.add_argument("--shaft-factors", nargs="+", type=float, default=[1.0, 0.7, 0.5, 0.35])
    parser.add_argument("--engine", default="three-cylinder")
    parser.add_argument("--size", default="16 mm", help="global element size of the bay")
    parser.add_argument(
        "--bay-factors", nargs="+", type=float, default=[2.0, 1.4142, 1.0, 0.7071, 0.5]
    )
    args = parser.parse_args(argv)
    (shaft if args.case == "shaft" else bay)(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
