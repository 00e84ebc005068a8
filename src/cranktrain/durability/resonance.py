"""Is a periodic steady state dominated by a resonance?  The check behind every durability speed.

A fatigue safety factor at one speed is only as good as the dynamic response it comes from.
Near a resonance, harmonic ``k`` of the cycle frequency lies close to a natural frequency
``f_j`` of the crank train as it runs (bearings holding the journals, the drive holding the
twist, rod and piston masses cycle-averaged), and the response of mode ``j`` is the static one
times the single-degree-of-freedom amplification

.. math::  A = \\frac{1}{\\sqrt{(1 - r^2)^2 + (2 \\zeta_j r)^2}}, \\qquad r = \\frac{k \\Omega}{\\omega_j},

(e.g. Inman, *Engineering Vibration*, 4th ed., §2.2), with ``zeta_j`` the modal damping ratio.
Without damping ``A`` is bounded only by how close the speed happens to fall to resonance: a
sweep then returns safety factors that depend on its speed grid, not on the engine (issue 9
follow-up: averaging spiders moved the held first bending mode of the draft three-cylinder
crankshaft to 602 Hz, right onto engine orders 9 and 9.5 at 4000 and 3800 rpm: safety factors
0.41 and 0.60, undamped; 1.63 and 2.47 with 2 % modal damping).

:func:`resonance_check` looks at every harmonic carrying at least :data:`MIN_SHARE` of the
alternating strain energy: the natural mode that carries it, the frequency ratio, the mode's
damping ratio and ``A``; it reports the most amplified resonant one, else the dominant harmonic.  Natural frequencies and modes come from the cycle-averaged tangent ``(K̄, M̄, C̄)`` of the
solved model, the same matrices the harmonic-balance preconditioner inverts; gyroscopic terms
(skew) do not enter ``zeta_j`` and are neglected in ``f_j`` (the draft crankshaft's first held
modes move by < 0.5 % between 1000 and 4000 rpm, measured).

Hand-written: a few lines of dense linear algebra on the small reduced model.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

#: A harmonic counts as resonant when it carries at least this share of the alternating strain
#: energy and its mode is amplified at least :data:`MIN_AMPLIFICATION` times.
MIN_SHARE = 0.1
#: 10: within ~5 % of resonance, or a damping ratio below 5 % at resonance.
MIN_AMPLIFICATION = 10.0
#: Damping ratios below this count as undamped.
UNDAMPED = 1e-6


class ResonanceWarning(UserWarning):
    """The steady state at a speed is dominated by an (undamped) resonance."""


@dataclass(frozen=True)
class ResonanceCheck:
    """Resonance content of one periodic steady state.

    Attributes
    ----------
    harmonic : int
        Harmonic ``k >= 1`` of the cycle frequency: the most amplified resonant one, else the
        one with the largest share of the alternating strain energy (0 if there is no
        alternating response).
    order : float
        Its engine order (harmonic frequency / crank speed; ``k / 2`` for a four-stroke).
    frequency : float
        Its frequency ``k Omega / 2 pi`` [Hz].
    share : float
        Its share of the alternating strain energy, sum over ``k >= 1`` [-].
    natural_frequency : float
        Undamped natural frequency [Hz] of the mode carrying most of that harmonic's energy.
    mode : int
        Index of that mode (0 = lowest) among the held crank train's modes.
    frequency_ratio : float
        ``r = frequency / natural_frequency``.
    damping_ratio : float
        Modal damping ratio ``zeta`` of that mode (0: undamped).
    amplification : float
        ``A(r, zeta)`` (inf when undamped at exact resonance).
    resonant : bool
        ``share >= MIN_SHARE`` and ``amplification >= MIN_AMPLIFICATION``.
    """

    harmonic: int
    order: float
    frequency: float
    share: float
    natural_frequency: float
    mode: int
    frequency_ratio: float
    damping_ratio: float
    amplification: float
    resonant: bool

    @property
    def undamped(self) -> bool:
        return self.damping_ratio < UNDAMPED

    def message(self, speed: float) -> str:
        """One line for a warning or a report, at crank speed `speed` [rad/s]."""
        rpm = speed * 30 / math.pi
        return (
            f"{rpm:.0f} rpm: engine order {self.order:g} ({self.frequency:.1f} Hz) carries "
            f"{100 * self.share:.0f} % of the alternating strain energy, {self.frequency_ratio:.4f} "
            f"times the natural frequency {self.natural_frequency:.1f} Hz of mode "
            f"{self.mode + 1} (damping ratio {self.damping_ratio:.3g}, amplification "
            f"{self.amplification:.3g})"
        )


def amplification(ratio: float, damping_ratio: float) -> float:
    """Single-degree-of-freedom dynamic amplification ``A(r, zeta)`` (see the module docstring)."""
    den = math.hypot(1.0 - ratio * ratio, 2.0 * damping_ratio * ratio)
    return math.inf if den == 0.0 else 1.0 / den


def averaged_tangent(model, steady, oversampling: int = 4):
    """Cycle-averaged ``(M̄, C̄, K̄)`` of `model` on its free coordinates at the steady state."""
    from cranktrain.dynamics.multibody.bearings import OcvirkBearing
    from cranktrain.dynamics.multibody.steady_state import mean_linear_parts

    f = model.free
    n_fine = oversampling * steady.q.shape[0]
    t = steady.period * np.arange(n_fine) / n_fine
    q, qd, qdd = steady.sample(t)
    if any(isinstance(b, OcvirkBearing) for b in model.bearings):
        Me, Ce, Ke = model.linearisation(t, q, qd, qdd)
        return tuple(A[:, f][:, :, f].mean(0) for A in (Me, Ce, Ke))
    return mean_linear_parts(model, t, q, qd, qdd)


def resonance_check(
    model,
    steady,
    cycle_angle: float,
    *,
    min_share: float = MIN_SHARE,
    min_amplification: float = MIN_AMPLIFICATION,
) -> ResonanceCheck:
    """Resonance content of the periodic steady state `steady` of `model`.

    Parameters
    ----------
    model : cranktrain.dynamics.multibody.model.CrankTrainModel
    steady : cranktrain.dynamics.multibody.steady_state.SteadyResult
        Its periodic steady state.
    cycle_angle : float
        Crank angle of one period [rad] (4 pi four-stroke).
    min_share, min_amplification : float
        Thresholds of ``resonant``.

    Returns
    -------
    ResonanceCheck
    """
    f = model.free
    Mb, Cb, Kb = averaged_tangent(model, steady)
    Mb, Cb, Kb = (0.5 * (A + A.T) for A in (Mb, Cb, Kb))  # C̄: skew gyroscopic part drops
    lam, phi = eigh(Kb, Mb)  # mass-normalised modes of the held, running crank train
    omega_n = np.sqrt(np.maximum(lam, 0.0))
    # strain energy per harmonic in the body's elastic stiffness (rigid motion has none)
    Q = steady.q[:, f]
    F = np.fft.rfft(Q, axis=0) / Q.shape[0]
    Kel = 0.5 * (model.body.stiffness + model.body.stiffness.T)[np.ix_(f, f)]
    energy = np.real(np.einsum("ki,ij,kj->k", F.conj(), Kel, F))[1:]
    Omega = 2 * np.pi / steady.period
    if energy.size == 0 or energy.sum() <= 0:
        return ResonanceCheck(0, 0.0, 0.0, 0.0, math.nan, -1, math.nan, math.nan, 1.0, False)
    shares = energy / energy.sum()

    def candidate(k: int) -> ResonanceCheck:
        # the mode carrying harmonic k's energy: modal coordinates eta = phi^T M̄ X_k
        eta = phi.T @ (Mb @ F[k])
        j = int(np.argmax(np.abs(eta) ** 2 * lam.clip(min=0.0)))
        w_k = k * Omega
        wn = omega_n[j]
        zeta = max(float(phi[:, j] @ Cb @ phi[:, j] / (2.0 * wn)), 0.0) if wn > 0 else 0.0
        r = w_k / wn if wn > 0 else math.inf
        amp = amplification(r, zeta)
        share = float(shares[k - 1])
        return ResonanceCheck(
            harmonic=k,
            order=k * 2 * math.pi / cycle_angle,
            frequency=w_k / (2 * math.pi),
            share=share,
            natural_frequency=float(wn / (2 * math.pi)),
            mode=j,
            frequency_ratio=float(r),
            damping_ratio=zeta,
            amplification=amp,
            resonant=bool(share >= min_share and amp >= min_amplification),
        )

    # the most amplified of the harmonics carrying at least min_share; else the dominant one
    strong = [candidate(k) for k in np.flatnonzero(shares >= min_share) + 1]
    resonant = [c for c in strong if c.resonant]
    if resonant:
        return max(resonant, key=lambda c: c.amplification)
    return candidate(int(np.argmax(energy)) + 1)


def warn_if_undamped_resonance(check: ResonanceCheck, speed: float) -> None:
    """:class:`ResonanceWarning` when `check` is resonant with an undamped mode: the response
    (and any safety factor from it) is then set by the speed grid, not by the engine."""
    if check.resonant and check.undamped:
        warnings.warn(
            check.message(speed) + ": undamped resonance, the stresses and safety factor at "
            "this speed are not meaningful; give the reduced body modal damping "
            "(cranktrain reduce --damping 0.02)",
            ResonanceWarning,
            stacklevel=2,
        )
