"""Finite-length plain journal bearing: the steady Reynolds equation by finite differences.

Incompressible, isoviscous, laminar film in a full 360° plain bearing of radius ``R``, width
``L`` and radial clearance ``c``, no oil groove, ambient (zero) pressure at both edges
``z = ±L/2``.  The journal turns at ``omega`` (the bearing is fixed) and its centre sits at
eccentricity ``e = eps c`` in the direction ``theta_e`` of block axes (as
:class:`~cranktrain.dynamics.multibody.bearings.OcvirkBearing`: the displacement of the
journal centre), moving with ``eps_dot`` radially and ``phi_dot`` (rate of ``theta_e``).

Film and equation.  With ``psi`` the angle around the bearing from the eccentricity direction
(in the direction of rotation) the film is ``h = c (1 - eps cos psi)`` (minimum
``h_min = c (1 - eps)`` at ``psi = 0``, i.e. in the direction of the displacement), and the
Reynolds equation (journal surface speed ``U = omega R``, squeeze ``dh/dt`` at a bearing-fixed
point) is

.. math::
    \\frac{1}{R^2}\\frac{\\partial}{\\partial\\psi}\\Big(h^3\\frac{\\partial p}{\\partial\\psi}\\Big)
    + \\frac{\\partial}{\\partial z}\\Big(h^3\\frac{\\partial p}{\\partial z}\\Big)
    = 6\\mu\\omega\\frac{\\partial h}{\\partial\\psi} + 12\\mu\\frac{\\partial h}{\\partial t},\\qquad
    \\frac{\\partial h}{\\partial t} = -c(\\dot\\varepsilon\\cos\\psi
    + \\varepsilon\\dot\\phi\\sin\\psi).

In ``H = h/c``, ``Z = z/L`` and ``p = (mu R²/c²) P`` it reads
``d/dpsi(H³ dP/dpsi) + (R/L)² d/dZ(H³ dP/dZ) = 6 eps (omega - 2 phi_dot) sin psi
- 12 eps_dot cos psi`` (so the squeeze terms are in the right-hand side and a whirl at
``phi_dot = omega/2`` carries nothing, as in the short-bearing theory).

Grid.  Uniform, cell-vertex: ``n_circumferential`` nodes around the (periodic) circumference and
``n_axial`` intervals over the half width ``0 <= Z <= 1/2`` — the problem is symmetric about the
mid-plane (no misalignment), so only half is solved, with ``dP/dZ = 0`` at ``Z = 0`` (a
half control volume there) and ``P = 0`` at the edge.  The conservative five-point stencil takes
``H³`` at the circumferential half-nodes from the exact film, so the scheme is second order
(observed order of the load 2.0 with the Gümbel condition, whose rupture lines fall on grid
nodes; 1.2-1.7 with the Reynolds condition, whose free boundary cuts the cells).  The defaults
(180 × 20: 2° by 1/40 of the width) give the load of an L/D = 1 bearing to 0.1 % at
``eps = 0.6`` and 0.17 % at 0.8 of the Richardson limit (the pressure spike narrows like
``1 - eps``: refine around above ``eps = 0.9``).

Cavitation (``cavitation=``):

* ``"reynolds"`` (default) — the Swift-Stieber / Reynolds condition in its proper form, the
  linear complementarity problem ``P >= 0``, ``A P - b >= 0``, ``P (A P - b) = 0`` (Christopherson's
  condition ``p >= 0`` with mass conservation across the rupture boundary, where
  ``p = dp/dn = 0``).  It is solved exactly by a primal-dual active-set iteration
  (Hintermüller, Ito & Kunisch, SIAM J. Optim. 13, 2003): solve the sparse linear system on the
  free (full-film) nodes with ``scipy.sparse.linalg.spsolve``, move nodes with ``P < 0`` to the
  cavitated set and cavitated nodes whose complementarity multiplier ``A P - b`` is negative back
  to the film, until the sets stop changing.  ``A`` is an M-matrix, for which the iteration
  terminates in finitely many steps at the exact discrete solution: about 20 from the Gümbel
  set (the rupture line moves a node per step), 4 from the set of the same problem on a grid
  3 × 2 coarser (nested iteration, used from 48 × 8 nodes up).  No relaxation factor or
  stopping tolerance as in projected SOR (Christopherson's method), which also converges slowly
  on the anisotropic grids of short bearings (``(R/L)²`` up to 100).
  Raimondi & Boyd (1958) used this boundary condition (film from the maximum thickness to
  where ``p = dp/dpsi = 0``).
* ``"gumbel"`` — half-Sommerfeld (Gümbel): the full-film solution with its negative pressures
  set to zero (the π-film of the short-bearing model; not mass conserving).
* ``"none"`` — full Sommerfeld, negative pressures kept (linear; for checks).

Friction.  Shear on the journal surface ``tau = mu U / h + (h / 2R) dp/dpsi`` (Couette plus
Poiseuille; the Petroff torque ``2 π mu omega R³ L / c`` is the concentric Couette part) in
the full film.  The cavitated zone (``p = 0``) carries no Poiseuille shear; its Couette shear is
``friction="full"`` (default): the whole clearance sheared, ``mu U / h`` — the assumption that
reproduces Raimondi & Boyd's tabulated friction variable (to < 2 %, L/D = 1 and 0.5,
eps = 0.1 .. 0.9), or ``friction="streamers"``: the oil runs in streamers that carry the Couette
flow ``U h_b / 2`` of the film at the rupture boundary ``h_b`` (last full-film node upstream on
the same axial line), filling the fraction ``h_b / h`` of the width and shearing
``(h_b / h) mu U / h`` (10-20 % less friction at high eps).  The friction variable is
``(R/c) f`` with ``f`` the journal friction force ``|T| / R`` over the load.

Outputs (:class:`FilmSolution`): film force on the journal (block axes), load ``W``, attitude
angle between load line and line of centres (in the direction of rotation), Sommerfeld number
``S = (mu N / P)(R/c)²`` with ``N = omega / 2π`` [rev/s] and ``P = W / (2 R L)``, minimum film and
its angle, peak pressure and its angle, friction torque, force and variable.
:meth:`FiniteJournalBearing.static_eccentricity` is the inverse problem: the eccentricity
vector at which the film carries a given steady load (a 2-D root find on the force balance).

Not wired into the multibody model yet; ``cranktrain run`` uses it for the dynamically loaded
main and big-end bearings through :mod:`~cranktrain.dynamics.multibody.journal_orbit`
(docs/dynamics.md).

Hand-written: the FD scheme and active set are short; the libraries for it (e.g. ROSS's
fluid-flow module) bring their own conventions and a projected SOR with tolerances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from cranktrain.errors import SolverError

CAVITATION = ("reynolds", "gumbel", "none")
FRICTION = ("streamers", "full")


@dataclass(frozen=True)
class FilmSolution:
    """Film of a :meth:`FiniteJournalBearing.solve`; SI units, angles in rad, block axes.

    ``pressure`` [Pa] is (n_circumferential, 2 n_axial + 1) on ``psi`` (from the eccentricity
    direction, in the direction of positive rotation) by ``z`` (-L/2 .. L/2)."""

    psi: np.ndarray
    z: np.ndarray
    pressure: np.ndarray
    force: np.ndarray  #: film force on the journal (2,) [N], block axes
    load: float  #: W = |force| [N]
    attitude_angle: float  #: from the load line (-force) to the line of centres, with rotation
    sommerfeld: float  #: (mu N / P)(R/c)², nan at omega = 0
    h_min: float  #: c (1 - eps) [m]
    h_min_angle: float  #: block-axes angle of the minimum film (the eccentricity direction)
    p_max: float  #: peak film pressure [Pa]
    p_max_angle: float  #: block-axes angle of the peak pressure
    friction_torque: float  #: film torque on the journal about +z [N m] (opposes omega)
    friction_force: float  #: |friction_torque| / R [N]
    friction_variable: float  #: (R/c) f, f = friction_force / load
    petroff_torque: float  #: 2 π mu |omega| R³ L / c [N m], concentric film
    cavitated_fraction: float  #: area fraction of the film with p = 0 (interior nodes)
    iterations: int  #: active-set iterations (0 without the Reynolds condition)


@dataclass(frozen=True)
class FiniteJournalBearing:
    """Plain 360° journal bearing of finite width: radius, width, clearance [m] (radial),
    viscosity [Pa s]; grid and models as in the module docstring."""

    radius: float
    width: float
    clearance: float
    viscosity: float
    n_circumferential: int = 180
    n_axial: int = 20
    cavitation: str = "reynolds"
    friction: str = "full"

    def __post_init__(self):
        if self.cavitation not in CAVITATION:
            raise ValueError(f"cavitation must be one of {CAVITATION}, not {self.cavitation!r}")
        if self.friction not in FRICTION:
            raise ValueError(f"friction must be one of {FRICTION}, not {self.friction!r}")
        if min(self.radius, self.width, self.clearance, self.viscosity) <= 0:
            raise ValueError("radius, width, clearance and viscosity must be positive")
        if self.n_circumferential < 8 or self.n_axial < 2:
            raise ValueError("grid too coarse (n_circumferential >= 8, n_axial >= 2)")

    # -- grid ---------------------------------------------------------------------------------
    @cached_property
    def _grid(self):
        n, m = self.n_circumferential, self.n_axial
        psi = 2 * math.pi * np.arange(n) / n
        dpsi = 2 * math.pi / n
        dZ = 0.5 / m
        # axial weights of the half-width trapezoid (the edge node, p = 0, is not an unknown)
        wz = np.full(m, dZ)
        wz[0] = dZ / 2
        # the axial second difference, rows scaled by the control-volume weights: symmetric
        main = np.full(m, 2.0)
        main[0] = 1.0
        off = np.full(m - 1, -1.0)
        Az = sp.diags([off, main, off], [-1, 0, 1], format="csr") / dZ
        return psi, dpsi, dZ, wz, Az

    def _system(self, eps: float):
        """Matrix A (an M-matrix) of ``-[d/dpsi(H³ d/dpsi) + (R/L)² d/dZ(H³ d/dZ)]`` times the
        control-volume areas, unknowns ordered psi fastest; film H at the nodes."""
        n = self.n_circumferential
        psi, dpsi, _, wz, Az = self._grid
        H = 1 - eps * np.cos(psi)
        Hh3 = (1 - eps * np.cos(psi + dpsi / 2)) ** 3  # at psi_{i+1/2}
        # periodic circumferential operator (times dpsi): -(Hh3_i (P_{i+1}-P_i) - Hh3_{i-1} (...))
        i = np.arange(n)
        j = (i + 1) % n
        rows = np.concatenate([i, i, j])
        cols = np.concatenate([i, j, i])
        vals = np.concatenate([(Hh3 + np.roll(Hh3, 1)), -Hh3, -Hh3]) / dpsi
        Apsi = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
        ratio = (self.radius / self.width) ** 2
        A = sp.kron(sp.diags(wz), Apsi) + ratio * sp.kron(Az, sp.diags(H**3 * dpsi))
        return A.tocsr(), H

    # -- solve --------------------------------------------------------------------------------
    def solve(
        self,
        eps: float,
        omega: float,
        direction: float = 0.0,
        eps_dot: float = 0.0,
        phi_dot: float = 0.0,
    ) -> FilmSolution:
        """Film at eccentricity ratio eps (0 <= eps < 1) in block-axes direction ``direction``
        [rad], journal speed omega [rad/s], squeeze velocities eps_dot [1/s] and phi_dot
        [rad/s] (rate of the eccentricity direction)."""
        eps = float(eps)
        if not 0 <= eps < 1:
            raise ValueError(f"eccentricity ratio {eps} outside [0, 1)")
        n, m = self.n_circumferential, self.n_axial
        psi, dpsi, dZ, wz, _ = self._grid
        A, H = self._system(eps)
        G = 6 * eps * (omega - 2 * phi_dot) * np.sin(psi) - 12 * eps_dot * np.cos(psi)
        b = -np.kron(wz, G * dpsi)
        nested = self.cavitation == "reynolds" and n >= 48 and m >= 8
        P = None if nested else spsolve(A.tocsc(), b)
        iterations = 0
        if self.cavitation == "gumbel":
            P = np.maximum(P, 0.0)
        elif self.cavitation == "reynolds":
            if not nested:
                cav0 = P <= 0
            else:
                # nested iteration: the cavitated set of the problem on a grid three times
                # coarser around and twice along (the active set then moves a few nodes, not
                # one node per step from the Gümbel set)
                coarse = replace(self, n_circumferential=n // 3, n_axial=m // 2)
                pc = coarse.solve(eps, omega, 0.0, eps_dot, phi_dot).pressure
                mc = coarse.n_axial
                Zc = np.linspace(0, 0.5, mc + 1)
                Zf = np.arange(m) * dZ
                pz = np.array([np.interp(Zf, Zc, row[mc:]) for row in pc])  # (nc, m)
                psic = 2 * math.pi * np.arange(coarse.n_circumferential) / coarse.n_circumferential
                pf = np.array(
                    [np.interp(psi, psic, col, period=2 * math.pi) for col in pz.T]
                )  # (m, n)
                cav0 = pf.ravel() <= 0
            P, iterations = _active_set(A, b, cav0)
        Ph = P.reshape(m, n).T  # (n, m): psi by Z = 0 .. 1/2 - dZ
        pscale = self.viscosity * self.radius**2 / self.clearance**2
        p_half = np.concatenate([Ph, np.zeros((n, 1))], axis=1) * pscale  # with the edge
        pressure = np.concatenate([p_half[:, :0:-1], p_half], axis=1)
        z = self.width * np.linspace(-0.5, 0.5, 2 * m + 1)

        # force on the journal: -∫ p n dA, n = (cos psi, sin psi) in the eccentricity frame
        RL = self.radius * self.width
        area = 2 * RL * dpsi * wz  # both halves
        F_r = -float(np.cos(psi) @ Ph @ area) * pscale
        F_t = -float(np.sin(psi) @ Ph @ area) * pscale
        ce, se = math.cos(direction), math.sin(direction)
        force = np.array([ce * F_r - se * F_t, se * F_r + ce * F_t])
        W = float(math.hypot(F_r, F_t))
        # attitude angle: from the load line (-F) to e, counted in the direction of rotation
        att = math.atan2(F_t, -F_r) if W > 0 else float("nan")
        if omega < 0:
            att = -att
        N = abs(omega) / (2 * math.pi)
        S = (
            self.viscosity * N / (W / (2 * RL)) * (self.radius / self.clearance) ** 2
            if W > 0 and omega != 0
            else float("nan")
        )

        # friction: shear on the journal, Couette (filled fraction in cavitation) + Poiseuille
        U = omega * self.radius
        cav = Ph <= 0.0 if self.cavitation != "none" else np.zeros(Ph.shape, dtype=bool)
        if self.friction == "streamers":
            fill = _film_fraction(H, cav, forward=omega >= 0)
        else:
            fill = np.ones_like(Ph)
        dpdpsi = (np.roll(Ph, -1, axis=0) - np.roll(Ph, 1, axis=0)) / (2 * dpsi) * pscale
        h = self.clearance * H[:, None]
        tau = fill * self.viscosity * U / h + h / (2 * self.radius) * dpdpsi
        # the edge line z = ±L/2 (ambient, full film): the neighbouring line's fraction
        tau_edge = fill[:, -1] * self.viscosity * U / h[:, 0]
        wz_edge = dZ / 2
        T_z = -self.radius * float(np.sum(tau @ wz + tau_edge * wz_edge) * 2 * RL * dpsi)
        F_f = abs(T_z) / self.radius
        f_var = (self.radius / self.clearance) * F_f / W if W > 0 else float("nan")
        petroff = 2 * math.pi * self.viscosity * abs(omega) * self.radius**3 * self.width
        petroff /= self.clearance

        k = int(np.argmax(Ph)) // m  # the row (psi) of the peak
        cavf = float(np.sum(cav[:, 1:] * wz[1:]) / np.sum(np.ones((n, 1)) * wz[1:]))
        return FilmSolution(
            psi=psi,
            z=z,
            pressure=pressure,
            force=force,
            load=W,
            attitude_angle=att,
            sommerfeld=S,
            h_min=self.clearance * (1 - eps),
            h_min_angle=float(direction),
            p_max=float(np.max(Ph) * pscale),
            p_max_angle=float(direction + psi[k]),
            friction_torque=T_z,
            friction_force=F_f,
            friction_variable=f_var,
            petroff_torque=petroff,
            cavitated_fraction=cavf,
            iterations=iterations,
        )

    def force(self, eccentricity, velocity, omega: float) -> np.ndarray:
        """Film force on the journal (2,) [N], block axes, for the journal-centre displacement
        and velocity (2,) [m, m/s] at journal speed omega (the OcvirkBearing.force convention,
        one state)."""
        e_vec = np.asarray(eccentricity, dtype=float)
        v_vec = np.asarray(velocity, dtype=float)
        e = float(np.hypot(*e_vec))
        if e > 0:
            er = e_vec / e
        else:
            vn = float(np.hypot(*v_vec))
            er = v_vec / vn if vn > 0 else np.array([1.0, 0.0])
        et = np.array([-er[1], er[0]])
        eps_dot = float(v_vec @ er) / self.clearance
        phi_dot = float(v_vec @ et) / e if e > 0 else 0.0
        sol = self.solve(
            e / self.clearance, omega, math.atan2(er[1], er[0]), eps_dot=eps_dot, phi_dot=phi_dot
        )
        return sol.force

    def static_eccentricity(
        self, load, omega: float, eps_max: float = 0.98, tol: float = 1e-10
    ) -> np.ndarray:
        """Journal-centre displacement (2,) [m], block axes, at which the film carries the
        steady ``load`` (2,) [N] (the force of the journal on the bearing) at speed omega != 0:
        the root of ``force(e) + load = 0`` in (log |force| / W, angle) over (eps, direction)
        (scipy.optimize.least_squares with eps bounded to [0, eps_max]), started from the
        short-bearing solution.  Raises SolverError if the film cannot carry the load there."""
        from scipy.optimize import least_squares

        load = np.asarray(load, dtype=float)
        W = float(np.hypot(*load))
        if W == 0:
            return np.zeros(2)
        if omega == 0:
            raise SolverError("a steady load needs a turning journal (omega = 0)")
        a_load = math.atan2(load[1], load[0])
        sgn = 1.0 if omega > 0 else -1.0

        def residual(x):
            sol = self.solve(x[0], omega, x[1])
            if sol.load == 0:
                return np.array([-50.0, 0.0])
            a_f = math.atan2(-sol.force[1], -sol.force[0])
            d = (a_f - a_load + math.pi) % (2 * math.pi) - math.pi
            return np.array([math.log(sol.load / W), d])

        # start: the short-bearing eccentricity for the load (its attitude angle), capped
        from cranktrain.dynamics.multibody.bearings import OcvirkBearing

        ock = OcvirkBearing("start", self.radius, self.width, self.clearance, self.viscosity)
        e0 = ock.static_eccentricity(load, abs(omega))
        eps0 = max(min(float(np.hypot(*e0)) / self.clearance, eps_max - 1e-3), 1e-3)
        phi0 = math.atan2(math.pi * math.sqrt(1 - eps0**2), 4 * eps0)
        x0 = np.array([eps0, a_load + sgn * phi0])
        res = least_squares(
            residual,
            x0,
            bounds=([0.0, -np.inf], [eps_max, np.inf]),
            xtol=tol,
            ftol=tol,
            gtol=tol,
            x_scale=[0.1, 0.1],
        )
        if np.max(np.abs(res.fun)) > 1e-6:
            raise SolverError(
                f"finite bearing: no eccentricity up to eps = {eps_max} carries {W:.4g} N at "
                f"{omega:.4g} rad/s (residual {np.max(np.abs(res.fun)):.2e})"
            )
        eps, ang = float(res.x[0]), float(res.x[1])
        return eps * self.clearance * np.array([math.cos(ang), math.sin(ang)])


def _active_set(A, b, cav, max_iterations: int = 200):
    """Primal-dual active-set solution of the LCP P >= 0, A P - b >= 0, P (A P - b) = 0 for an
    M-matrix A, started from the cavitated set ``cav`` (bool)."""
    cav = np.asarray(cav, dtype=bool)
    Acsr = A.tocsr()
    for it in range(1, max_iterations + 1):
        free = ~cav
        P = np.zeros_like(b)
        if np.any(free):
            idx = np.flatnonzero(free)
            P[idx] = spsolve(Acsr[idx][:, idx].tocsc(), b[idx])
        lam = Acsr @ P - b
        new = (free & (P < 0)) | (cav & (lam >= 0))
        if np.array_equal(new, cav):
            return np.maximum(P, 0.0), it
        cav = new
    raise SolverError(f"Reynolds cavitation: active set not settled in {max_iterations} steps")


def _film_fraction(H: np.ndarray, cav: np.ndarray, forward: bool = True) -> np.ndarray:
    """Filled fraction of the clearance (n, m): 1 in the full film, ``H_b / H`` in the
    cavitated zone, with H_b the film at the last full-film node upstream on the same axial
    line (upstream is decreasing psi for positive rotation, ``forward``)."""
    if not forward:
        return _film_fraction(H[::-1], cav[::-1])[::-1]
    n, m = cav.shape
    fill = np.ones(cav.shape)
    for j in range(m):
        c = cav[:, j]
        if not np.any(c) or np.all(c):
            continue
        start = int(np.flatnonzero(~c)[0])
        hb = H[start]
        for k in range(n):
            i = (start + k) % n
            if c[i]:
                fill[i, j] = min(1.0, hb / H[i])
            else:
                hb = H[i]
    return fill
