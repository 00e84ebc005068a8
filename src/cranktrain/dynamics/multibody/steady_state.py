"""Periodic steady state at constant speed: harmonic balance (Galerkin, oversampled AFT).

At constant speed the crank train's residual (:mod:`.model`) is periodic with the working
cycle ``T = cycle_angle / omega`` (engine orders k/2 for a four-stroke engine).  The periodic
response is a truncated Fourier series with harmonics ``0 … H`` of ``Ω = 2π/T``, stored as its
values at ``N = 2H + 1`` equally spaced instants (odd ``N``: no Nyquist term, so values and
coefficients are one-to-one).  The full nonlinear residual — *including the exact,
crank-angle-dependent rod and piston inertia coupling*, nothing linearised away — is
evaluated on an ``oversampling`` times finer grid from the band-limited interpolant and
projected back onto the ``H`` harmonics (alternating frequency/time Galerkin harmonic balance):

.. math:: P_H\\, r\\big(q(t), \\dot q(t), \\ddot q(t), t\\big) = 0 .

The oversampling matters: cylinder pressure models have jumps (exhaust blow-down), whose
high harmonics would otherwise alias onto the retained ones.  The system is solved by
Newton's method; each Newton system is solved by GMRES preconditioned with the exact
frequency-domain inverse of the *cycle-averaged* tangent ``(K̄ - (kΩ)² M̄ + i kΩ C̄)^{-1}``,
harmonic by harmonic.  GMRES then only resolves the periodic part of the coefficients (the
rods' and pistons' varying share of the inertia), in a few tens of iterations.  The number of
harmonics is raised until the estimated change of the response from doubling it is below
``tolerance`` of its peak; the estimate is made harmonic by harmonic, so the next ``H`` is the
smallest one (at most ``2H``) whose predicted remaining truncation is below half the tolerance,
rather than ``2H`` itself (three-cylinder engine at standard fidelity, 2000-4000 rpm: 54-63
instead of 96 harmonics, each answer within the tolerance).

Hand-written: a Newton-Krylov loop around SciPy's GMRES and FFT with a problem-specific
preconditioner; no library solves this residual.
"""

# The Newton loop builds its GMRES operators as closures used within the same iteration.
# ruff: noqa: B023
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from cranktrain.dynamics.multibody.model import CrankTrainModel
from cranktrain.errors import SolverError

_QUASI_STATIC_ITERATIONS = 1


@dataclass(frozen=True)
class SteadyResult:
    """One periodic cycle.

    t : (N,) [s] collocation instants; q, qd, qdd : (N, n) full reduced coordinates and
    derivatives there; harmonics : H (highest harmonic of the cycle frequency); change :
    relative change of q against the previous H (nan if not adaptive); period : T [s];
    newton_iterations, gmres_iterations : totals.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    harmonics: int
    change: float
    period: float
    newton_iterations: int
    gmres_iterations: int

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Band-limited q, q̇, q̈ at any instants t [s] (evaluated from the Fourier series)."""
        t = np.asarray(t, dtype=float)
        N = self.q.shape[0]
        F = np.fft.rfft(self.q, axis=0) / N
        k = np.arange(F.shape[0])
        w = 2 * np.pi / self.period
        E = np.exp(1j * w * np.outer(t, k))
        c = np.full(k.size, 2.0)
        c[0] = 1.0
        out = []
        for p in range(3):
            out.append(np.real((E * c * (1j * k * w) ** p) @ F))
        return out[0], out[1], out[2]


def _spectral(Q: np.ndarray, n_out: int, Omega: float):
    """Values and first two derivatives on ``n_out`` points of the band-limited interpolant of
    ``Q`` (N odd points)."""
    N = Q.shape[0]
    F = np.fft.rfft(Q, axis=0)
    k = np.arange(F.shape[0])[:, None]
    G = np.zeros((n_out // 2 + 1, Q.shape[1]), dtype=complex)
    G[: F.shape[0]] = F
    scale = n_out / N
    ik = np.zeros((G.shape[0], 1), dtype=complex)
    ik[: F.shape[0]] = 1j * k * Omega
    q = np.fft.irfft(G, n=n_out, axis=0) * scale
    d1 = np.fft.irfft(G * ik, n=n_out, axis=0) * scale
    d2 = np.fft.irfft(G * ik**2, n=n_out, axis=0) * scale
    return q, d1, d2


def _project(R: np.ndarray, N: int) -> np.ndarray:
    """Projection of a fine-grid periodic sample onto harmonics 0..(N-1)/2, as values on N points."""
    M = R.shape[0]
    F = np.fft.rfft(R, axis=0)[: (N - 1) // 2 + 1]
    return np.fft.irfft(F, n=N, axis=0) * (N / M)


def _solve(model, N, T, Q0, oversampling, tol, max_newton, gmres_tol):
    f = model.free
    nf = f.size
    Omega = 2 * np.pi / T
    Mf = oversampling * N
    tf = T * np.arange(Mf) / Mf
    Q = Q0.copy()
    full = model.expand
    n_gmres = 0
    ks = np.arange((N - 1) // 2 + 1)
    prev = None
    for it in range(max_newton):
        q, d1, d2 = _spectral(Q, Mf, Omega)
        qf, qdf, qddf = full(q), full(d1), full(d2)
        r = _project(model.residual(tf, qf, qdf, qddf)[:, f], N)
        if model.matrices.film:
            Me, Ce, Ke = model.linearisation(tf, qf, qdf, qddf)
            Me, Ce, Ke = (A[:, f][:, :, f] for A in (Me, Ce, Ke))
            Mb, Cb, Kb = Me.mean(0), Ce.mean(0), Ke.mean(0)

            def tangent(v, v1, v2):
                out = (
                    np.matmul(Me, v2[..., None])
                    + np.matmul(Ce, v1[..., None])
                    + np.matmul(Ke, v[..., None])
                )
                return out[..., 0]
        else:
            (M0, C0, K0), parts = model.linear_parts(tf, qf, qdf, qddf)
            M0, C0, K0 = (A[np.ix_(f, f)] for A in (M0, C0, K0))
            parts = [(B[:, f], dM, dC, dK) for B, dM, dC, dK in parts]
            Mb, Cb, Kb = M0.copy(), C0.copy(), K0.copy()
            for B, dM, dC, dK in parts:
                Mb += B.T @ dM.mean(0) @ B
                Cb += B.T @ dC.mean(0) @ B
                Kb += B.T @ dK.mean(0) @ B

            def tangent(v, v1, v2):
                out = v2 @ M0.T + v1 @ C0.T + v @ K0.T
                for B, dM, dC, dK in parts:
                    y = (
                        np.einsum("tab,tb->ta", dM, v2 @ B.T)
                        + np.einsum("tab,tb->ta", dC, v1 @ B.T)
                        + np.einsum("tab,tb->ta", dK, v @ B.T)
                    )
                    out += y @ B
                return out

        # explicit inverses of the (small) harmonic blocks: one batched product per
        # application instead of H + 1 triangular solves; computed at the first Newton
        # iteration and kept (the cycle-averaged tangent barely moves between iterations,
        # and the preconditioner only steers GMRES, not the solution)
        if it == 0:
            w = (ks * Omega)[:, None, None]
            inverses = np.linalg.inv(Kb[None] - w**2 * Mb[None] + 1j * w * Cb[None])

        def precondition(x):
            X = np.fft.rfft(x.reshape(N, nf), axis=0)
            Y = np.matmul(inverses, X[..., None])[..., 0]
            return np.fft.irfft(Y, n=N, axis=0).ravel()

        def apply(x):
            v, v1, v2 = _spectral(x.reshape(N, nf), Mf, Omega)
            return _project(tangent(v, v1, v2), N).ravel()

        A = spla.LinearOperator((N * nf, N * nf), matvec=apply, dtype=float)
        P = spla.LinearOperator((N * nf, N * nf), matvec=precondition, dtype=float)
        count = [0]

        def cb(_):
            count[0] += 1

        dx, info = spla.gmres(
            A,
            -r.ravel(),
            M=P,
            rtol=gmres_tol,
            atol=0.0,
            restart=80,
            maxiter=10,
            callback=cb,
            callback_type="pr_norm",
        )
        n_gmres += count[0]
        if info != 0:
            raise SolverError(f"harmonic balance: GMRES did not converge (info {info}, N = {N})")
        dQ = dx.reshape(N, nf)
        Q = Q + dQ
        step = np.max(np.abs(dQ))
        scale = tol * max(np.max(np.abs(Q)), 1e-300)
        # converged, or the next correction predicted from the contraction is below tolerance
        if step <= scale or (prev is not None and step * (step / prev) <= scale):
            return Q, it + 1, n_gmres
        prev = step
    raise SolverError(
        f"harmonic balance: Newton did not converge in {max_newton} iterations (N = {N})"
    )


def _resample(Q: np.ndarray, N: int) -> np.ndarray:
    """Band-limited resampling of an odd-length periodic sample onto N (odd) points."""
    N0 = Q.shape[0]
    F = np.fft.rfft(Q, axis=0)
    G = np.zeros((N // 2 + 1, *Q.shape[1:]), dtype=complex)
    m = min(F.shape[0], G.shape[0])
    G[:m] = F[:m]
    return np.fft.irfft(G, n=N, axis=0) * (N / N0)


def _energy_norm(model, Q: np.ndarray) -> float:
    """max_t ||Q(t)||_K in the (held) stiffness norm, over the free coordinates."""
    f = model.free
    K = model.matrices.Knorm[np.ix_(f, f)]
    return float(np.sqrt(np.max(np.abs(np.sum((Q @ K) * Q, axis=1)))))


def mean_linear_parts(model, t, q, qd, qdd):
    """Cycle-averaged ``(M̄, C̄, K̄)`` of the structured tangent
    (:meth:`~.model.CrankTrainModel.linear_parts`) on the free coordinates, over the time
    points `t` with full coordinates `q`, `qd`, `qdd` (film bearings excluded)."""
    f = model.free
    (M0, C0, K0), parts = model.linear_parts(t, q, qd, qdd)
    Mb, Cb, Kb = (A[np.ix_(f, f)].copy() for A in (M0, C0, K0))
    for B, dM, dC, dK in parts:
        Bf = B[:, f]
        Mb += Bf.T @ dM.mean(0) @ Bf
        Cb += Bf.T @ dC.mean(0) @ Bf
        Kb += Bf.T @ dK.mean(0) @ Bf
    return Mb, Cb, Kb


def _truncation_estimate(model, Q, T, oversampling, target: float = 0.0) -> tuple[float, int]:
    """A-posteriori estimate of the change a doubling of H would bring, without solving it:
    the residual of the H-harmonic solution projected on harmonics H+1 … 2H, divided by the
    cycle-averaged dynamic stiffness of each harmonic, in the strain-energy norm relative to
    the solution.  (It neglects the back-coupling of those harmonics through the periodic
    coefficients, a second-order effect.)

    Returns the estimate and the smallest ``H' ≤ 2H`` for which the same estimate, with the
    harmonics above ``H'`` only, is at most `target` (``2H`` if none is)."""
    f = model.free
    N = Q.shape[0]
    H = (N - 1) // 2
    N2 = 4 * H + 1
    Omega = 2 * np.pi / T
    Mf = oversampling * N2
    tf = T * np.arange(Mf) / Mf
    q, d1, d2 = _spectral(Q, Mf, Omega)
    full = model.expand
    r = model.residual(tf, full(q), full(d1), full(d2))[:, f]
    R = np.fft.rfft(r, axis=0)[: 2 * H + 1] / Mf * N2
    Mb, Cb, Kb = mean_linear_parts(model, tf, full(q), full(d1), full(d2))
    D = np.zeros_like(R)
    for k in range(H + 1, 2 * H + 1):
        D[k] = np.linalg.solve(Kb - (k * Omega) ** 2 * Mb + 1j * k * Omega * Cb, -R[k])
    scale = max(_energy_norm(model, _resample(Q, N2)), 1e-300)
    change = _energy_norm(model, np.fft.irfft(D, n=N2, axis=0)) / scale
    H_next = 2 * H
    tail = D.copy()
    for k in range(H + 1, 2 * H):  # truncation at k: the harmonics above k are left out
        tail[k] = 0.0
        if _energy_norm(model, np.fft.irfft(tail, n=N2, axis=0)) / scale <= target:
            H_next = k
            break
    return change, H_next


def periodic_steady_state(
    model: CrankTrainModel,
    cycle_angle: float = 4 * np.pi,
    harmonics: int = 64,
    max_harmonics: int = 384,
    tolerance: float = 1e-3,
    oversampling: int = 4,
    newton_tol: float = 1e-9,
    max_newton: int = 12,
    gmres_tol: float = 1e-7,
    adaptive: bool = True,
) -> SteadyResult:
    """Periodic response over one working cycle at the model's constant speed.

    Parameters
    ----------
    model : CrankTrainModel
        omega > 0.
    cycle_angle : float
        Period in crank angle [rad] (4π four-stroke, 2π two-stroke).
    harmonics : int
        Initial number H of harmonics of the cycle frequency (engine order H / 2 for a
        four-stroke engine).
    max_harmonics : int
        Upper bound of the convergence loop.
    tolerance : float
        Stop when the estimated change of q from doubling H (:func:`_truncation_estimate`) is
        below this fraction, in the stiffness (strain-energy) norm, max over the cycle;
        otherwise raise H (to the smallest count, at most 2H, whose predicted remaining
        change is below half of it) and solve again.
    oversampling : int
        Fine-grid factor of the residual evaluation (anti-aliasing).
    adaptive : bool
        False: solve with ``harmonics`` only (``change`` is nan).

    Returns
    -------
    SteadyResult
    """
    if model.omega <= 0:
        raise SolverError(
            "periodic steady state needs a positive speed (use quasi_static at zero speed)"
        )
    if harmonics < 4:
        raise SolverError(f"harmonics must be >= 4, got {harmonics}")
    T = cycle_angle / model.omega
    H = int(harmonics)
    N = 2 * H + 1
    # initial guess: the linear quasi-static response (one Newton step of the quasi-static
    # problem; the rods' geometric nonlinearity is left to the harmonic-balance Newton loop)
    t0 = T * np.arange(oversampling * N) / (oversampling * N)
    Q0 = _project(model.quasi_static(t0, iterations=_QUASI_STATIC_ITERATIONS), N)
    Q, nn, ng = _solve(model, N, T, Q0, oversampling, newton_tol, max_newton, gmres_tol)
    change = np.nan
    while adaptive:
        change, H_next = _truncation_estimate(model, Q, T, oversampling, target=tolerance / 2)
        if change <= tolerance:
            break
        if max_harmonics < H_next:
            raise SolverError(
                f"harmonic balance: response still changes by {change:.2e} of its peak at {H} harmonics"
            )
        H = H_next
        N = 2 * H + 1
        Q, a, b = _solve(
            model, N, T, _resample(Q, N), oversampling, newton_tol, max_newton, gmres_tol
        )
        nn, ng = nn + a, ng + b
    Omega = 2 * np.pi / T
    q, d1, d2 = _spectral(Q, N, Omega)
    full = model.expand
    return SteadyResult(
        t=T * np.arange(N) / N,
        q=full(q),
        qd=full(d1),
        qdd=full(d2),
        harmonics=H,
        change=change,
        period=T,
        newton_iterations=nn,
        gmres_iterations=ng,
    )
