"""The generalized-α step of every time integration of the crank train (constant speed,
:mod:`.time_domain`; free rotation, :mod:`.drive`): fixed step, Newton on the accelerations.

For a residual ``r(t, x, ẋ, ẍ) = 0`` the method of Chung and Hulbert (J. Appl. Mech. 60, 1993)
in the form of Arnold and Brüls (Multibody Syst. Dyn. 18, 2007) enforces the equations at the
step ends with the acceleration-like variable ``a``:

.. math::
    x_{n+1} = x_n + h\\dot x_n + h^2(\\tfrac12 - \\beta) a_n + h^2\\beta a_{n+1},\\quad
    \\dot x_{n+1} = \\dot x_n + h(1-\\gamma) a_n + h\\gamma a_{n+1},

    (1-\\alpha_m) a_{n+1} + \\alpha_m a_n = (1-\\alpha_f)\\ddot x_{n+1} + \\alpha_f \\ddot x_n,

with ``alpha_m = (2 rho - 1)/(rho + 1)``, ``alpha_f = rho/(rho + 1)``, ``gamma = 1/2 + alpha_f -
alpha_m``, ``beta = (gamma + 1/2)²/4`` from the spectral radius at infinity ``rho_inf``
(1: no numerical damping, the trapezoidal rule; 0: asymptotic annihilation).  Each step is a
(modified) Newton iteration on ``ẍ_{n+1}`` with the iteration matrix
``M + h γ c C + h² β c K`` (``c = (1 − α_f)/(1 − α_m)``) of the tangent ``(M, C, K)`` at the
predicted state, re-evaluated when the caller asks.

Hand-written because no library integrates such a residual (the peers that would, Exudyn, are
test-only); the two callers differ only in their residual, tangent and convergence test.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cranktrain.errors import SolverError
from cranktrain.progress import progress


def parameters(rho_inf: float) -> tuple[float, float, float, float]:
    """``(alpha_m, alpha_f, gamma, beta)`` of spectral radius at infinity `rho_inf` in [0, 1]."""
    if not 0.0 <= rho_inf <= 1.0:
        raise SolverError(f"generalized-alpha: rho_inf must lie in [0, 1], got {rho_inf}")
    am = (2 * rho_inf - 1) / (rho_inf + 1)
    af = rho_inf / (rho_inf + 1)
    gamma = 0.5 + af - am
    beta = 0.25 * (gamma + 0.5) ** 2
    return am, af, gamma, beta


def integrate_steps(
    residual: Callable,
    tangent: Callable,
    converged: Callable,
    x: np.ndarray,
    xd: np.ndarray,
    xdd: np.ndarray,
    times: np.ndarray,
    step: float,
    *,
    rho_inf: float,
    max_iterations: int,
    refresh: Callable[[int, np.ndarray], bool],
    name: str,
    quiet: bool = True,
):
    """Step from the consistent state ``(x, ẋ, ẍ)`` at ``times[0]`` through ``times``, whose
    spacing is `step` ``h`` [s].

    Parameters
    ----------
    residual : callable ``(t, x, ẋ, ẍ) -> r``
    tangent : callable ``(t, x, ẋ, ẍ) -> (M, C, K)``
        ``∂r/∂ẍ``, ``∂r/∂ẋ``, ``∂r/∂x``, evaluated at the predicted state of a step.
    converged : callable ``(d, x, ẋ, ẍ) -> bool``
        Whether the Newton correction `d` of the accelerations is small enough at the state.
    refresh : callable ``(i, iterations) -> bool``
        Whether step `i` re-evaluates the iteration matrix (`iterations`: Newton iterations of
        the steps so far; step 0 must).
    name : str
        What is integrated, for the error of a Newton iteration that does not converge.

    Returns
    -------
    X, XD, XDD : (len(times), n) arrays; iterations : (len(times) - 1,) ints.
    """
    am, af, gamma, beta = parameters(rho_inf)
    h = step
    n_steps = len(times) - 1
    a = xdd.copy()
    X = np.empty((n_steps + 1, x.size))
    XD, XDD = np.empty_like(X), np.empty_like(X)
    X[0], XD[0], XDD[0] = x, xd, xdd
    iters = np.zeros(n_steps, dtype=int)
    c = (1 - af) / (1 - am)
    inverse = None
    S = None
    for i in progress(range(n_steps), desc="time steps", total=n_steps, quiet=quiet):
        t1 = times[i + 1]
        xdd1 = xdd.copy()
        if refresh(i, iters):
            Me, Ce, Ke = tangent(t1, x + h * xd + h * h * 0.5 * a, xd + h * a, xdd1)
            S = Me + (h * gamma * c) * Ce + (h * h * beta * c) * Ke
            inverse = np.linalg.inv(S) if x.size <= 400 else None
        for it in range(max_iterations):  # noqa: B007 (count used after the loop)
            a1 = (af * xdd + (1 - af) * xdd1 - am * a) / (1 - am)
            x1 = x + h * xd + h * h * ((0.5 - beta) * a + beta * a1)
            xd1 = xd + h * ((1 - gamma) * a + gamma * a1)
            r = residual(t1, x1, xd1, xdd1)
            d = -(inverse @ r) if inverse is not None else -np.linalg.solve(S, r)
            xdd1 = xdd1 + d
            if converged(d, x1, xd1, xdd1):
                break
        else:
            raise SolverError(f"{name}: Newton did not converge at t = {t1:.6g} s")
        iters[i] = it + 1
        a1 = (af * xdd + (1 - af) * xdd1 - am * a) / (1 - am)
        x = x + h * xd + h * h * ((0.5 - beta) * a + beta * a1)
        xd = xd + h * ((1 - gamma) * a + gamma * a1)
        xdd, a = xdd1, a1
        X[i + 1], XD[i + 1], XDD[i + 1] = x, xd, xdd
    return X, XD, XDD, iters
