"""Free crank rotation: flywheel inertia and a load torque, the speed fluctuates (run-up too).

The constant-speed model (:mod:`.model`) prescribes the turning frame's angle ``omega t``.  Here
the frame is attached to the flywheel (its reference point's twist stays zero in the frame, as
before) and its angle ``theta`` becomes one more coordinate.  With the floating-frame kinetic
energy of the crankshaft (:mod:`.bodies`),

.. math::
    T = \\tfrac12 \\dot q^T M_r \\dot q + \\omega \\dot q^T (s + \\tfrac12 G q)
        + \\tfrac12 \\omega^2 J(q),\\qquad J(q) = J_0 + 2 f_c^T q + q^T M_c q,

the angular momentum about the crank axis is ``L = ∂T/∂ω = (s + G q/2)^T q̇ + ω J(q)``, and
Lagrange's equation of ``theta`` for crankshaft plus flywheel (inertia ``J_f``) reads

.. math::
    (s + \\tfrac12 G q)^T \\ddot q + (J(q) + J_f)\\,\\alpha + 2\\omega (f_c + M_c q)^T \\dot q
      = \\tau_{ext} - T_{load}(\\omega),

with ``tau_ext`` the moment of the rod, spring and film forces on the crankshaft about the
axis (:meth:`~.model.CrankTrainModel.residual_at`) and the load torque
``T_load = T_0 + c ω|ω|`` (constant, plus a dyno/propeller law; positive resists rotation; a
negative ``T_0`` drives).  The elastic rows get the Euler term ``alpha (s + G q / 2)`` and
the instantaneous speed in their gyroscopic, centrifugal and bearing terms; the rods and
pistons stay exact kinematic slaves (their inertia torque follows from the crankpin
acceleration, which contains ``alpha``).

The coordinates ``(q_free, theta)`` are integrated with the same generalized-α stepper as the
constant-speed solver (:mod:`.generalized_alpha`); the iteration matrix is a central-difference
Jacobian of the residual, evaluated in one vectorised call (all perturbed states at once).

Hand-written for the same reason as :mod:`.time_domain`: no library integrates this residual.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cranktrain.dynamics.multibody.generalized_alpha import integrate_steps, parameters
from cranktrain.dynamics.multibody.model import CrankTrainModel
from cranktrain.dynamics.multibody.time_domain import initial_state
from cranktrain.errors import SolverError


@dataclass(frozen=True)
class LoadDrive:
    """Flywheel inertia and load torque at the drive reference point.

    Parameters
    ----------
    flywheel_inertia : float
        J_f [kg m²] turning with the drive reference point (the flywheel), added to the
        crankshaft's own polar inertia (which the reduced body carries).
    load_torque : float
        T_0 [N m], resisting (positive opposes the rotation); negative: a driving torque.
    quadratic : float
        c [N m s²] of the speed-dependent part ``c ω|ω|`` (dyno / propeller law), >= 0.
    """

    flywheel_inertia: float
    load_torque: float = 0.0
    quadratic: float = 0.0

    def __post_init__(self) -> None:
        if not self.flywheel_inertia >= 0:
            raise SolverError(f"flywheel inertia must be >= 0, got {self.flywheel_inertia}")
        if not self.quadratic >= 0:
            raise SolverError(f"load torque coefficient must be >= 0, got {self.quadratic}")

    def torque(self, omega) -> np.ndarray:
        """Load torque [N m] at crank speed omega [rad/s] (positive resisting)."""
        w = np.asarray(omega, dtype=float)
        return self.load_torque + self.quadratic * w * np.abs(w)


@dataclass(frozen=True)
class DriveResult:
    """Time history with a free crank rotation.

    t : (N,) [s]; q, qd, qdd : (N, n) full reduced coordinates in the turning frame;
    angle, speed, acceleration : (N,) of the flywheel [rad, rad/s, rad/s²];
    newton_iterations : (N-1,) per step.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    angle: np.ndarray
    speed: np.ndarray
    acceleration: np.ndarray
    newton_iterations: np.ndarray


def spin_residual(model: CrankTrainModel, drive: LoadDrive, theta, omega, alpha, q, qd, qdd):
    """Full elastic rows (N, n) and the rotation row (N,) [N m] of the free crank train
    (see the module docstring); zero on a solution."""
    b = model.body
    q, qd, qdd = (np.atleast_2d(a) for a in (q, qd, qdd))
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    alpha = np.atleast_1d(np.asarray(alpha, dtype=float))
    rows, tau = model.residual_at(theta, omega, alpha, q, qd, qdd)
    q, qd, qdd = q[:, : b.n], qd[:, : b.n], qdd[:, : b.n]  # crankshaft (rods follow it)
    Gq = q @ b.gyroscopic.T
    J = b.spin_inertia + 2 * q @ b.centrifugal_load + np.einsum("ti,ij,tj->t", q, b.centrifugal, q)
    spin = np.einsum("ti,ti->t", b.spin_momentum + 0.5 * Gq, qdd)
    spin += (J + drive.flywheel_inertia) * alpha
    spin += 2 * omega * np.einsum("ti,ti->t", b.centrifugal_load + q @ b.centrifugal, qd)
    spin += drive.torque(omega) - tau
    return rows, spin


def integrate_drive(
    model: CrankTrainModel,
    drive: LoadDrive,
    duration: float,
    step: float,
    theta0: float = 0.0,
    omega0: float | None = None,
    rho_inf: float = 0.9,
    q0: np.ndarray | None = None,
    qd0: np.ndarray | None = None,
    newton_tol: float = 1e-9,
    max_iterations: int = 30,
    tangent_interval: int = 8,
    quiet: bool = True,
) -> DriveResult:
    """Integrate the free crank train over ``duration`` [s] with a fixed ``step`` [s].

    Parameters
    ----------
    model : CrankTrainModel
        Its ``omega`` is only used for the initial state (quasi-static deflection at the
        initial speed).
    drive : LoadDrive
    theta0, omega0 : float
        Initial flywheel angle [rad] and speed [rad/s] (default ``model.omega``).
    rho_inf, newton_tol, max_iterations, tangent_interval
        As in :func:`~.time_domain.integrate`.
    q0, qd0 : (n_free,) arrays, optional
        Initial free coordinates; default the rigid motion plus the quasi-static deflection
        of the constant-speed model at ``omega0`` (``model.omega`` must equal it then).
    """
    if step <= 0 or duration <= 0:
        raise SolverError("duration and step must be positive")
    w0 = model.omega if omega0 is None else float(omega0)
    f = model.free
    nf = f.size
    if q0 is None or qd0 is None:
        if w0 != model.omega:
            raise SolverError("give q0 and qd0, or build the model at the initial speed omega0")
        t_init = theta0 / w0 if w0 > 0 else 0.0
        qi, qdi = initial_state(model, t_init, step)
        q0 = qi if q0 is None else q0
        qd0 = qdi if qd0 is None else qd0
    parameters(rho_inf)  # a bad rho_inf is refused before any work
    full = model.expand

    def res(x, xd, xdd):
        """Residual of the free rows and the rotation row for stacked states (N, nf + 1)."""
        rows, spin = spin_residual(
            model,
            drive,
            x[:, -1],
            xd[:, -1],
            xdd[:, -1],
            full(x[:, :nf]),
            full(xd[:, :nf]),
            full(xdd[:, :nf]),
        )
        return np.concatenate([rows[:, f], spin[:, None]], axis=1)

    m = nf + 1

    def jacobians(x, xd, xdd):
        """dr/dx, dr/dẋ by forward differences and dr/dẍ exactly (the residual is affine in
        the accelerations: the slider force is affine in the crankpin acceleration), all in
        one vectorised call."""
        scale_q = max(np.max(np.abs(x[:nf])), 1e-9)
        hs = np.full(m, 1e-6 * scale_q)
        hs[-1] = 1e-6
        hd = hs * max(abs(xd[-1]), 1.0)
        eye = np.eye(m)
        X = np.tile(x, (3 * m + 1, 1))
        XD = np.tile(xd, (3 * m + 1, 1))
        XDD = np.tile(xdd, (3 * m + 1, 1))
        X[1 : m + 1] += eye * hs
        XD[m + 1 : 2 * m + 1] += eye * hd
        XDD[2 * m + 1 :] += eye
        r = res(X, XD, XDD)
        K = ((r[1 : m + 1] - r[0]) / hs[:, None]).T
        C = ((r[m + 1 : 2 * m + 1] - r[0]) / hd[:, None]).T
        M = (r[2 * m + 1 :] - r[0]).T
        return M, C, K

    x = np.concatenate([np.asarray(q0, dtype=float), [theta0]])
    xd = np.concatenate([np.asarray(qd0, dtype=float), [w0]])
    # initial accelerations: solve the residual for xdd (affine in xdd)
    z = np.zeros(m)
    M0, _, _ = jacobians(x, xd, z)
    xdd = np.linalg.solve(M0, -res(x[None], xd[None], z[None])[0])
    n_steps = round(duration / step)
    h = step
    ts = h * np.arange(n_steps + 1)

    def converged(d, x1, xd1, xdd1):
        sq = max(np.max(np.abs(xdd1[:nf])), xd1[-1] ** 2 * np.max(np.abs(x1[:nf])), 1e-300)
        sp = max(abs(xdd1[-1]), xd1[-1] ** 2, 1e-12)
        return np.max(np.abs(d[:nf])) <= newton_tol * sq and abs(d[-1]) <= newton_tol * sp

    X, XD, XDD, iters = integrate_steps(
        lambda t, x, xd, xdd: res(x[None], xd[None], xdd[None])[0],
        lambda t, x, xd, xdd: jacobians(x, xd, xdd),
        converged,
        x,
        xd,
        xdd,
        ts,
        h,
        rho_inf=rho_inf,
        max_iterations=max_iterations,
        refresh=lambda i, iters: i % tangent_interval == 0 or (i > 0 and iters[i - 1] > 4),
        name="free drive",
        quiet=quiet,
    )
    return DriveResult(
        t=ts,
        q=full(X[:, :nf]),
        qd=full(XD[:, :nf]),
        qdd=full(XDD[:, :nf]),
        angle=X[:, -1].copy(),
        speed=XD[:, -1].copy(),
        acceleration=XDD[:, -1].copy(),
        newton_iterations=iters,
    )
