"""Discretisation error of the fillet stress at a mesh resolution, by fillet refinement.

The fatigue safety factor of ``cranktrain run`` comes from the peak stresses at the crankpin and
journal fillets of the crankshaft mesh; how far they are from the mesh-independent stresses
decides whether its PASS or FAIL can be signed (:mod:`cranktrain.durability.verdict`).  The
error is measured, not assumed: each crank bay of the crankshaft is meshed with the run's
global element size and its fillets at three sizes, the run's own and ``√2`` and ``2`` times
coarser (finer instead where coarser elements would exceed twice the fillet radius: the
draft's), and loaded with the unit load cases of the classification societies' FE guidance
(:mod:`cranktrain.durability.scf`: pure bending and torsion, the stresses the fatigue
assessment sees); Roache's grid convergence index of each fillet stress concentration factor
over the three meshes (:func:`cranktrain.flex.convergence.grid_convergence_index`, formal
order 2 for tet10 stresses, factor of safety 3 outside the asymptotic range) is the error of
the finest mesh's factor; a coarser mesh's (the draft's) error is its distance from the
finest value plus that band.  Relative to the factor at the run's resolution it is the error
of that fillet's stress.  The pin fillets' error is the larger of
``alpha_B`` and ``alpha_T``'s, the journal fillets' of ``beta_B`` and ``beta_T``'s (``beta_Q``
is a difference of two stresses, UR M53's method 1, and converges more slowly than either:
left out), over all bays.

The run's fillet stress is a combination of bending, torsion and shear at the same fillets,
meshed by the same mesher with the same sizes as the bays, so its relative error is taken as
that of its fillet kind; a safety factor inversely proportional to the stress amplitude then
carries the same relative error.  ``tests/validation/test_fillet_stress_convergence.py``
shows the index bracketing published factors of a stepped shaft at these fillet sizes.

Limits (measured, docs/fatigue.md "Why the fillet stress does not converge"): the bending
factors of the crank bays step up by 10-13 % between fillet elements of 1 r and 0.7 r and
level off below, so the draft's and the standard's levels lie before the asymptotic range;
and gmsh does not make the requested fillet sizes (2 r and 1.41 r give median fillet edges of
1.51 r and 1.43 r), recorded as ``fillet_edge_factor``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import xarray as xr

from cranktrain.errors import EngineSpecError

#: Refinement ratio of the fillet element size between the levels (``√2``).
RATIO = math.sqrt(2.0)
#: Number of levels.
LEVELS = 3
#: Coarsest fillet element size of the levels, as a fraction of the fillet radius (gmsh fails
#: on the crank bays' fillets meshed much coarser).
MAX_FACTOR = 2.0
#: Factors whose convergence measures each fillet kind's error.
KIND_FACTORS = {"pin": ("alpha_B", "alpha_T"), "journal": ("beta_B", "beta_T")}


def fillet_levels(fillet_size_factor: float) -> list[float]:
    """Fillet element sizes (fractions of the fillet radius) of the levels, coarse to fine:
    `fillet_size_factor` the finest, or the coarsest where twice it exceeds
    :data:`MAX_FACTOR`."""
    f = float(fillet_size_factor)
    steps = range(LEVELS - 1, -1, -1) if 2 * f <= MAX_FACTOR else range(0, -LEVELS, -1)
    return [f * 2.0 ** (k / 2) for k in steps]


def fillet_convergence(
    engine,
    *,
    size: float,
    factors,
    at: float | None = None,
    recovery: str = "nodal",
    quiet: bool = True,
):
    """Fillet stress concentration factors of every crank bay with fillets meshed at each of
    `factors` (fractions of the fillet radius, coarse to fine; the pipeline's are
    :func:`fillet_levels`), global element size `size` [m], and their error at the level
    `at` (one of `factors`, default the finest), as an :class:`xarray.Dataset`.  `recovery`:
    how the fillet stresses are recovered (``"nodal"``, the run's, or ``"membrane"``,
    :mod:`cranktrain.flex.surface_stress`), stated in the attribute ``recovery``.

    Variables: ``scf`` (level, throw, factor); ``error`` (absolute, at `at`),
    ``relative_error``, ``gci`` (the finest level's band), ``order`` (observed),
    ``extrapolated`` and ``state`` over (throw, factor); ``nodes``, ``fillet_size_factor``
    (requested) and ``fillet_edge_factor`` (achieved) over level.  Attributes ``relative_error_pin`` and
    ``relative_error_journal``: the error of each fillet kind at `at` (module docstring).
    """
    from cranktrain.durability.scf import scf_engine
    from cranktrain.flex.convergence import grid_convergence_index
    from cranktrain.progress import progress

    levels = [float(f) for f in factors]
    if len(levels) < 2 or any(b >= a for a, b in itertools.pairwise(levels)):
        raise EngineSpecError(
            f"--fillet-size-factors: expected at least two decreasing factors, got {levels}"
        )
    level = len(levels) - 1 if at is None else _level(levels, at)
    names = [n for kind in KIND_FACTORS.values() for n in kind]
    results = []
    for f in progress(levels, desc="fillet refinement", total=len(levels), quiet=quiet):
        results.append(scf_engine(engine, size=size, fillet_size_factor=f, recovery=recovery))
    throws = [r.throw for r in results[0]]
    scf = np.array([[[bay.factor(n) for n in names] for bay in bays] for bays in results])
    sizes = list(levels)
    shape = (len(throws), len(names))
    out = {k: np.full(shape, np.nan) for k in ("error", "gci", "order", "extrapolated")}
    state = np.empty(shape, dtype=object)
    for i in range(len(throws)):
        for j in range(len(names)):
            g = grid_convergence_index(sizes, scf[:, i, j])
            out["gci"][i, j], out["order"][i, j] = g.error, g.order
            out["extrapolated"][i, j], state[i, j] = g.extrapolated, g.state
            out["error"][i, j] = abs(scf[level, i, j] - g.value) + g.error
    out["relative_error"] = out["error"] / np.abs(scf[level])
    rel = out["relative_error"]
    attrs = {
        f"relative_error_{kind}": float(np.max(rel[:, [names.index(n) for n in kind_names]]))
        for kind, kind_names in KIND_FACTORS.items()
    }
    attrs.update(
        title="fillet stress concentration factors over fillet refinement",
        global_size=size,
        refinement_ratio=RATIO,
        formal_order=2.0,
        assessed_fillet_size_factor=levels[level],
        recovery=recovery,
    )
    dims = ("throw", "factor")
    return xr.Dataset(
        {
            "scf": (
                ("level", *dims),
                scf,
                {"units": "1", "long_name": "FE stress concentration factor"},
            ),
            "error": (
                dims,
                out["error"],
                {"units": "1", "long_name": "error band of the factor at the assessed level"},
            ),
            "relative_error": (
                dims,
                rel,
                {"units": "1", "long_name": "relative error of the factor at the assessed level"},
            ),
            "gci": (
                dims,
                out["gci"],
                {"units": "1", "long_name": "grid convergence index of the finest level"},
            ),
            "order": (dims, out["order"], {"units": "1", "long_name": "observed order"}),
            "extrapolated": (
                dims,
                out["extrapolated"],
                {"units": "1", "long_name": "Richardson-extrapolated factor"},
            ),
            "state": (dims, state.astype(str), {"long_name": "convergence of the three levels"}),
            "nodes": (
                "level",
                [r[0].mesh.get("nodes", 0) for r in results],
                {"units": "1", "long_name": "nodes of the first bay's mesh"},
            ),
            "fillet_edge_factor": (
                "level",
                [r[0].mesh["fillet_edge"] / r[0].mesh["fillet_radius"] for r in results],
                {
                    "units": "1",
                    "long_name": "achieved fillet element size / fillet radius (first bay)",
                    "comment": "median fillet edge length; gmsh does not honour the requested "
                    "size exactly (measured on the three-cylinder bays: 2 r gives 1.51 r, "
                    "1.13 r gives 0.98 r), while the index assumes the requested ratios",
                },
            ),
        },
        coords={
            "level": (
                "level",
                np.arange(len(levels)),
                {"units": "1", "long_name": "refinement level, coarsest first"},
            ),
            "fillet_size_factor": (
                "level",
                levels,
                {"units": "1", "long_name": "fillet element size / fillet radius"},
            ),
            "throw": ("throw", throws, {"units": "1", "long_name": "throw number"}),
            "factor": names,
        },
        attrs=attrs,
    )


def _level(levels: list[float], at: float) -> int:
    for k, f in enumerate(levels):
        if math.isclose(f, at, rel_tol=1e-9):
            return k
    raise ValueError(f"fillet size factor {at} is not one of the levels {levels}")


def fillet_kind(node: int, node_sets) -> str | None:
    """``"pin"`` or ``"journal"``: the fillet node set (``fillet_pin_*``, ``fillet_journal_*``)
    holding mesh node `node`; None if none does."""
    for name, nodes in node_sets.items():
        for kind in KIND_FACTORS:
            if name.startswith(f"fillet_{kind}") and node in nodes:
                return kind
    return None


def safety_factor_levels(conv: xr.Dataset, kind: str, safety_factor: float) -> dict:
    """The safety factor `safety_factor`, computed at the assessed level of the fillet study
    `conv` (:func:`fillet_convergence`), carried to every level and to the Richardson limit
    of its fillet kind's governing factor (the bay and factor of the largest relative
    error, the one that sets the error estimate).

    The safety factor is inversely proportional to the stress amplitude (the assessment
    scales amplitude and mean stress together, module docstring), so at level ``i`` it is
    ``S · K_assessed / K_i`` and its observed order is the factor's.  Returns the attributes
    ``safety_factor_by_level`` (coarse to fine), ``safety_factor_order`` (NaN when the levels
    oscillate), ``safety_factor_extrapolated`` (at the observed order, clipped to [0.5, 2], or
    the formal order 2 when there is none), ``safety_factor_governing``
    (``"throw 1 alpha_T"``) and ``safety_factor_convergence`` (the factor's state:
    monotone, outside the asymptotic range, oscillating).
    """
    names = [str(n) for n in conv["factor"].values]
    rel = conv["relative_error"].values  # (throw, factor)
    cols = [names.index(n) for n in KIND_FACTORS[kind]]
    i, j = np.unravel_index(np.nanargmax(rel[:, cols]), (rel.shape[0], len(cols)))
    j = cols[j]
    scf = conv["scf"].values[:, i, j]
    level = list(conv["fillet_size_factor"].values).index(conv.attrs["assessed_fillet_size_factor"])
    extrapolated = float(conv["extrapolated"].values[i, j])
    return {
        "safety_factor_by_level": [float(safety_factor * scf[level] / k) for k in scf],
        "safety_factor_order": float(conv["order"].values[i, j]),
        "safety_factor_extrapolated": float(safety_factor * scf[level] / extrapolated)
        if np.isfinite(extrapolated) and extrapolated > 0
        else math.nan,
        "safety_factor_governing": f"throw {int(conv['throw'].values[i])} {names[j]}",
        "safety_factor_convergence": str(conv["state"].values[i, j]),
    }
