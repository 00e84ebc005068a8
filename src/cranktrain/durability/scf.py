"""Stress concentration factors of the crankpin and journal fillets the classification way:
finite elements (IACS UR M53 Appendix III) beside the empirical formulas of UR M53 §3.

For every bay of the crankshaft (:mod:`cranktrain.geometry.crank_bay`) the one-bay model is
meshed and loaded with the guidance's unit load cases (:mod:`cranktrain.flex.scf_load_cases`);
each fillet's peak stress is referred to the nominal stress UR M53 §2 defines
(:mod:`cranktrain.durability.m53`):

======== ======================== ===================================== ====================
factor   fillet, load case        FE stress (maximum over the fillet)   nominal stress
======== ======================== ===================================== ====================
alpha_B  crankpin, bending        von Mises                             ``M / W_eqw``
beta_B   journal, bending         von Mises                             ``M / W_eqw``
alpha_T  crankpin, torsion        ``τ_equiv = (σ_1 - σ_3)/2``           ``T / W_P(D)``
beta_T   journal, torsion         ``τ_equiv = (σ_1 - σ_3)/2``           ``T / W_P(D_G)``
beta_Q   journal, shear           von Mises ``σ_3P``                    ``Q / (B W)``
======== ======================== ===================================== ====================

(``W_eqw = B W²/6``, ``W_P = π d³/16``; the guidance's §3.1 defines ``τ_equiv`` as the largest
of the half differences of the principal stresses, and §3.2 asks for von Mises stresses in
bending, principal stresses in torsion, §1.1.2).  ``beta_Q`` follows the guidance's §3.3.1
("method 1"): the three-point bending stress splits into its bending and shear parts,
``σ_3P = β_B σ_N3P + β_Q σ_Q3P``, with ``σ_N3P = R L_1 / W_eqw`` the nominal bending stress
of the web centre and ``σ_Q3P = R / (B W)`` the nominal shear stress, ``R`` the reaction of
the journal next to the fillet, ``L_1`` the distance of the web centre from that journal's
centre.  Each factor is the largest over the fillets of its kind in the throw (both ends of
the crankpin, both journal fillets).

At each factor's hot spot the guidance's two mesh-quality criteria (§2.3) are evaluated: the
smallest principal stress (the one normal to the free surface) below 3 % of the largest, and
the unaveraged stresses of every element at the node within 5 % of the nodal average.

Scope: UR M53 covers one crank throw between two main bearings.  In a bay with two throws
(the opposed-piston example's inner and outer throw sharing their middle web) the finite
element factors are those of the real bay, while the empirical ones are those of a single
throw of the same dimensions; such throws are flagged ``covered = 0``.  The empirical
formulas' validity ranges (UR M53 §3.1) are checked and every violation is listed.  The
results' file (``scf.nc`` / CSV), its reader and the printed table:
:mod:`cranktrain.durability.scf_file`.

Sources: IACS UR M53 "Calculation of crankshafts for I.C. engines", Rev. 2 (2011) Appendix
III, the FE guidance; its §1.1 (objective, von Mises for bending and principal stresses for
torsion, unit loads, linear elastic analysis, oil bores not covered, checking the element
accuracy on a simple geometry against the analytical solution) was read in the imorules.com
copy; §2-§3 (model extent, mesh recommendations, quality criteria, load cases, ``τ_equiv``,
method 1) follow the guidance as recalled from the classification societies' adoptions of it
and could not be re-read here (recorded in docs/fatigue.md).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from cranktrain.durability.critical_plane import from_fe_order, principal_stresses, von_mises
from cranktrain.durability.m53 import (
    CrankThrow,
    M53ValidityWarning,
    StressConcentration,
    polar_section_modulus,
    stress_concentration_factors,
    web_area,
    web_section_modulus,
)
from cranktrain.durability.spurious_nodes import SPURIOUS_DEVIATION
from cranktrain.errors import EngineSpecError

#: The five fillet factors of UR M53 §3, in this order everywhere.
FACTORS = ("alpha_B", "alpha_T", "beta_B", "beta_T", "beta_Q")
#: Mesh-quality limits of the guidance (§2.3): principal-stress ratio and averaging deviation.
PRINCIPAL_RATIO_LIMIT = 0.03
AVERAGING_LIMIT = 0.05
#: Largest fillet nodes tried as the hot spot.
HOT_SPOT_CANDIDATES = 20
#: Default element size in the fillets as a fraction of the fillet radius.
FILLET_SIZE_FACTOR = 0.5
#: Default global element size as a fraction of the thinnest web of the bay.
WEB_SIZE_FRACTION = 1.0 / 3.0


@dataclass(frozen=True)
class FilletFactor:
    """One FE factor: its value, where it peaks (fillet set, node) and the mesh-quality measures
    at that node (:data:`PRINCIPAL_RATIO_LIMIT`, :data:`AVERAGING_LIMIT`)."""

    value: float
    fillet: str
    node: int
    principal_ratio: float
    averaging_deviation: float


@dataclass(frozen=True)
class ThrowSCF:
    """FE and empirical stress concentration factors of one throw.

    ``throw`` is the engine's 1-based throw number; ``fe`` maps :data:`FACTORS` to
    :class:`FilletFactor`; ``empirical`` holds UR M53 §3's factors of the throw's dimensions
    ``dimensions``; ``covered`` tells whether UR M53 covers the throw (alone between two
    main bearings); ``notes`` lists validity-range and scope remarks; ``mesh`` the bay mesh's
    figures (nodes, cells, sizes [m], wall time [s]).
    """

    throw: int
    dimensions: CrankThrow
    fe: dict
    empirical: StressConcentration
    covered: bool
    notes: tuple[str, ...]
    mesh: dict = field(default_factory=dict)

    def factor(self, name: str) -> float:
        return self.fe[name].value


def _measures(stress: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """von Mises and ``τ_equiv = (σ_1 - σ_3)/2`` of FE-order stresses ``(..., 6)``."""
    s = from_fe_order(stress)
    p = principal_stresses(s)
    return von_mises(s), 0.5 * (p[..., 0] - p[..., 2])


def _hot_spot(cases, fillet: str, case: int, measure: str, youngs_modulus, poisson_ratio):
    """(peak value, node, principal ratio, averaging deviation) of `measure` on a fillet.

    The hot spot is the fillet node of the largest nodal-averaged `measure` whose unaveraged
    element values lie within :data:`SPURIOUS_DEVIATION` of it; nodes beyond it are skipped
    (a peak there comes from a degenerate element, not from the stress field: measured on the
    three-cylinder bay at 1.131 r, a node whose elements deviated by 1115 % gave ``alpha_T``
    2.155 where the mesh of a fillet size 3e-5 larger gave 1.817 at a clean node).  If every
    one of the :data:`HOT_SPOT_CANDIDATES` largest nodes is beyond it, the largest is kept
    (its deviation is reported)."""
    from cranktrain.flex.stress import element_stresses_at_node

    s = cases.stress[fillet][:, :, case]
    k = 0 if measure == "von_mises" else 1
    values = _measures(s)[k]
    mesh = cases.mesh
    first = None
    for i in np.argsort(values)[::-1][:HOT_SPOT_CANDIDATES]:
        node = int(cases.fillets[fillet][i])
        elements = element_stresses_at_node(
            mesh.nodes, mesh.cells, cases.displacement[:, case], youngs_modulus, poisson_ratio, node
        )
        peak = float(values[i])
        deviation = float(np.abs(_measures(elements)[k] - peak).max() / peak)
        p = np.abs(principal_stresses(from_fe_order(s[i])))
        spot = (peak, node, float(p.min() / p.max()), deviation)
        if deviation <= SPURIOUS_DEVIATION:
            return spot
        first = first or spot
    return first


def bay_factors(cases, geometry, dimensions: dict, youngs_modulus: float, poisson_ratio: float):
    """FE factors of every throw of one bay.

    Parameters
    ----------
    cases : cranktrain.flex.scf_load_cases.BayLoadCases
        The solved unit load cases.
    geometry : CrankshaftGeometry
        The bay's geometry (:func:`cranktrain.geometry.crank_bay.bay_geometry`).
    dimensions : dict int -> CrankThrow
        UR M53 dimensions of each throw, by its 0-based index in the bay (nominal stresses).

    Returns
    -------
    dict int -> dict str -> FilletFactor
        By throw index in the bay, then by :data:`FACTORS`.
    """
    ends = cases.ends[:, 2]
    span = ends[1] - ends[0]
    webs = geometry.webs
    journal_web = {1: webs[0], 2: webs[-1]}  # web next to each journal fillet
    out = {}
    for t in geometry.throws:
        dims = dimensions[t.index]
        W_eqw, area = web_section_modulus(dims), web_area(dims)
        tau_pin = 1.0 / polar_section_modulus(dims.crankpin_diameter, dims.crankpin_bore)
        tau_journal = 1.0 / polar_section_modulus(dims.journal_diameter, dims.journal_bore)
        bending = cases.case_index("bending", t.index)
        shear = cases.case_index("shear", t.index)
        torsion = cases.case_index("torsion")
        pins = [f"pin_{t.index + 1}_front", f"pin_{t.index + 1}_rear"]
        journals = [j for j, w in journal_web.items() if t.index in w.throws]

        def best(fillets, case, measure, nominal):
            spots = [
                (*_hot_spot(cases, f, case, measure, youngs_modulus, poisson_ratio), f)
                for f in fillets
            ]
            peak, node, ratio, deviation, where = max(spots)
            return FilletFactor(peak / nominal, where, node, ratio, deviation)

        factors = {
            "alpha_B": best(pins, bending, "von_mises", 1.0 / W_eqw),
            "alpha_T": best(pins, torsion, "tau_equiv", tau_pin),
            "beta_B": best([f"journal_{j}" for j in journals], bending, "von_mises", 1.0 / W_eqw),
            "beta_T": best([f"journal_{j}" for j in journals], torsion, "tau_equiv", tau_journal),
        }
        z_force = cases.shear_point[t.index]
        beta_q = []
        for j in journals:
            name = f"journal_{j}"
            lever = z_force - ends[0] if j == 2 else ends[1] - z_force
            reaction = lever / span  # of journal j for the unit crankpin force
            web = journal_web[j]
            L1 = abs(0.5 * (web.z_start + web.z_end) - ends[j - 1])
            sigma_n3p = reaction * L1 / W_eqw
            sigma_q3p = reaction / area
            beta_b = best([name], bending, "von_mises", 1.0 / W_eqw).value
            peak, node, ratio, deviation = _hot_spot(
                cases, name, shear, "von_mises", youngs_modulus, poisson_ratio
            )
            value = (peak - beta_b * sigma_n3p) / sigma_q3p
            beta_q.append(FilletFactor(value, name, node, ratio, deviation))
        factors["beta_Q"] = max(beta_q, key=lambda f: f.value)
        out[t.index] = factors
    return out


def empirical_factors(dimensions: CrankThrow) -> tuple[StressConcentration, list[str]]:
    """UR M53 §3 factors of `dimensions` and the notes on its validity ranges."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", M53ValidityWarning)
        scf = stress_concentration_factors(dimensions)
    return scf, list(dict.fromkeys([*(str(c.message) for c in caught), *scf.notes]))


def _fillet_edge_length(mesh, fillets) -> float:
    """Median corner-to-corner edge length [m] of the cells with all four corners in a fillet
    set: the element size achieved at the fillet surfaces."""
    nodes = np.unique(np.concatenate(list(fillets.values())))
    inside = np.zeros(mesh.n_nodes, dtype=bool)
    inside[nodes] = True
    corners = mesh.cells[:, :4]
    near = corners[inside[corners].sum(axis=1) >= 3]
    pairs = np.array([(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)])
    a, b = near[:, pairs[:, 0]].ravel(), near[:, pairs[:, 1]].ravel()
    both = inside[a] & inside[b]
    return float(np.median(np.linalg.norm(mesh.nodes[a[both]] - mesh.nodes[b[both]], axis=1)))


def scf_engine(
    engine,
    *,
    throw: int | None = None,
    size: float | None = None,
    fillet_size_factor: float | None = None,
    recovery: str = "nodal",
    progress=None,
) -> list[ThrowSCF]:
    """FE and empirical SCFs of the throws of `engine` (every throw, or throw number `throw`).

    Parameters
    ----------
    engine : Engine
        With a ``[crankshaft]`` section and ``materials.crankshaft`` (E, ν).
    throw : int, optional
        1-based throw number; default all throws.  Bays that are the same solid up to a
        rotation (:func:`cranktrain.geometry.crank_bay.bay_key`) are solved once.
    size : float, optional
        Global element size of the bay mesh [m]; default :data:`WEB_SIZE_FRACTION` of the
        thinnest web.
    fillet_size_factor : float, optional
        Element size in the fillets as a fraction of the fillet radius; default
        :data:`FILLET_SIZE_FACTOR` (the guidance recommends at most 1/4, §2.1).
    recovery : {"nodal", "membrane"}
        Recovery of the fillet surface stress (:func:`cranktrain.flex.scf_load_cases.solve_load_cases`).
    progress : callable, optional
        ``progress(message)`` before each bay is meshed.

    Raises
    ------
    EngineSpecError
        No ``[crankshaft]`` section, a throw number not in a bay, or a bad size.
    """
    from cranktrain.flex.scf_load_cases import solve_load_cases
    from cranktrain.geometry.crank_bay import bay_geometry, bay_key, crank_bays
    from cranktrain.geometry.crankshaft import mesh_crankshaft

    geometry = engine.crankshaft
    if geometry is None:
        raise EngineSpecError(
            "the engine file has no [crankshaft] section (the FE model needs the throw dimensions)"
        )
    material = engine.materials.get("crankshaft")
    if material is None:
        raise EngineSpecError("materials.crankshaft is required (Young's modulus, Poisson ratio)")
    bays = crank_bays(geometry)
    if throw is not None:
        numbers = [n for b in bays for n in b.throw_numbers]
        if throw not in numbers:
            raise EngineSpecError(
                f"--throw: throw {throw} does not lie between two main journals "
                f"(throws in bays: {', '.join(map(str, numbers)) or 'none'})"
            )
        bays = [b for b in bays if throw in b.throw_numbers]
    if not bays:
        raise EngineSpecError("no throw of the crankshaft lies between two main journals")
    if size is not None and not size > 0:
        raise EngineSpecError(f"--size: must be positive, got {size}")
    if fillet_size_factor is not None and not 0 < fillet_size_factor <= 4:
        raise EngineSpecError(
            f"--fillet-size-factor: expected a fraction of the fillet radius in (0, 4], got "
            f"{fillet_size_factor}"
        )
    factor = FILLET_SIZE_FACTOR if fillet_size_factor is None else fillet_size_factor
    E, nu = material.youngs_modulus, material.poisson_ratio
    solved: dict[tuple, tuple] = {}
    out = []
    for bay in bays:
        journals = [geometry.journals[j] for j in bay.journals]
        local = bay_geometry(geometry, bay)
        h = size if size is not None else WEB_SIZE_FRACTION * min(w.thickness for w in local.webs)
        key = bay_key(geometry, bay)
        if key not in solved:
            if progress:
                progress(f"bay of throw(s) {', '.join(map(str, bay.throw_numbers))}")
            t0 = time.perf_counter()
            mesh = mesh_crankshaft(local, size=h, fillet_size_factor=factor)
            cases = solve_load_cases(mesh, local, E, nu, recovery)
            dims = {
                k: _dimensions(geometry, bay.throws[k], journals) for k in range(len(bay.throws))
            }
            values = bay_factors(cases, local, dims, E, nu)
            radius = min(x for x in (local.fillet_radius_pin, local.fillet_radius_journal) if x)
            info = {
                "nodes": mesh.n_nodes,
                "cells": mesh.n_cells,
                "size": h,
                "fillet_size": factor * radius,
                "fillet_edge": _fillet_edge_length(mesh, cases.fillets),
                "fillet_radius": radius,
                "time": time.perf_counter() - t0,
            }
            solved[key] = (values, info)
        values, info = solved[key]
        for k, t in enumerate(bay.throws):
            if throw is not None and t + 1 != throw:
                continue
            dims = _dimensions(geometry, t, journals)
            empirical, notes = empirical_factors(dims)
            covered = len(bay.throws) == 1
            if not covered:
                others = [n for n in bay.throw_numbers if n != t + 1]
                notes.insert(
                    0,
                    f"throw {t + 1} shares its bay with throw {', '.join(map(str, others))}: "
                    "outside UR M53 (one throw between two main bearings); empirical factors "
                    "of a single throw of its dimensions",
                )
            out.append(
                ThrowSCF(t + 1, dims, values[k], empirical, covered, tuple(notes), dict(info))
            )
    return sorted(out, key=lambda r: r.throw)


def _dimensions(geometry, throw_index: int, journals) -> CrankThrow:
    from cranktrain.durability.m53_engine import throw_dimensions

    return throw_dimensions(geometry, geometry.throws[throw_index], journals)
