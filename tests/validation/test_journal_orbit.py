"""Dynamically loaded journal bearing (mobility method on the finite Reynolds film) against
published tables and closed forms none of which come from our code.

References:

* steady load: Raimondi & Boyd (1958), ASLE Trans. 1, full 360° bearing, Reynolds condition:
  Sommerfeld number and friction variable (R/c) f at L/D = 1/2 (the values of
  ``test_reynolds_bearing``: Hamrock, *Fundamentals of Fluid Film Lubrication*; Shigley ch. 12).
  A constant load at constant speed must give the orbit of one point at R&B's eccentricity.
* short-bearing pure squeeze: the short-bearing Reynolds equation (Ocvirk's approximation,
  circumferential flow dropped) of a journal moving along the line of centres integrates in
  closed form over the width to ``p = 6 mu c eps_dot cos(psi) (L²/4 - z²) / h³`` where
  positive (the squeeze half of the film), and to the load
  ``W = (mu R L³ / c²) eps_dot J(eps)``, ``J = ∫_{-π/2}^{π/2} cos² psi / (1 - eps cos psi)³ dpsi``;
  under a constant load from rest the time from eps_0 to eps_1 is
  ``t = mu R L³ / (c² W) ∫ J d eps``.
* a load rotating at half the journal speed carries nothing (Reynolds' right-hand side has
  ``omega - 2 phi_dot``): the journal whirls with it and squeezes the film as without rotation,
  on the same eps(t).
* turning load and surfaces: a load of constant size turning at ``w_L`` on a journal at
  ``w_j`` in a shell at ``w_b`` is carried like a steady load at ``|w_j + w_b - 2 w_L|``
  (Booker 1965; Hamrock, *Fundamentals of Fluid Film Lubrication*, dynamically loaded
  journal bearings), checked against R&B's steady eccentricity;
* short-bearing rotation (Ocvirk 1952): a steady load at L/D = 1/16 against
  ``OcvirkBearing.load_capacity``, the closed-form short-bearing capacity.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from cranktrain.dynamics.multibody.bearings import OcvirkBearing
from cranktrain.dynamics.multibody.journal_orbit import DynamicBearing, squeeze_mobility
from cranktrain.dynamics.multibody.reynolds_bearing import FiniteJournalBearing
from cranktrain.errors import SolverError

R, C, MU, OMEGA = 0.025, 30e-6, 0.01, 400.0
N_SAMPLES = 360

# Raimondi & Boyd (1958), L/D = 1/2: eps -> (S, (R/c) f)
RAIMONDI_BOYD_HALF = {0.4: (0.779, 17.0), 0.8: (0.0923, 3.26)}


def _times(omega=OMEGA, cycle=4 * math.pi):
    return np.arange(N_SAMPLES) * (cycle / omega) / N_SAMPLES


@pytest.mark.parametrize("eps", sorted(RAIMONDI_BOYD_HALF))
def test_steady_load_gives_raimondi_boyd_eccentricity_and_friction(eps):
    S, f_var = RAIMONDI_BOYD_HALF[eps]
    L = R  # L/D = 1/2
    W = MU * OMEGA / (2 * math.pi) * (R / C) ** 2 * 2 * R * L / S
    b = DynamicBearing(R, L, C, MU)
    load = np.tile([0.3 * W, -math.sqrt(0.91) * W], (N_SAMPLES, 1))
    o = b.orbit(_times(), load, OMEGA)
    # measured: eps +0.73 % (0.4) and -0.05 % (0.8) from R&B; the orbit is one point
    assert np.ptp(o.eccentricity_ratio) < 1e-6
    assert o.eccentricity_ratio[0] == pytest.approx(eps, rel=0.01)
    # friction variable (R/c) f = (R/c) |T| / (R W): measured -0.12 % (0.4), -0.25 % (0.8)
    assert (R / C) * abs(o.friction_torque[0]) / (R * W) == pytest.approx(f_var, rel=0.01)
    assert o.friction_power[0] == pytest.approx(-o.friction_torque[0] * OMEGA, rel=1e-12)
    # and the film of the Reynolds solver at that state carries the load (the table's
    # interpolation error: measured 4e-6 and 9e-6 of W; peak pressure 1.3e-4 and 3e-5)
    x = o.eccentricity[0] / C
    sol = FiniteJournalBearing(R, L, C, MU, 96, 12).solve(
        float(np.hypot(*x)), OMEGA, math.atan2(x[1], x[0])
    )
    assert np.hypot(*(sol.force + load[0])) < 5e-5 * W
    assert o.p_max[0] == pytest.approx(sol.p_max, rel=1e-3)


@pytest.mark.parametrize(
    ("journal", "shell", "load"),
    [(1.0, 0.0, 1.0), (0.6, 0.4, 0.0), (0.7, 0.3, 1.0)],
    ids=["load-turning-with-journal", "journal-and-shell-turning", "both-and-load-turning"],
)
def test_equivalent_speed_of_turning_surfaces_and_load(journal, shell, load):
    # a load of constant size turning at w_L on a journal at w_j in a shell at w_b is carried
    # like a steady load at the speed |w_j + w_b - 2 w_L| (Booker 1965; Hamrock, the chapter on
    # dynamically loaded bearings): the journal circles at the steady eccentricity, R&B's 0.8
    S, _ = RAIMONDI_BOYD_HALF[0.8]
    w_eq = abs(journal + shell - 2 * load) * OMEGA
    assert w_eq == pytest.approx(OMEGA)
    W = MU * w_eq / (2 * math.pi) * (R / C) ** 2 * 2 * R * R / S
    rate = (load - shell) * OMEGA  # of the load in the shell frame; one turn is the period
    t = np.arange(N_SAMPLES) * (2 * math.pi / abs(rate)) / N_SAMPLES
    th = rate * t
    o = DynamicBearing(R, R, C, MU).orbit(
        t, W * np.column_stack([np.cos(th), np.sin(th)]), journal * OMEGA, shell * OMEGA
    )
    # measured -0.047 % in all three, the steady case's figure (and constant to 1e-6)
    np.testing.assert_allclose(o.eccentricity_ratio, 0.8, rtol=0.002)


def test_mobility_table_interpolation_against_direct_film_solutions():
    mob = squeeze_mobility(0.5)
    film = FiniteJournalBearing(1.0, 1.0, 1.0, 1.0, 96, 12)
    rng = np.random.default_rng(7)
    worst_v = worst_p = 0.0
    for e, a in zip(rng.uniform(0.02, 0.97, 12), rng.uniform(-math.pi, math.pi, 12), strict=True):
        s = film.solve(e, 0.0, 0.0, eps_dot=math.cos(a), phi_dot=math.sin(a) / e)
        alpha, v = mob.velocity(e, math.atan2(s.force[1], s.force[0]))
        worst_v = max(worst_v, abs(v * math.hypot(*s.force) / film.width - 1))
        worst_v = max(worst_v, abs((alpha - a + math.pi) % (2 * math.pi) - math.pi))
        worst_p = max(worst_p, abs(mob.peak_pressure(e, a) / s.p_max - 1))
    # measured over 30 random points: mobility within 1.0 %, peak pressure 2.3 %
    assert worst_v < 0.012
    assert worst_p < 0.03


def _squeeze_time(eps0, eps1, L, W):
    def J(e):
        return quad(
            lambda p: math.cos(p) ** 2 / (1 - e * math.cos(p)) ** 3, -math.pi / 2, math.pi / 2
        )[0]

    return MU * R * L**3 / (C**2 * W) * quad(J, eps0, eps1)[0]


@pytest.mark.parametrize("whirl", [False, True])
def test_short_bearing_pure_squeeze_time_and_half_speed_whirl(whirl):
    L = 2 * R / 16  # L/D = 1/16
    W = 2.0
    b = DynamicBearing(R, L, C, MU)
    t_ref = _squeeze_time(0.2, 0.8, L, W)
    t = np.linspace(0.0, 2 * t_ref, N_SAMPLES, endpoint=False)
    if whirl:  # journal at omega, load turning at omega / 2 about +z: the same squeeze
        omega = 8 * math.pi / (2 * t_ref)  # the load turns twice over the samples
        th = 0.5 * omega * t
        load = W * np.column_stack([np.cos(th), np.sin(th)])
        x = b.trajectory(t, load, omega, 0.0, [0.2, 0.0])
        # in the frame of the load
        x = np.column_stack(
            [
                x[:, 0] * np.cos(th) + x[:, 1] * np.sin(th),
                -x[:, 0] * np.sin(th) + x[:, 1] * np.cos(th),
            ]
        )
    else:
        load = np.tile([W, 0.0], (N_SAMPLES, 1))
        x = b.trajectory(t, load, 0.0, 0.0, [0.2, 0.0])
    eps = np.hypot(x[:, 0], x[:, 1])
    assert np.max(np.abs(x[:, 1])) < 1e-6  # along the load line
    t_sim = np.interp(0.8, eps, t)
    # measured -0.95 % with and without the whirl (the finite film carries 0.3-3 % less than
    # the short theory, which drops the circumferential flow: the squeeze is faster)
    assert t_sim == pytest.approx(t_ref, rel=0.015)


def test_short_bearing_steady_load_matches_ocvirk_capacity():
    L = 2 * R / 16
    ock = OcvirkBearing("j", R, L, C, MU)
    W = float(ock.load_capacity(0.6, OMEGA))
    o = DynamicBearing(R, L, C, MU).orbit(_times(), np.tile([0.0, -W], (N_SAMPLES, 1)), OMEGA)
    # measured +0.20 % (the finite film carries a little less than the short theory), the
    # attitude angle -0.0012 rad
    assert o.eccentricity_ratio[0] == pytest.approx(0.6, rel=0.005)
    phi = math.atan2(math.pi * math.sqrt(1 - 0.36), 4 * 0.6)  # attitude, ahead of the load
    assert o.h_min_angle[0] == pytest.approx(-math.pi / 2 + phi, abs=0.003)


def _big_end_like_load(t, omega):
    """A four-stroke-like load: a firing pulse once per cycle on top of inertia at 1x and 2x."""
    th = omega * t
    fire = 20e3 * np.exp(-(((th % (4 * math.pi)) - 0.3) ** 2) / 0.15)
    fx = 3e3 * np.sin(th) + 1e3 * np.sin(2 * th)
    fy = -fire + 4e3 * np.cos(th) + 1.5e3 * np.cos(2 * th)
    return np.column_stack([fx, fy])


def test_dynamic_orbit_is_periodic_and_carries_the_load():
    L = R  # L/D = 1/2
    t = _times()
    load = _big_end_like_load(t, OMEGA)
    shell = 0.25 * OMEGA * np.cos(OMEGA * t)  # a rod-like oscillating shell
    b = DynamicBearing(R, L, C, MU)
    o = b.orbit(t, load, OMEGA, shell)
    assert o.periodicity < 1e-6
    assert 0.6 < np.max(o.eccentricity_ratio) < 0.8  # measured 0.696
    # a second cycle from the closed orbit reproduces it
    x = b.trajectory(t, load, OMEGA, shell, o.eccentricity[0] / C, cycles=2)
    assert np.max(np.abs(x[N_SAMPLES:] - o.eccentricity / C)) < 5e-6  # measured 1e-6
    # at orbit states the Reynolds solver's film force equals -load and its friction torque
    # ours (Couette + half the film moment): checks the squeeze velocities and the torque
    film = FiniteJournalBearing(R, L, C, MU, 96, 12)
    om = OMEGA - shell
    dx = np.gradient(o.eccentricity / C, t, axis=0)
    for i in (5, 100, 200, 300):
        xi = o.eccentricity[i] / C
        e = float(np.hypot(*xi))
        er = xi / e
        et = np.array([-er[1], er[0]])
        v = dx[i]
        sol = film.solve(e, om[i], math.atan2(er[1], er[0]), eps_dot=v @ er, phi_dot=(v @ et) / e)
        W = math.hypot(*load[i])
        # measured 1.6e-5 .. 5.6e-3 of |W| (the table and the finite-difference rate, worst
        # on the firing pulse), torque 3e-5 .. 5.5e-4
        assert np.hypot(*(sol.force + load[i])) < 0.01 * W, i
        assert o.friction_torque[i] == pytest.approx(sol.friction_torque, rel=1e-3), i
        # energy: the viscous dissipation of that film, integrated from its pressure field,
        # is the friction power plus the squeeze power -F . de/dt (F = -load)
        squeeze = float(load[i] @ (C * v))
        # measured 3e-4 .. 1.2e-3 (finite differences of the film field), the squeeze power
        # 3 .. 84 % of the dissipation
        assert _dissipation(sol, MU, om[i] * R, C, e) == pytest.approx(
            o.friction_power[i] + squeeze, rel=3e-3
        ), i
    # friction energy over the cycle: the mean power times the period
    period = t[-1] + t[1]
    energy = np.trapezoid(np.append(o.friction_power, o.friction_power[0]), np.append(t, period))
    assert energy == pytest.approx(o.mean_friction_power * period, rel=1e-3)


def _dissipation(sol, mu, U, c, eps):
    """Viscous dissipation [W] of a film solution: the integral of the Couette plus Poiseuille
    dissipation ``mu U² / h + h³ |grad p|² / (12 mu)`` over the bearing (whole clearance
    sheared, as the friction model), by central differences of the solver's pressure."""
    p, psi, z = sol.pressure, sol.psi, sol.z
    dpsi, dz = 2 * math.pi / psi.size, z[1] - z[0]
    radius = R
    h = c * (1 - eps * np.cos(psi))[:, None]
    grad2 = ((np.roll(p, -1, 0) - np.roll(p, 1, 0)) / (2 * dpsi * radius)) ** 2
    grad2 = grad2 + np.gradient(p, dz, axis=1) ** 2
    wz = np.full(z.size, dz)
    wz[[0, -1]] = dz / 2
    return float(np.sum((mu * U**2 / h + h**3 * grad2 / (12 * mu)) * radius * dpsi * wz))


def test_orbit_refuses_bad_input():
    with pytest.raises(SolverError, match="clearance"):
        DynamicBearing(R, R, -1.0, MU)
    b = DynamicBearing(R, R, C, MU)
    with pytest.raises(SolverError, match="time samples"):
        b.orbit([0.0, 0.0, 1.0, 2.0], np.zeros((4, 2)), OMEGA)
