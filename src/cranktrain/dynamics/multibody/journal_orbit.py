"""Dynamically loaded journal bearing: the periodic journal-centre orbit by the mobility method.

A plain 360° bearing (radius ``R``, width ``L``, radial clearance ``c``, viscosity ``mu``)
carries a load ``W(t)`` [N] (the force of the journal on the shell) that varies over the
engine cycle.  Journal and shell turn at ``omega_j(t)`` and ``omega_b(t)`` about +z (main
bearing: the crank speed and 0; big end: the crankpin turns with the crank, the shell with
the rod).  Everything is in the **shell frame** (axes fixed to the bearing shell): there the
journal turns at ``Omega = omega_j - omega_b`` and the film is that of
:mod:`~cranktrain.dynamics.multibody.reynolds_bearing` with ``omega = Omega``.

Mobility method (Booker, *J. Basic Eng.* 87, 1965, 537-546).  The right-hand side of the
Reynolds equation, ``6 eps (Omega - 2 phi_dot) sin psi - 12 eps_dot cos psi``, is
``-12 (V_r cos psi + V_t sin psi)`` with the squeeze velocity

.. math:: \\mathbf V = (\\dot\\varepsilon,\\ \\varepsilon(\\dot\\phi - \\Omega/2))

(eccentricity frame: along and 90° ahead of the eccentricity): the film of a journal at
eccentricity ``eps`` is the pure-squeeze film of ``V`` seen from a frame turning at
``Omega/2``.  The Reynolds cavitation problem is positively homogeneous in ``V``, so the film
force is ``F = mu R L (R/c)^2 |V| g(eps, alpha)`` with ``alpha`` the direction of ``V``; the
dimensionless ``g`` depends on ``L/D`` alone.  Inverted, a load of direction ``beta``
(eccentricity frame) at ``eps`` moves the journal centre with
``V = W / (mu R L (R/c)^2) M(eps, beta)`` (Booker's mobility), and the orbit follows from

.. math:: \\dot{\\mathbf x} = \\mathbf R(\\phi)\\,\\mathbf V + \\frac{\\Omega}{2}\\,\\hat z\\times\\mathbf x,
          \\qquad \\mathbf x = \\mathbf e / c

(quasi-static: no journal mass; the film force balances the load at every instant).

Why the mobility method and not a Reynolds solve per time step: the finite-bearing film
(:class:`~cranktrain.dynamics.multibody.reynolds_bearing.FiniteJournalBearing`, verified
against Raimondi & Boyd) is solved once per ``L/D`` on a table of ``eps`` by squeeze
direction (:class:`SqueezeMobility`, mirror symmetry halves it), and the orbit then costs
spline evaluations, not a 2-D root find of film solves at each of thousands of time steps.
The price is the table's interpolation error: within 1.0 % of the squeeze velocity and 2.3 %
of the peak pressure against direct film solves (``test_journal_orbit``), the size of the film
grid's own error against Raimondi & Boyd.  Beyond the table's last eccentricity (0.97, where
the default film grid still resolves the pressure spike) the scaled table is held (see
:class:`SqueezeMobility`: the film force grows like ``(1 - eps²)^-2``, so the orbit stays inside
the clearance) and :attr:`JournalOrbit.beyond_table` counts those samples.

Periodic orbit: cycles are integrated (``scipy.integrate.solve_ivp``) from the start point of
the previous cycle's end until the orbit closes (``periodicity``, in units of ``c``).

Friction: the torque of the film on the journal is the Couette shear of the whole clearance
(``friction="full"`` of the Reynolds solver, Raimondi & Boyd's assumption) plus the Poiseuille
part, which integrates by parts to half the moment of the film force about the shell centre:

.. math:: T_j = -\\frac{2\\pi\\mu\\Omega R^3 L}{c\\sqrt{1-\\varepsilon^2}} - \\frac{(\\mathbf e\\times\\mathbf F)_z}{2},

and the friction power is ``-T_j Omega`` (the shear power of the journal relative to the
shell; the squeeze power ``-F · de/dt`` is not part of it).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from cranktrain.dynamics.multibody.reynolds_bearing import FiniteJournalBearing
from cranktrain.errors import SolverError

#: Eccentricity ratios of the mobility table (denser towards the wall, where it varies most).
TABLE_ECCENTRICITY = (
    0.0,
    0.1,
    0.2,
    0.3,
    0.4,
    0.5,
    0.6,
    0.7,
    0.75,
    0.8,
    0.85,
    0.88,
    0.91,
    0.93,
    0.95,
    0.96,
    0.97,
)
#: Squeeze directions of the table over [0, π] (the mirror gives [-π, 0]).
TABLE_DIRECTIONS = 19
#: Default film grid of the table (around × half width) and the coarse one of its uncertainty.
TABLE_GRID = (96, 12)
COARSE_GRID = (48, 6)


def _scale(eps):
    """Film-force scaling ``(1 - eps²)²`` taken out of the table before interpolating."""
    return (1.0 - np.minimum(eps, 1.0) ** 2) ** 2


@dataclass(frozen=True)
class SqueezeMobility:
    """Pure-squeeze film of a finite bearing of width ratio ``L/D``, tabulated.

    The table holds the dimensionless film force ``g`` (eccentricity frame) and the peak
    pressure per unit squeeze velocity over (``eps``, squeeze direction ``alpha``), both times
    :func:`_scale`: a cubic spline in ``eps`` of periodic cubic splines in ``alpha``.
    :meth:`velocity` inverts it for a load direction by a Newton iteration on ``alpha``;
    beyond the last tabulated eccentricity the scaled table is held at its last row
    (``g ~ (1 - eps²)^-2``, between the short-bearing rotation and squeeze asymptotes)."""

    width_ratio: float
    n_circumferential: int = TABLE_GRID[0]
    n_axial: int = TABLE_GRID[1]

    def __post_init__(self):
        eps = np.array(TABLE_ECCENTRICITY)
        alpha = np.linspace(0.0, math.pi, TABLE_DIRECTIONS)
        film = FiniteJournalBearing(
            1.0, 2.0 * self.width_ratio, 1.0, 1.0, self.n_circumferential, self.n_axial
        )
        g = np.empty((eps.size, alpha.size, 2))
        pk = np.empty((eps.size, alpha.size))
        for i, e in enumerate(eps):
            for j, a in enumerate(alpha):
                if e == 0.0 and j > 0:  # centred: the film of any direction is a rotation
                    ca, sa = math.cos(a), math.sin(a)
                    g[i, j] = [ca * g[i, 0, 0] - sa * g[i, 0, 1], sa * g[i, 0, 0] + ca * g[i, 0, 1]]
                    pk[i, j] = pk[i, 0]
                    continue
                s = film.solve(
                    e, 0.0, 0.0, eps_dot=math.cos(a), phi_dot=math.sin(a) / e if e else 0.0
                )
                g[i, j] = s.force / film.width
                pk[i, j] = s.p_max
        # mirror psi -> -psi: V (r, t) -> (r, -t) gives the force (r, -t)
        a1 = np.concatenate([-alpha[:0:-1], alpha[:-1]])  # [-π, π)
        g1 = np.concatenate([g[:, :0:-1] * [1.0, -1.0], g[:, :-1]], axis=1)
        p1 = np.concatenate([pk[:, :0:-1], pk[:, :-1]], axis=1)
        table = np.concatenate([g1, p1[..., None]], axis=2) * _scale(eps)[:, None, None]
        # periodic cubic splines in alpha, one per eps row: their node second derivatives are
        # linear in the node values, so the eps spline of both is the alpha spline of the
        # eps-interpolated row (a C2 bicubic, evaluated without building splines per call)
        ends = np.append(a1, math.pi)
        curv = CubicSpline(
            ends, np.concatenate([table, table[:, :1]], axis=1), axis=1, bc_type="periodic"
        )(a1, 2)
        rows = np.concatenate([table, curv], axis=2)  # (n_eps, n_alpha, 6)
        object.__setattr__(self, "_rows", _Piecewise(CubicSpline(eps, rows, axis=0)))
        object.__setattr__(self, "_nodes", a1)
        object.__setattr__(self, "_next", np.roll(np.arange(a1.size), -1))

    @property
    def max_eccentricity(self) -> float:
        return TABLE_ECCENTRICITY[-1]

    def _row(self, eps: float) -> np.ndarray:
        """Table row (n_alpha, 6) at ``eps``: g_r, g_t, peak pressure (true values) and their
        second derivatives in alpha."""
        e = min(eps, 1 - 1e-9)
        return self._rows(min(eps, self.max_eccentricity)) * (1.0 / (1.0 - e * e) ** 2)

    def _step(self) -> float:
        return 2 * math.pi / self._nodes.size

    def _local(self, alpha: float) -> tuple[int, float]:
        """Table interval and local coordinate 0 <= t < 1 of a direction alpha."""
        u = ((alpha + math.pi) % (2 * math.pi)) / self._step()
        j = int(u) % self._nodes.size
        return j, u - int(u)

    def _spline(self, row: np.ndarray, q: int, j: int, t: float) -> float:
        k = self._next[j]
        return _segment(row[j, q], row[k, q], row[j, q + 3], row[k, q + 3], self._step(), t)[0]

    def velocity(self, eps: float, beta: float) -> tuple[float, float]:
        """Squeeze velocity ``(alpha, |V|)`` per unit dimensionless load ``W / (mu R L (R/c)²)``
        for a film force of direction ``beta`` [rad] (eccentricity frame) at ratio ``eps``:
        the direction where ``g x f = 0``, by Newton on the table's spline in the interval
        where its nodes change sign."""
        row = self._row(eps)
        cb, sb = math.cos(beta), math.sin(beta)
        cross = row[:, 0] * sb - row[:, 1] * cb  # g x f: decreases through zero where g passes f
        dot = row[:, 0] * cb + row[:, 1] * sb
        nxt = self._next
        hit = np.flatnonzero((cross >= 0) & (cross[nxt] < 0) & (dot + dot[nxt] > 0))
        if hit.size == 0:
            raise SolverError(f"squeeze film: no squeeze direction carries a load at {beta} rad")
        j = int(hit[0])
        k = int(nxt[j])
        y0, y1 = float(cross[j]), float(cross[k])
        rj, rk = row[j].tolist(), row[k].tolist()
        m0 = rj[3] * sb - rj[4] * cb
        m1 = rk[3] * sb - rk[4] * cb
        h = self._step()
        t = y0 / (y0 - y1)
        for _ in range(30):
            f, df = _segment(y0, y1, m0, m1, h, t)
            dt = -f / df if df != 0 else 0.0
            t = min(max(t + dt, 0.0), 1.0)
            if abs(dt) < 1e-13:
                break
        gr = _segment(rj[0], rk[0], rj[3], rk[3], h, t)[0]
        gt = _segment(rj[1], rk[1], rj[4], rk[4], h, t)[0]
        return float(self._nodes[j] + t * h), 1.0 / math.hypot(gr, gt)

    def peak_pressure(self, eps: float, alpha: float) -> float:
        """Peak film pressure per unit squeeze velocity, in units of ``mu (R/c)²`` [1]."""
        j, t = self._local(alpha)
        return self._spline(self._row(eps), 2, j, t)


class _Piecewise:
    """A scipy CubicSpline evaluated at one scalar point by Horner's rule on its coefficients
    (the orbit's right-hand side evaluates two per step: scipy's call costs more than the
    arithmetic)."""

    def __init__(self, spline: CubicSpline):
        self.x = spline.x
        self.c = spline.c  # (4, n - 1, ...)
        self.last = self.x.size - 2

    def __call__(self, x: float) -> np.ndarray:
        i = min(max(bisect.bisect_right(self.x, x) - 1, 0), self.last)
        d = x - self.x[i]
        c = self.c
        return ((c[0, i] * d + c[1, i]) * d + c[2, i]) * d + c[3, i]


def _segment(y0, y1, m0, m1, h, t):
    """Cubic spline on one interval of length h (node values y, second derivatives m) at the
    local coordinate t in [0, 1]: value and derivative in t."""
    u = 1.0 - t
    c = h * h / 6.0
    value = u * y0 + t * y1 + c * ((u**3 - u) * m0 + (t**3 - t) * m1)
    slope = y1 - y0 + c * ((1.0 - 3.0 * u * u) * m0 + (3.0 * t * t - 1.0) * m1)
    return value, slope


def squeeze_mobility(width_ratio: float, grid=TABLE_GRID) -> SqueezeMobility:
    """The :class:`SqueezeMobility` of width ratio ``L/D`` on film grid ``grid``, made once
    per process for each (ratio to 12 digits, grid)."""
    return _mobility(round(float(width_ratio), 12), tuple(grid))


@lru_cache(maxsize=16)
def _mobility(width_ratio: float, grid: tuple[int, int]) -> SqueezeMobility:
    return SqueezeMobility(width_ratio, *grid)


@dataclass(frozen=True)
class JournalOrbit:
    """Periodic orbit of a dynamically loaded bearing over the samples of one cycle; SI units,
    angles in rad about +z, shell (bearing) frame unless named otherwise."""

    time: np.ndarray  #: (n,) [s] from the first sample
    eccentricity: np.ndarray  #: (n, 2) journal-centre displacement e [m], shell frame
    eccentricity_ratio: np.ndarray  #: (n,) |e| / c
    h_min: np.ndarray  #: (n,) minimum film c (1 - eps) [m]
    h_min_angle: np.ndarray  #: (n,) shell-frame angle of the minimum film (direction of e)
    p_max: np.ndarray  #: (n,) peak film pressure [Pa]
    friction_torque: np.ndarray  #: (n,) film torque on the journal [N m] (opposes Omega)
    friction_power: np.ndarray  #: (n,) -T_j Omega [W]
    mean_friction_power: float  #: cycle mean [W]
    periodicity: float  #: |x(T) - x(0)| of the last cycle [1] (units of c)
    cycles: int  #: cycles integrated
    beyond_table: int  #: samples with eps beyond the mobility table (power-law continued)


@dataclass(frozen=True)
class DynamicBearing:
    """Plain 360° bearing: radius, width, radial clearance [m], viscosity [Pa s]; the film
    table on ``grid`` (around × half width, see :class:`SqueezeMobility`)."""

    radius: float
    width: float
    clearance: float
    viscosity: float
    grid: tuple[int, int] = TABLE_GRID

    def __post_init__(self):
        for k in ("radius", "width", "clearance", "viscosity"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0):
                raise SolverError(f"journal bearing: {k} must be positive and finite, not {v}")

    @property
    def mobility(self) -> SqueezeMobility:
        return squeeze_mobility(self.width / (2 * self.radius), self.grid)

    def _motion(self, time, load, journal_speed, shell_speed):
        """Periodic fit of the samples and the orbit equation ``dx/dt = f(t, x)``."""
        t = np.asarray(time, dtype=float)
        n = t.size
        if n < 4 or np.any(np.diff(t) <= 0):
            raise SolverError("journal bearing: need 4 or more increasing time samples")
        W = np.asarray(load, dtype=float).reshape(n, 2)
        Om = np.broadcast_to(np.asarray(journal_speed, float) - np.asarray(shell_speed, float), n)
        period = (t[-1] - t[0]) * n / (n - 1)
        tt = np.append(t - t[0], period)
        samples = np.column_stack([np.vstack([W, W[:1]]), np.append(Om, Om[0])])
        fit = _Piecewise(CubicSpline(tt, samples, bc_type="periodic"))
        mob = self.mobility
        R, L, c, mu = self.radius, self.width, self.clearance, self.viscosity
        scale = 1.0 / (mu * R * L * (R / c) ** 2)

        def squeeze(x, wx, wy):
            """eps, phi, squeeze direction (shell frame) and |V| [1/s] at x for load (wx, wy)."""
            eps = math.hypot(x[0], x[1])
            phi = math.atan2(x[1], x[0]) if eps > 0 else math.atan2(-wy, -wx)
            wn = math.hypot(wx, wy)
            if wn == 0.0:
                return eps, phi, 0.0, 0.0
            alpha, m = mob.velocity(eps, math.atan2(-wy, -wx) - phi)  # film force -W
            return eps, phi, alpha, m * wn * scale

        def rhs(s, x):
            wx, wy, om = fit(s % period).tolist()
            _, phi, alpha, v = squeeze(x, wx, wy)
            a = phi + alpha
            return [v * math.cos(a) - 0.5 * om * x[1], v * math.sin(a) + 0.5 * om * x[0]]

        return t, W, np.asarray(Om), period, rhs, squeeze

    def trajectory(
        self, time, load, journal_speed, shell_speed, start, cycles: int = 1
    ) -> np.ndarray:
        """Journal-centre path ``x = e / c`` (cycles n, 2) at the samples of ``time`` and of
        the ``cycles - 1`` periods after it (the load repeating, see :meth:`orbit`) from
        ``x(time[0]) = start``: no periodicity imposed (a load the film cannot carry for
        ever, e.g. a pure squeeze)."""
        t, _, _, period, rhs, _ = self._motion(time, load, journal_speed, shell_speed)
        out = (t - t[0] + period * np.arange(cycles)[:, None]).ravel()
        sol = solve_ivp(rhs, (0.0, out[-1]), start, t_eval=out, rtol=1e-9, atol=1e-12)
        if not sol.success:
            raise SolverError(f"journal bearing: integration failed ({sol.message})")
        return sol.y.T

    def orbit(
        self,
        time,
        load,
        journal_speed,
        shell_speed=0.0,
        *,
        tol: float = 1e-6,
        max_cycles: int = 40,
        start=None,
    ) -> JournalOrbit:
        """Periodic orbit for the load ``(n, 2)`` [N] (journal on shell, shell frame) sampled
        uniformly at ``time`` ``(n,)`` [s] over one period (the next cycle starts one step
        after the last sample), journal and shell speeds about +z [rad/s] (scalars or
        ``(n,)``).  Raises SolverError if the orbit does not close to ``tol`` (units of c) in
        ``max_cycles`` cycles.  ``start``: the first point ``e / c`` to try (default: half the
        clearance against the mean load)."""
        t, W, Om, period, rhs, squeeze = self._motion(time, load, journal_speed, shell_speed)
        n = t.size
        R, L, c, mu = self.radius, self.width, self.clearance, self.viscosity
        wm = W.mean(axis=0)
        if start is not None:
            x0 = np.asarray(start, dtype=float)
        else:
            x0 = -0.5 * wm / float(np.hypot(*wm)) if np.any(wm) else np.zeros(2)
        gap, cycles = math.inf, 0
        while gap >= tol:
            if cycles == max_cycles:
                raise SolverError(
                    f"journal bearing: orbit not periodic after {max_cycles} cycles "
                    f"(gap {gap:.2e} c)"
                )
            sol = solve_ivp(rhs, (0.0, period), x0, rtol=1e-7, atol=1e-9, dense_output=True)
            if not sol.success:
                raise SolverError(f"journal bearing: orbit integration failed ({sol.message})")
            gap = float(np.hypot(*(sol.y[:, -1] - x0)))
            x0 = sol.y[:, -1]
            cycles += 1
        x = sol.sol(t - t[0]).T  # (n, 2)
        eps = np.hypot(x[:, 0], x[:, 1])
        e = x * c
        mob = self.mobility
        pmax = np.empty(n)
        for i in range(n):
            ei, _, alpha, v = squeeze(x[i], *W[i])
            pmax[i] = mu * (R / c) ** 2 * v * mob.peak_pressure(ei, alpha)
        F = -W
        moment = e[:, 0] * F[:, 1] - e[:, 1] * F[:, 0]
        couette = (
            -2 * math.pi * mu * Om * R**3 * L / (c * np.sqrt(1 - np.minimum(eps, 1 - 1e-9) ** 2))
        )
        torque = couette - 0.5 * moment
        power = -torque * Om
        return JournalOrbit(
            time=t - t[0],
            eccentricity=e,
            eccentricity_ratio=eps,
            h_min=c * (1 - eps),
            h_min_angle=np.arctan2(x[:, 1], x[:, 0]),
            p_max=pmax,
            friction_torque=torque,
            friction_power=power,
            mean_friction_power=float(power.mean()),
            periodicity=gap,
            cycles=cycles,
            beyond_table=int(np.sum(eps > mob.max_eccentricity)),
        )
