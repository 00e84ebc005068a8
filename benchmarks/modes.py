"""Benchmark: crankshaft meshing, tet10 assembly and a 30-mode free-free solve vs scikit-fem + SuperLU.

Usage::

    python benchmarks/modes.py                 # ~50k nodes (default, a few minutes)
    python benchmarks/modes.py --size 0.0038   # ~200k nodes (baseline skipped above --baseline-max-dofs)
    python benchmarks/modes.py --size 0.0026 --no-baseline   # ~600k nodes (memory-lean factor)
    python benchmarks/modes.py --memory-limit 0.5            # force the memory-lean path

The three-cylinder crankshaft of ``tests/crankshaft_support.py`` is meshed once with
straight-edged tet10 (so that both sides assemble exactly the same discrete problem) and
saved; then, each in a fresh process (so that peak memory is measured per side with
``resource.getrusage``):

* cranktrain: :func:`cranktrain.flex.assembly.assemble` + :func:`cranktrain.flex.modal.solve_modes`
  (shift-invert block Lanczos on a PARDISO Cholesky factor; ``auto`` sizes the factor first and
  takes the single-precision factor when it would not fit);
* baseline: scikit-fem ``ElementVector(ElementTetP2())`` assembly (elasticity + mass forms) +
  ``scipy.sparse.linalg.eigsh(K, 30, M, sigma)`` with its default SuperLU factorisation.

Printed: times, peak RSS, speed-up ratio and the largest relative frequency difference.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

E, NU, RHO = 206e9, 0.3, 7850.0
SIGMA = -((2 * math.pi * 10.0) ** 2)


def _peak_rss_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2  # kB -> GB


def _mesh_job(size, factor, path, queue):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from crankshaft_support import three_cylinder_geometry
    from cranktrain.geometry.crankshaft import mesh_crankshaft

    t0, c0 = time.perf_counter(), time.process_time()
    mesh = mesh_crankshaft(
        three_cylinder_geometry(),
        size=size,
        fillet_size_factor=factor,
        refine_fillets=factor is not None,
        curved=False,
    )
    t, cpu = time.perf_counter() - t0, time.process_time() - c0
    np.savez(path, nodes=mesh.nodes, cells=mesh.cells)
    queue.put(
        {
            "time": t,
            "cpu": cpu,
            "nodes": mesh.n_nodes,
            "cells": mesh.n_cells,
            "rss": _peak_rss_gb(),
        }
    )


def _ours_job(path, n_modes, method, memory_limit, queue):
    from cranktrain.flex.assembly import assemble
    from cranktrain.flex.modal import solve_modes
    from cranktrain.geometry.mesh import Mesh

    data = np.load(path)
    mesh = Mesh(data["nodes"], data["cells"])
    t0, c0 = time.perf_counter(), time.process_time()
    K, M = assemble(mesh, E, NU, RHO)
    t_asm, c_asm = time.perf_counter() - t0, time.process_time() - c0
    t0, c0 = time.perf_counter(), time.process_time()
    vals, _, used = solve_modes(K, M, n_modes, method=method, memory_limit=memory_limit)
    t_solve, c_solve = time.perf_counter() - t0, time.process_time() - c0
    queue.put(
        {
            "assembly": t_asm,
            "solve": t_solve,
            "cpu_assembly": c_asm,
            "cpu_solve": c_solve,
            "cpu": c_asm + c_solve,
            "eig": vals,
            "rss": _peak_rss_gb(),
            "method": used,
        }
    )


def _baseline_job(path, n_modes, queue):
    import scipy.sparse.linalg as spla
    from skfem import Basis, BilinearForm, ElementTetP2, ElementVector, MeshTet, asm
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    data = np.load(path)
    c0, t0 = time.process_time(), time.perf_counter()
    vertices, tets = np.unique(data["cells"][:, :4], return_inverse=True)
    m = MeshTet(data["nodes"][vertices].T, tets.reshape(-1, 4).T)
    basis = Basis(m, ElementVector(ElementTetP2()))
    K = asm(linear_elasticity(*lame_parameters(E, NU)), basis)

    @BilinearForm
    def mass(u, v, w):
        return RHO * (u[0] * v[0] + u[1] * v[1] + u[2] * v[2])

    M = asm(mass, basis)
    t_asm = time.perf_counter() - t0
    t0 = time.perf_counter()
    vals = spla.eigsh(K, k=n_modes, M=M, sigma=SIGMA, which="LM", return_eigenvectors=False)
    t_solve = time.perf_counter() - t0
    queue.put(
        {
            "assembly": t_asm,
            "solve": t_solve,
            "eig": np.sort(vals),
            "rss": _peak_rss_gb(),
            "cpu": time.process_time() - c0,
        }
    )


def _run(target, *args):
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=target, args=(*args, q))
    p.start()
    out = q.get()
    p.join()
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--size",
        type=float,
        default=0.007,
        help="global element size [m] (default 0.007: ~50k nodes)",
    )
    ap.add_argument(
        "--fillet-factor",
        type=float,
        default=None,
        help="fillet element size / fillet radius (default: no fillet refinement)",
    )
    ap.add_argument("-n", "--modes", type=int, default=30)
    ap.add_argument(
        "--method",
        default="auto",
        help="factorisation: auto (double precision unless the factor does not fit, then the "
        "memory-lean single-precision factor), pardiso, pardiso-single, superlu",
    )
    ap.add_argument(
        "--memory-limit",
        type=float,
        default=None,
        help="memory the factor may use in auto mode [GB] (default: the memory available then)",
    )
    ap.add_argument("--no-baseline", action="store_true", help="skip scikit-fem + SuperLU")
    ap.add_argument(
        "--baseline-max-dofs",
        type=int,
        default=400_000,
        help="skip the baseline above this many DOF (SuperLU runs out of memory; default 400k)",
    )
    args = ap.parse_args(argv)

    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "mesh.npz")
        mesh = _run(_mesh_job, args.size, args.fillet_factor, path)
        dofs = 3 * mesh["nodes"]
        print(
            f"mesh: {mesh['nodes']} nodes, {mesh['cells']} tet10 cells, {dofs} DOF; "
            f"meshing {mesh['time']:.1f} s (CPU {mesh['cpu']:.1f} s), peak RSS {mesh['rss']:.2f} GB"
        )
        limit = None if args.memory_limit is None else args.memory_limit * 1024**3
        ours = _run(_ours_job, path, args.modes, args.method, limit)
        t_ours = ours["assembly"] + ours["solve"]
        print(
            f"cranktrain: assembly {ours['assembly']:.1f} s (CPU {ours['cpu_assembly']:.1f} s), "
            f"{args.modes}-mode solve {ours['solve']:.1f} s (CPU {ours['cpu_solve']:.1f} s, "
            f"{ours['method']}), total {t_ours:.1f} s (CPU {ours['cpu']:.1f} s), "
            f"peak RSS {ours['rss']:.2f} GB"
        )
        print(
            f"mesh + assembly + solve: {mesh['time'] + t_ours:.1f} s "
            f"(CPU {mesh['cpu'] + ours['cpu']:.1f} s)"
        )
        f_ours = np.sqrt(np.abs(ours["eig"])) / (2 * math.pi)
        print("first elastic frequencies [Hz]: " + ", ".join(f"{f:.1f}" for f in f_ours[6:12]))
        if args.no_baseline or dofs > args.baseline_max_dofs:
            print("baseline (scikit-fem + SuperLU): not run")
            return 0
        base = _run(_baseline_job, path, args.modes)
        t_base = base["assembly"] + base["solve"]
        f_base = np.sqrt(np.abs(base["eig"])) / (2 * math.pi)
        print(
            f"baseline scikit-fem + eigsh/SuperLU: assembly {base['assembly']:.1f} s, solve {base['solve']:.1f} s, "
            f"total {t_base:.1f} s (CPU {base['cpu']:.1f} s), peak RSS {base['rss']:.2f} GB"
        )
        diff = np.max(np.abs(f_ours[6:] / f_base[6:] - 1))
        print(
            f"speed-up: assembly {base['assembly'] / ours['assembly']:.1f}x, solve {base['solve'] / ours['solve']:.1f}x, "
            f"total {t_base / t_ours:.1f}x (CPU {base['cpu'] / ours['cpu']:.1f}x); "
            f"memory {base['rss'] / ours['rss']:.1f}x less"
        )
        print(f"largest relative difference of elastic frequencies: {diff:.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
