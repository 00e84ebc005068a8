"""Local high-cycle fatigue assessment of many nodes: damage and safety factors.

Input: stress tensor histories over one periodic engine cycle, ``(nodes, theta, 6)`` in Voigt
order ``(xx, yy, zz, xy, xz, yz)`` [Pa].  Per node:

1. a scalar stress history per plane (critical-plane normal stress) or per node (signed von
   Mises, absolute-maximum principal stress);
2. a periodic rainflow count of each history (:mod:`~cranktrain.durability.rainflow`);
3. equivalent amplitudes at R = -1 by a mean-stress correction
   (:mod:`~cranktrain.durability.mean_stress`);
4. Miner damage per engine cycle with the S-N curve at the chosen survival probability, and a
   safety factor by proportional load scaling:

   ``rule="endurance"``
       the factor ``s`` by which the whole stress history must be scaled until its most
       damaging cycle reaches the fatigue strength ``S(N_design)`` at the design cycle number
       (for ``k_2 = inf`` and ``N_design ≥ ND`` that is the endurance limit);
   ``rule="miner"``
       the factor ``s`` at which the Miner damage of ``N_design`` repetitions of the cycle
       reaches 1 (bisection, vectorised over nodes).

   The safety factor of the critical-plane method is the minimum over the planes.

Results are an ``xarray.Dataset`` over ``node`` with the safety factor, the damage per engine
cycle, the amplitude and mean of the governing cycle and the critical-plane normal; the
minimum safety factor and its node are stored as attributes.
"""

from __future__ import annotations

import mmap
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from cranktrain.durability.critical_plane import (
    abs_max_principal,
    as_stress_array,
    hemisphere_normals,
    normal_stress_weights,
    plane_extremes,
    shear_planes,
    shear_stress_weights,
    signed_von_mises,
)
from cranktrain.durability.mean_stress import FKMHaigh, Gerber, Goodman, MeanStressCorrection
from cranktrain.durability.rainflow import Cycles, cycle_sum, periodic_rainflow
from cranktrain.durability.sn_curve import SNCurve
from cranktrain.errors import FatigueDataError

METHODS = ("critical-plane", "critical-plane-shear", "signed-von-mises", "abs-max-principal")
RULES = ("endurance", "miner")


@dataclass(frozen=True)
class FatigueCriterion:
    """What a node must withstand.

    Parameters
    ----------
    sn_curve : SNCurve
        Material or component S-N curve for the equivalent stress (any survival probability).
    correction : mean-stress correction
        One of :mod:`cranktrain.durability.mean_stress` (default: FKM Haigh with M = 0.3).
    survival : float
        Survival probability of the assessment (0.9 in the opposed-piston study).
    design_cycles : float
        Number of engine cycles (blocks) the part must survive (10⁷).
    rule : {"endurance", "miner"}
        How the safety factor is defined (see module docstring).
    """

    sn_curve: SNCurve
    correction: MeanStressCorrection = field(default_factory=lambda: FKMHaigh(M=0.3))
    survival: float = 0.9
    design_cycles: float = 1e7
    rule: str = "endurance"

    def __post_init__(self):
        if self.rule not in RULES:
            raise FatigueDataError(f"rule must be one of {RULES}, got {self.rule!r}")
        if not self.design_cycles > 0:
            raise FatigueDataError("design_cycles must be positive")
        if not 0 < self.survival < 1:
            raise FatigueDataError("survival must lie in (0, 1)")

    @property
    def curve(self) -> SNCurve:
        """The S-N curve at the assessment's survival probability."""
        return self.sn_curve.at_survival(self.survival)

    @property
    def strength(self) -> float:
        """Fatigue strength at ``design_cycles`` and ``survival`` (R = -1) [Pa]."""
        return self.curve.fatigue_strength(self.design_cycles)


def _per_signal(factor, shape) -> np.ndarray | float:
    """A strength factor per signal (broadcast to `shape`, with a trailing cycle axis), or 1."""
    if factor is None:
        return 1.0
    return np.broadcast_to(np.asarray(factor, dtype=float), shape)[..., None]


def cycle_load_factors(
    cycles: Cycles, criterion: FatigueCriterion, factor: np.ndarray | None = None
) -> np.ndarray:
    """Proportional load factor of every counted cycle; ``inf`` in padding slots.

    `factor` (one per signal, e.g. a node's notch support) multiplies the strength.
    """
    strength = criterion.strength * _per_signal(factor, cycles.amplitude.shape[:-1])
    s = criterion.correction.load_factor(cycles.amplitude, cycles.mean, strength)
    return np.where(cycles.count > 0, s, np.inf)


def miner_load_factor(
    cycles: Cycles,
    criterion: FatigueCriterion,
    rtol: float = 1e-10,
    factor: np.ndarray | None = None,
) -> np.ndarray:
    """Load factor at which ``design_cycles`` blocks give Miner damage 1 (vectorised bisection).

    The damage grows monotonically with the scaling factor for all corrections offered, so a
    bisection in ``log s`` between bounds that bracket every node converges unconditionally.
    `factor` (one per signal) scales the S-N curve's strengths, as :meth:`SNCurve.scaled`.
    """
    curve, corr = criterion.curve, criterion.correction
    a, m, n = cycles.amplitude, cycles.mean, cycles.count * criterion.design_cycles
    f = _per_signal(factor, a.shape[:-1])

    def damage(s):
        sar = corr.equivalent_amplitude(a * s[..., None], m * s[..., None])
        return cycle_sum(n * curve.damage_per_cycle(sar / f))

    # Bracket: at the endurance factor the worst cycle sits at S(N_design): for N ≥ ND damage
    # is at least 1 just above it unless k_2 is finite.  Search a wide bracket around it.
    s_end = np.min(cycle_load_factors(cycles, criterion, factor), axis=-1)
    finite = np.isfinite(s_end)
    ref = np.where(finite, s_end, 1.0)
    lo = np.log(ref) - np.log(1e3)
    hi = np.log(ref) + np.log(1e3)
    iterations = int(np.ceil(np.log2((hi - lo).max() / rtol))) if lo.size else 0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        failed = damage(np.exp(mid)) >= 1.0
        hi = np.where(failed, mid, hi)
        lo = np.where(failed, lo, mid)
    return np.where(finite, np.exp(hi), np.inf)


def max_min_governs(correction, strength: float) -> bool:
    """Whether the max-to-min cycle of a block always has the lowest proportional load factor.

    True for SWT, FKM and no correction, for Goodman while the fatigue strength ``S < R_m``,
    and for Gerber while ``S ≤ R_m/2``: at the big cycle's load factor its scaled maximum then
    stays below ``R_m``, where the equivalent amplitude grows with the cycle maximum and falls
    with its minimum, so no cycle inside it reaches the Haigh line first.
    """
    if isinstance(correction, Goodman):
        return strength < correction.tensile_strength
    if isinstance(correction, Gerber):
        return 2.0 * strength <= correction.tensile_strength
    return True


def assess_histories(
    history: np.ndarray, criterion: FatigueCriterion, factor: np.ndarray | None = None
) -> dict[str, np.ndarray]:
    """Assess scalar periodic stress histories ``(..., theta)`` [Pa].

    `factor` ``(...)``, optional: a strength factor per history (the criterion's S-N curve
    scaled by it, :meth:`SNCurve.scaled`), e.g. the notch support of each node.

    Returns
    -------
    dict of ndarray, each of shape ``(...)``
        ``safety_factor``, ``damage`` (Miner damage of one engine cycle at the assessment's
        survival probability), ``amplitude`` and ``mean`` of the governing cycle (the cycle with
        the lowest load factor) [Pa].
    """
    cycles = periodic_rainflow(history)
    factors = cycle_load_factors(cycles, criterion, factor)
    worst = np.argmin(factors, axis=-1)[..., None]
    sar = criterion.correction.equivalent_amplitude(cycles.amplitude, cycles.mean)
    f = _per_signal(factor, cycles.amplitude.shape[:-1])
    damage = cycle_sum(cycles.count * criterion.curve.damage_per_cycle(sar / f))
    if criterion.rule == "endurance":
        safety = np.take_along_axis(factors, worst, axis=-1)[..., 0]
    else:
        safety = miner_load_factor(cycles, criterion, factor=factor)
    return {
        "safety_factor": safety,
        "damage": damage,
        "amplitude": np.take_along_axis(cycles.amplitude, worst, axis=-1)[..., 0],
        "mean": np.take_along_axis(cycles.mean, worst, axis=-1)[..., 0],
    }


#: What :func:`assess_nodes` accepts as stress input (see its docstring).
StressInput = np.ndarray | Iterable[np.ndarray] | Callable[[], Iterable[np.ndarray]]


def _memmap_reader(arr: np.ndarray) -> Callable[[int, int], np.ndarray] | None:
    """Reader of node rows ``[i0, i1)`` of a whole read-only C-order memory map by plain file
    reads, or None when `arr` is not one.

    Slicing a memory map pulls its pages into this process's resident set (they stay mapped
    after use), so a 10 GB map would end up resident; file reads go through the page cache,
    which the kernel reclaims, and the process keeps only the current chunk.
    """
    if not (
        isinstance(arr, np.memmap)
        and isinstance(arr.base, mmap.mmap)
        and getattr(arr, "mode", None) in ("r", "r+")
        and arr.flags.c_contiguous
        and arr.filename
        and arr.ndim == 3
    ):
        return None
    row_bytes = arr.strides[0]
    per_row = row_bytes // arr.itemsize
    filename, offset, dtype, tail = arr.filename, int(arr.offset), arr.dtype, arr.shape[1:]

    def read(i0: int, i1: int) -> np.ndarray:
        with open(filename, "rb") as f:
            f.seek(offset + i0 * row_bytes)
            out = np.fromfile(f, dtype=dtype, count=(i1 - i0) * per_row)
        return out.reshape((i1 - i0, *tail))

    return read


def _node_blocks(
    stress: StressInput, rows_per_block: Callable[[int], int]
) -> tuple[Iterator[np.ndarray], int | None]:
    """Blocks of whole nodes ``(n, theta, 6)`` from the accepted inputs, and their number if
    known in advance.  ``rows_per_block(theta)`` is the largest block size."""
    if callable(stress) and not hasattr(stress, "shape"):
        stress = stress()
    if hasattr(stress, "shape") or isinstance(stress, (list, tuple)):
        arr = stress if isinstance(stress, np.ndarray) else np.asarray(stress)
        if arr.ndim != 3:
            raise FatigueDataError(f"stress must have shape (nodes, theta, 6), got {arr.shape}")
        n_total = arr.shape[0]
        rows = rows_per_block(arr.shape[1])
        read = _memmap_reader(arr)

        def from_array() -> Iterator[np.ndarray]:
            for i0 in range(0, n_total, rows):
                i1 = min(i0 + rows, n_total)
                yield read(i0, i1) if read is not None else arr[i0:i1]

        return from_array(), -(-n_total // rows)

    def from_chunks() -> Iterator[np.ndarray]:
        for part in stress:
            a = np.asarray(part)
            if a.ndim != 3:
                raise FatigueDataError(
                    f"each stress chunk must have shape (nodes, theta, 6), got {a.shape}"
                )
            rows = rows_per_block(a.shape[1])
            for i0 in range(0, a.shape[0], rows):
                yield a[i0 : i0 + rows]

    return from_chunks(), None


def assess_nodes(
    stress: StressInput,
    criterion: FatigueCriterion,
    *,
    method: str = "critical-plane",
    normals: np.ndarray | None = None,
    shear_directions: int = 6,
    nodes: np.ndarray | None = None,
    strength_factor: np.ndarray | None = None,
    max_chunk_bytes: int = 256 * 2**20,
    quiet: bool = True,
) -> xr.Dataset:
    """Fatigue safety factors of many nodes from stress tensor histories over one engine cycle.

    One call handles any number of nodes with bounded memory: nodes are processed in chunks
    (``max_chunk_bytes``), and the input need not be in memory.  Every node's result depends on
    that node alone and is bit-identical whatever the chunking.

    Parameters
    ----------
    stress : ndarray (nodes, theta, 6), memory map, iterable of such arrays, or callable
        Stress tensors [Pa] over one periodic cycle in Voigt order (xx, yy, zz, xy, xz, yz),
        float32 or float64.  Accepted forms:

        * an array, including a ``numpy.memmap`` or ``numpy.load(..., mmap_mode="r")`` array
          (a whole read-only C-order map is read chunk by chunk with file reads, so it never
          becomes resident; other arrays are sliced);
        * an iterable of node chunks ``(n_i, theta, 6)`` (e.g. a generator reading a file or
          recovering stresses part by part; a list or tuple is taken as one array-like), the
          results are assembled in order;
        * a callable with no arguments returning such an iterable (e.g. a generator function).
    criterion : FatigueCriterion
    method : {"critical-plane", "critical-plane-shear", "signed-von-mises", "abs-max-principal"}
        Equivalent stress.  ``critical-plane`` uses the normal stress on each plane of
        ``normals``, ``critical-plane-shear`` the shear stress resolved on ``shear_directions``
        directions in each plane (give the criterion a shear S-N curve and correction, e.g.
        ``estimate_sn_curve(R_m, loading="shear")`` and ``FKMHaigh(M_τ)``; the mean shear is
        taken as positive); both keep the plane with the lowest safety factor.
    normals : ndarray (P, 3), optional
        Plane normals for the critical plane (default: :func:`hemisphere_normals` at 15°).
    shear_directions : int
        Directions per plane (over 180°) for ``critical-plane-shear``.
    nodes : ndarray of int (nodes,), optional
        Mesh node numbers of the rows of ``stress`` (the ``node`` coordinate; default 0..n-1).
    strength_factor : ndarray (nodes,), optional
        A strength factor of each node (≥ 0, e.g. its FKM notch support): the criterion's S-N
        curve at that node is scaled by it (:meth:`SNCurve.scaled`).
    max_chunk_bytes : int
        Nodes are processed in chunks whose plane histories (float64) stay below this size;
        the peak memory is a few times this plus the per-node results.
    quiet : bool
        No progress bar (default); otherwise one on stderr (when it is a terminal), per chunk.

    Returns
    -------
    xarray.Dataset
        Over ``node``: ``safety_factor`` [-], ``damage`` [-] per engine cycle,
        ``stress_amplitude`` and ``mean_stress`` [Pa] of the governing cycle, and for the critical plane ``normal``
        ``(node, axis)``.  Attributes ``min_safety_factor`` and ``min_node``.  ``damage`` is
        the damage per engine cycle on the governing (critical) plane.
    """
    from cranktrain.progress import progress

    if method not in METHODS:
        raise FatigueDataError(f"method must be one of {METHODS}, got {method!r}")
    planar = method.startswith("critical-plane")
    shear = method == "critical-plane-shear"
    if planar:
        planes = hemisphere_normals() if normals is None else np.asarray(normals, dtype=float)
        if shear:
            planes, directions = shear_planes(planes, shear_directions)
            W = shear_stress_weights(planes, directions)  # (6, P·Q)
        else:
            W = normal_stress_weights(planes)  # (6, P)
        P = planes.shape[0]
    else:
        P = 1

    def rows_per_block(n_theta: int) -> int:
        # temporaries: the plane histories, turning points and the stack, a few copies each
        return max(1, int(max_chunk_bytes // (8 * n_theta * P * 6)))

    blocks, n_blocks = _node_blocks(stress, rows_per_block)
    parts: dict[str, list[np.ndarray]] = {
        k: [] for k in ("safety_factor", "damage", "amplitude", "mean", "plane")
    }
    strength = criterion.strength
    if strength_factor is not None:
        strength_factor = np.asarray(strength_factor, dtype=float)
        if strength_factor.ndim != 1 or not np.all(strength_factor > 0):
            raise FatigueDataError("strength_factor must be a 1-D array of positive values")
    top = 1.0 if strength_factor is None else float(strength_factor.max())
    shortcut = criterion.rule == "endurance" and max_min_governs(
        criterion.correction, strength * top
    )
    i0 = 0
    n_theta = None
    for raw in progress(blocks, desc=f"fatigue ({method})", total=n_blocks, quiet=quiet):
        block = as_stress_array(raw)
        if method != "signed-von-mises":  # (its kernel reads float32 and computes in float64)
            block = block.astype(float, copy=False)
        if n_theta is None:
            n_theta = block.shape[1]
        elif block.shape[1] != n_theta:
            raise FatigueDataError(
                f"stress chunks disagree in the number of crank angles: {block.shape[1]} "
                f"at node {i0}, {n_theta} before"
            )
        if not np.all(np.isfinite(block)):
            bad = i0 + int(np.nonzero(~np.all(np.isfinite(block), axis=(1, 2)))[0][0])
            raise FatigueDataError(f"stress history of node {bad} contains NaN or infinite values")
        rows = np.arange(block.shape[0])
        if planar and shortcut:
            hist = None  # the planes are ranked from their extremes; one history is formed
        elif planar:
            hist = np.einsum("ntc,cp->npt", block, W, optimize=True)  # (n, P, theta)
        elif method == "signed-von-mises":
            hist = signed_von_mises(block)[:, None, :]
        else:
            hist = abs_max_principal(block)[:, None, :]
        if strength_factor is None:
            f = None
        else:
            f = strength_factor[i0 : i0 + rows.size]
            if f.size != rows.size:
                raise FatigueDataError(
                    f"strength_factor has {strength_factor.size} values, the stress has more nodes"
                )
        if shortcut:
            # The governing cycle of a periodic history is its max-to-min cycle: every other
            # rainflow cycle lies inside it and never reaches the Haigh line first
            # (max_min_governs, docs/fatigue.md).  So planes are ranked from max and min alone
            # and only the critical plane is rainflow-counted (for damage).
            if planar:
                hi, lo = plane_extremes(block, W)  # (n, P)
            else:
                hi, lo = hist.max(axis=-1), hist.min(axis=-1)
            flip = None
            if shear:  # the sign of a shear stress is a convention: count its mean as positive
                flip = hi + lo < 0
                hi, lo = np.where(flip, -lo, hi), np.where(flip, -hi, lo)
            amp, mean = 0.5 * (hi - lo), 0.5 * (hi + lo)
            local = strength if f is None else strength * f[:, None]
            factors = criterion.correction.load_factor(amp, mean, local)
            k = np.argmin(factors, axis=1)
            if planar:  # the critical plane's history, (n, theta)
                governing = np.einsum("ntc,cn->nt", block, W[:, k])
                if flip is not None:
                    governing = np.where(flip[rows, k][:, None], -governing, governing)
            else:
                governing = hist[rows, k]
            crit = assess_histories(governing, criterion, f)
            values = {
                "safety_factor": factors[rows, k],
                "damage": crit["damage"],
                "amplitude": amp[rows, k],
                "mean": mean[rows, k],
            }
        else:
            if shear:
                flip = hist.max(axis=-1) + hist.min(axis=-1) < 0
                hist = np.where(flip[..., None], -hist, hist)
            res = assess_histories(hist, criterion, None if f is None else f[:, None])
            k = np.argmin(res["safety_factor"], axis=1)
            values = {
                name: res[name][rows, k]
                for name in ("safety_factor", "damage", "amplitude", "mean")
            }
        for name, v in values.items():
            parts[name].append(v)
        parts["plane"].append(k)
        i0 += block.shape[0]
    if i0 == 0:
        raise FatigueDataError("stress has no nodes")
    out = {name: np.concatenate(v) for name, v in parts.items()}
    plane_index = out.pop("plane")
    n_nodes = i0
    if strength_factor is not None and strength_factor.size != n_nodes:
        raise FatigueDataError(
            f"strength_factor has {strength_factor.size} values, the stress has {n_nodes} nodes"
        )
    if nodes is not None and np.shape(nodes) != (n_nodes,):
        raise FatigueDataError(f"nodes has shape {np.shape(nodes)}, the stress has {n_nodes} nodes")
    imin = int(np.argmin(out["safety_factor"]))
    ds = xr.Dataset(
        {
            "safety_factor": (
                "node",
                out["safety_factor"],
                {"units": "1", "long_name": "fatigue safety factor (proportional load scaling)"},
            ),
            "damage": (
                "node",
                out["damage"],
                {"units": "1", "long_name": "Miner damage per engine cycle"},
            ),
            "stress_amplitude": (
                "node",
                out["amplitude"],
                {"units": "Pa", "long_name": "stress amplitude of the governing cycle"},
            ),
            "mean_stress": (
                "node",
                out["mean"],
                {"units": "Pa", "long_name": "mean stress of the governing cycle"},
            ),
        },
        coords={"node": np.arange(n_nodes) if nodes is None else np.asarray(nodes, dtype=np.int64)},
        attrs={
            "method": method,
            "rule": criterion.rule,
            "survival_probability": criterion.survival,
            "design_cycles": criterion.design_cycles,
            "fatigue_strength": criterion.strength,
            "mean_stress_correction": type(criterion.correction).__name__,
            "min_safety_factor": float(out["safety_factor"][imin]),
            "min_node": imin if nodes is None else int(np.asarray(nodes)[imin]),
        },
    )
    if planar:
        ds["normal"] = (
            ("node", "axis"),
            planes[plane_index],
            {"units": "1", "long_name": "critical-plane unit normal"},
        )
        if shear:
            ds["shear_direction"] = (
                ("node", "axis"),
                directions[plane_index],
                {"units": "1", "long_name": "direction of the critical resolved shear stress"},
            )
        ds = ds.assign_coords(axis=["x", "y", "z"])
    return ds
