"""Memory footprint of the finite-element work on a tet10 mesh, estimated before assembly.

A mesh too fine for the machine must be refused with a message, not end in the kernel's
out-of-memory kill minutes later: ``cranktrain run --fidelity fine`` with a 4 mm mesh and
fillets at 0.25× their radius (1.9M nodes, 5.7M DOF) was killed at 24 GB in the modes stage,
with no word.  :func:`check_fe_memory` compares the estimate below with the memory available
(:func:`cranktrain.flex.solvers.available_memory`) and raises a
:class:`~cranktrain.errors.SolverError` naming the mesh size, the estimate and what is
available.  The exact figure of the factor comes later, from PARDISO's analysis (the modal
solver and the Craig-Bampton reduction check it again before the numeric factorisation); this
estimate only has to catch meshes that cannot fit, before any time is spent on them.

Calibration, measured on the 192k-node crankshaft of the standard fidelity (121.7k cells,
576.5k DOF), in one process:

* assembly peak 1.64 GB (3.07 GB for the 351k-node mesh of the fine fidelity, 227k cells;
  0.51 GB for a 26.7k-node mesh of 14.8k cells, one chunk of element arrays):
  :data:`ASSEMBLY_CHUNK_BYTES` plus :data:`ASSEMBLY_BYTES_PER_CELL`, an upper bound of all three;
* K and M kept after assembly 0.73 GB: :data:`MATRIX_BYTES_PER_NODE`;
* PARDISO's estimate of the double-precision Cholesky factor of K - σM (analysis phase, VBSR
  storage) 4.05 GB: :data:`FACTOR_BYTES_REFERENCE` at :data:`FACTOR_DOFS_REFERENCE`.  Nested
  dissection of a 3-D mesh (separators of O(n^(2/3)) nodes) gives a factor of O(n^(4/3))
  nonzeros (Lipton, Rose and Tarjan, SIAM J. Numer. Anal. 16 (1979) 346), so the factor is
  scaled with ``(DOF / 576.5k)^(4/3)``.  Checked on two other meshes of the same crankshaft: 351k
  nodes (the fine fidelity) 8.83 GB, the scaling 9.03 GB; 26.7k nodes 0.283 GB against 0.292.

Written here because no library estimates a sparse Cholesky factor before the matrix exists.
"""

from __future__ import annotations

from dataclasses import dataclass

from cranktrain.errors import SolverError

#: Assembly peak [bytes]: one chunk of element arrays, and per tet10 cell.
ASSEMBLY_CHUNK_BYTES = 0.45e9
ASSEMBLY_BYTES_PER_CELL = 14_000
#: K and M (CSR, 3 x 3 node blocks of K, scalar-expanded M) per node [bytes] (0.73 GB, 192k).
MATRIX_BYTES_PER_NODE = 3_800
#: PARDISO's estimate of the double-precision factor [bytes] at FACTOR_DOFS_REFERENCE DOF.
FACTOR_BYTES_REFERENCE = 4.05e9
FACTOR_DOFS_REFERENCE = 576_510
#: Exponent of the factor's growth with the DOF (nested dissection in 3-D).
FACTOR_EXPONENT = 4.0 / 3.0
#: Memory of a single-precision factor as a share of the double-precision one.
SINGLE_PRECISION_SHARE = 0.5


@dataclass(frozen=True)
class FEMemory:
    """Estimated memory [bytes] of the FE work on one mesh.

    assembly : peak of the assembly of K and M.
    matrices : K and M kept afterwards.
    factor : double-precision sparse Cholesky factor of the stiffness (a single-precision
        factor takes half).
    """

    assembly: float
    matrices: float
    factor: float

    def peak(self, precision: str = "double") -> float:
        """Peak of assembly then factorisation, with the factor in `precision`."""
        return max(self.assembly, self.matrices + self.factor_bytes(precision))

    def factor_bytes(self, precision: str = "double") -> float:
        """The factor in `precision`."""
        return self.factor * (SINGLE_PRECISION_SHARE if precision == "single" else 1.0)


def fe_memory(n_nodes: int, n_cells: int) -> FEMemory:
    """Memory estimate of assembling and factorising a tet10 mesh of `n_nodes` nodes and
    `n_cells` cells (see the module docstring for the calibration)."""
    dofs = 3 * n_nodes
    return FEMemory(
        assembly=ASSEMBLY_CHUNK_BYTES + ASSEMBLY_BYTES_PER_CELL * n_cells,
        matrices=MATRIX_BYTES_PER_NODE * n_nodes,
        factor=FACTOR_BYTES_REFERENCE * (dofs / FACTOR_DOFS_REFERENCE) ** FACTOR_EXPONENT,
    )


def check_fe_memory(
    n_nodes: int,
    n_cells: int,
    *,
    precision: str = "double",
    available: float | None = None,
    what: str = "the mesh",
) -> FEMemory:
    """Refuse a mesh whose assembly and factorisation cannot fit in memory.

    precision : ``"double"`` for analyses that need a double-precision factor (the
        Craig-Bampton reduction), ``"single"`` for the modal analysis (its memory-lean path).
    available : memory [bytes] (default: :func:`cranktrain.flex.solvers.available_memory`).
    what : how the error names the mesh (e.g. ``"the crankshaft mesh of --fidelity fine"``).

    Returns the estimate; raises :class:`~cranktrain.errors.SolverError` when its peak
    exceeds `available`.
    """
    estimate = fe_memory(n_nodes, n_cells)
    require_memory(
        estimate.peak(precision),
        f"{what} has {n_nodes:,} nodes ({3 * n_nodes:,} DOF, {n_cells:,} cells): its "
        "finite-element analysis",
        detail=f" (a {precision}-precision factor of about "
        f"{estimate.factor_bytes(precision) / 1e9:.1f} GB, assembly "
        f"{estimate.assembly / 1e9:.1f} GB)",
        hint=" (a larger mesh size or fillet size factor, or a coarser --fidelity)",
        available=available,
    )
    return estimate


def require_memory(
    need: float, what: str, *, detail: str = "", hint: str = "", available: float | None = None
) -> None:
    """Raise a :class:`~cranktrain.errors.SolverError` ("`what` needs about … GB`detail` and
    … GB are available; mesh it coarser`hint`") when `need` [bytes] exceeds `available`
    (default: :func:`cranktrain.flex.solvers.available_memory`).  The one refusal of the
    estimate above, of the modes' single-precision path and of the Craig-Bampton factor."""
    if available is None:
        from cranktrain.flex.solvers import available_memory

        available = available_memory()
    if need > available:
        raise SolverError(
            f"{what} needs about {need / 1e9:.1f} GB{detail} and {available / 1e9:.1f} GB are "
            f"available; mesh it coarser{hint}"
        )
