"""Stress projections for fatigue: plane normal/shear stresses and signed equivalent stresses.

Stress tensors are stored in Voigt order ``(xx, yy, zz, xy, xz, yz)`` (Abaqus/pyLife order,
``S11, S22, S33, S12, S13, S23``) along the last axis, e.g. an array ``(nodes, theta, 6)``.

Critical plane
    The normal stress on a plane with unit normal ``n`` is ``σ_n = nᵀσn`` and the shear stress
    resolved on direction ``t ⊥ n`` is ``τ_nt = nᵀσt``; both are linear in the six components,
    so all planes of all nodes are one matrix product ``(nodes, theta, 6) @ (6, planes)``.
Classic scalar equivalents
    von Mises signed with the sign of the trace or of the absolute-maximum principal stress, and
    the absolute-maximum principal stress, from closed-form eigenvalues of the symmetric 3×3
    tensor (vectorised; ``numpy.linalg.eigvalsh`` on 10⁸ small matrices is several times slower).
"""

from __future__ import annotations

import numpy as np

from cranktrain.compiled import jit
from cranktrain.errors import FatigueDataError

#: Voigt order of the six stress components on the last axis.
STRESS_COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")


#: Position of each of :data:`STRESS_COMPONENTS` in the finite-element Voigt order
#: ``(xx, yy, zz, yz, xz, xy)`` of :mod:`cranktrain.flex.stress` and the reduced-body stress modes.
_FROM_FE_ORDER = [0, 1, 2, 5, 4, 3]


def from_fe_order(stress: np.ndarray) -> np.ndarray:
    """Reorder stresses from the FE Voigt order ``(xx, yy, zz, yz, xz, xy)`` (last axis) to this
    module's ``(xx, yy, zz, xy, xz, yz)``; the swap is its own inverse.

    Examples
    --------
    >>> from_fe_order(np.array([1.0, 2, 3, 4, 5, 6])).tolist()
    [1.0, 2.0, 3.0, 6.0, 5.0, 4.0]
    """
    return np.asarray(stress)[..., _FROM_FE_ORDER]


def as_stress_array(stress: np.ndarray) -> np.ndarray:
    """``stress`` as a float array (float32 kept, to let large inputs stay compact)."""
    s = np.asarray(stress)
    if s.dtype not in (np.float32, np.float64):
        s = s.astype(float)
    if s.shape[-1] != 6:
        raise FatigueDataError(
            f"stress tensors need 6 components (xx, yy, zz, xy, xz, yz) on the last axis, got shape {s.shape}"
        )
    return s


def hemisphere_normals(step: float = np.deg2rad(15.0)) -> np.ndarray:
    """Unit normals covering all plane orientations (one hemisphere) with angular step ``step`` [rad].

    Returns an array ``(P, 3)``; the pole appears once.  With 15° this is 91 planes.
    """
    if not 0 < step <= np.pi / 2:
        raise FatigueDataError("plane step must lie in (0, 90°]")
    normals = [np.array([0.0, 0.0, 1.0])]
    n_theta = round(np.pi / 2 / step)
    for i in range(1, n_theta + 1):
        theta = i * np.pi / 2 / n_theta  # polar angle from +z
        n_phi = max(1, round(np.pi * np.sin(theta) / step))  # azimuths over [0, π)
        full = 2 * n_phi if i < n_theta else n_phi  # above the equator a full circle is needed
        for j in range(full):
            phi = j * (2 * np.pi if i < n_theta else np.pi) / full
            normals.append(
                np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
            )
    return np.array(normals)


def in_plane_normals(step: float = np.deg2rad(10.0), surface_normal=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Normals of the planes perpendicular to a free surface, every ``step`` [rad] over 180°.

    At a free surface (fillets, oil bores) cracks start on planes that contain the surface
    normal; their normals lie in the tangent plane.  Returns ``(P, 3)``.
    """
    nz = np.asarray(surface_normal, dtype=float)
    nz = nz / np.linalg.norm(nz)
    helper = np.array([1.0, 0.0, 0.0]) if abs(nz[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(nz, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(nz, e1)
    phi = np.arange(0.0, np.pi - 1e-12, step)
    return np.cos(phi)[:, None] * e1 + np.sin(phi)[:, None] * e2


def shear_planes(normals: np.ndarray, n_directions: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Each plane normal repeated with ``n_directions`` in-plane shear directions over 180°.

    Returns ``(normals, directions)``, both ``(P·n_directions, 3)``, ``directions ⊥ normals``.
    """
    n = np.asarray(normals, dtype=float)
    if n_directions < 1:
        raise FatigueDataError("need at least one shear direction per plane")
    helper = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    e1 = np.cross(n, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(n, e1)
    a = np.arange(n_directions) * np.pi / n_directions
    t = np.cos(a)[None, :, None] * e1[:, None, :] + np.sin(a)[None, :, None] * e2[:, None, :]
    return np.repeat(n, n_directions, axis=0), t.reshape(-1, 3)


def normal_stress_weights(normals: np.ndarray) -> np.ndarray:
    """Matrix ``(6, P)`` mapping Voigt stresses to the normal stress on each plane."""
    n = np.asarray(normals, dtype=float)
    nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
    return np.stack([nx * nx, ny * ny, nz * nz, 2 * nx * ny, 2 * nx * nz, 2 * ny * nz])


def shear_stress_weights(normals: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Matrix ``(6, P)`` mapping Voigt stresses to the shear stress ``nᵀσt`` (``t ⊥ n``)."""
    n = np.asarray(normals, dtype=float)
    t = np.asarray(directions, dtype=float)
    if np.max(np.abs(np.sum(n * t, axis=1))) > 1e-9:
        raise FatigueDataError("shear directions must be perpendicular to the plane normals")
    return np.stack(
        [
            n[:, 0] * t[:, 0],
            n[:, 1] * t[:, 1],
            n[:, 2] * t[:, 2],
            n[:, 0] * t[:, 1] + n[:, 1] * t[:, 0],
            n[:, 0] * t[:, 2] + n[:, 2] * t[:, 0],
            n[:, 1] * t[:, 2] + n[:, 2] * t[:, 1],
        ]
    )


def normal_stress(stress: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Normal stress on each plane: ``(..., 6)`` -> ``(..., P)`` [Pa]."""
    return as_stress_array(stress) @ normal_stress_weights(normals)


def plane_extremes(stress: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Largest and smallest stress over the cycle on every plane: ``(nodes, theta, 6)`` Voigt
    stresses and the ``(6, P)`` weights of :func:`normal_stress_weights` or
    :func:`shear_stress_weights` -> ``(hi, lo)``, each ``(nodes, P)`` [Pa].

    The same values as the maximum and minimum over ``theta`` of ``stress @ weights``, without
    forming that ``(nodes, theta, P)`` product: one compiled pass over the stresses (the
    product and its two reductions went through memory three times and were most of a
    critical-plane assessment, ``benchmarks/fatigue.py``)."""
    s = np.asarray(stress, dtype=float)
    w = np.ascontiguousarray(weights, dtype=float)
    return _plane_extremes(s, w)


@jit
def _plane_extremes(s, w):  # pragma: no cover - compiled by numba
    n, m, _ = s.shape
    planes = w.shape[1]
    hi = np.empty((n, planes))
    lo = np.empty((n, planes))
    for i in range(n):
        for p in range(planes):
            hi[i, p] = -np.inf
            lo[i, p] = np.inf
        for t in range(m):
            a0, a1, a2, a3, a4, a5 = (
                s[i, t, 0],
                s[i, t, 1],
                s[i, t, 2],
                s[i, t, 3],
                s[i, t, 4],
                s[i, t, 5],
            )
            for p in range(planes):
                v = (
                    a0 * w[0, p]
                    + a1 * w[1, p]
                    + a2 * w[2, p]
                    + a3 * w[3, p]
                    + a4 * w[4, p]
                    + a5 * w[5, p]
                )
                if v > hi[i, p]:
                    hi[i, p] = v
                if v < lo[i, p]:
                    lo[i, p] = v
    return hi, lo


def von_mises(stress: np.ndarray) -> np.ndarray:
    """von Mises equivalent stress ``(..., 6) -> (...)`` [Pa]."""
    s = as_stress_array(stress)
    xx, yy, zz, xy, xz, yz = (s[..., i] for i in range(6))
    return np.sqrt(
        0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2)
        + 3.0 * (xy * xy + xz * xz + yz * yz)
    )


def _invariants(s: np.ndarray):
    """Mean stress q, deviatoric size p and angle phi of the trigonometric eigenvalue solution."""
    xx, yy, zz, xy, xz, yz = (np.ascontiguousarray(s[..., i]) for i in range(6))
    q = (xx + yy + zz) / 3.0
    dx, dy, dz = xx - q, yy - q, zz - q
    p1 = xy * xy + xz * xz + yz * yz
    p = np.sqrt((dx * dx + dy * dy + dz * dz + 2.0 * p1) / 6.0)
    # det(deviator) / p³ / 2 = cos(3 phi)
    det = dx * (dy * dz - yz * yz) - xy * (xy * dz - yz * xz) + xz * (xy * yz - dy * xz)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(p > 0, det / (2.0 * p * p * p), 1.0)
    phi = np.arccos(np.clip(r, -1.0, 1.0)) / 3.0
    return q, p, phi


def principal_stresses(stress: np.ndarray) -> np.ndarray:
    """Principal stresses ``(..., 6) -> (..., 3)`` in descending order [Pa], closed form.

    Trigonometric solution of the characteristic cubic (Smith 1961), stable for repeated roots.
    """
    q, p, phi = _invariants(as_stress_array(stress))
    e1 = q + 2.0 * p * np.cos(phi)
    e3 = q + 2.0 * p * np.cos(phi + 2.0 * np.pi / 3.0)
    e2 = 3.0 * q - e1 - e3
    return np.stack([e1, e2, e3], axis=-1)


def abs_max_principal(stress: np.ndarray) -> np.ndarray:
    """The principal stress of largest magnitude, with its sign ``(..., 6) -> (...)`` [Pa].

    Ties (``σ₁ = -σ₃``) take the positive one.
    """
    e = principal_stresses(stress)
    return np.where(e[..., 0] >= -e[..., 2], e[..., 0], e[..., 2])


@jit
def _signed_von_mises_abs_max(s):  # pragma: no cover - compiled by numba
    """von Mises stress of each tensor of `s` (a, b, 6) (any strides, float32 or float64;
    computed in float64), negative where ``σ₁ + σ₃ < 0`` (the absolute-maximum principal
    stress is negative), without the eigenvalues.

    With the invariants of :func:`_invariants`, ``σ₁ + σ₃ = 2 q + 2 p cos(φ + π/3)`` and
    ``φ + π/3`` in ``[π/3, 2π/3]``.  So the sum is non-negative for ``q ≥ p/2``, negative for
    ``q < -p/2``, and in between exactly when ``cos 3φ ≥ 4 (q/p)³ - 3 (q/p)`` (the triple-angle
    formula applied to ``arccos(-q/p) - π/3``), i.e. ``det s' ≥ 8 q³ - 6 q p²`` with ``s'`` the
    deviator.  One fused loop, compiled (numba): the NumPy form of the same arithmetic, a
    dozen temporaries per node, was a fifth of a durability-sweep speed when profiled.
    Strided input is read in place: the durability sweep's (node, angle, component) views of
    its stress products need no copy.
    """
    out = np.empty((s.shape[0], s.shape[1]))
    for i in range(s.shape[0]):
        for j in range(s.shape[1]):
            xx, yy, zz = np.float64(s[i, j, 0]), np.float64(s[i, j, 1]), np.float64(s[i, j, 2])
            xy, xz, yz = np.float64(s[i, j, 3]), np.float64(s[i, j, 4]), np.float64(s[i, j, 5])
            q = (xx + yy + zz) / 3.0
            dx, dy, dz = xx - q, yy - q, zz - q
            p2 = (dx * dx + dy * dy + dz * dz + 2.0 * (xy * xy + xz * xz + yz * yz)) / 6.0
            det = dx * (dy * dz - yz * yz) - xy * (xy * dz - yz * xz) + xz * (xy * yz - dy * xz)
            p = np.sqrt(p2)
            positive = (q >= 0.5 * p) or ((q >= -0.5 * p) and (det >= q * (8.0 * q * q - 6.0 * p2)))
            out[i, j] = 3.0 * p if positive else -3.0 * p
    return out


def signed_von_mises(stress: np.ndarray, sign: str = "abs-max-principal") -> np.ndarray:
    """von Mises stress with the sign of the absolute-maximum principal stress or of the trace.

    Parameters
    ----------
    sign : {"abs-max-principal", "trace"}
        Where the sign comes from; zero counts as positive (pyLife convention).
    """
    s = as_stress_array(stress)
    if sign == "trace":
        vm = von_mises(s)
        ref = s[..., 0] + s[..., 1] + s[..., 2]
    elif sign == "abs-max-principal":
        three = s.reshape(1, 1, 6) if s.ndim == 1 else s.reshape(-1, *s.shape[-2:])
        vm = _signed_von_mises_abs_max(three).reshape(s.shape[:-1])
        return vm.astype(s.dtype, copy=False)  # float32 in, float32 out
    else:
        raise FatigueDataError(f"sign must be 'abs-max-principal' or 'trace', got {sign!r}")
    return np.where(ref >= 0.0, vm, -vm)
