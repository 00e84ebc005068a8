"""Run-up and run-down: the torsional vibration during a linear speed ramp, in time.

The crank train turns with the prescribed rigid rotation

.. math:: \\Omega(t) = \\Omega_0 + \\dot\\Omega\\, t, \\qquad
          \\theta(t) = \\Omega_0 t + \\tfrac12 \\dot\\Omega\\, t^2

(θ = 0, throw 1 at top, at t = 0) and the vibratory angles x relative to it obey

.. math:: M\\ddot x + C_t \\dot x + K_t x = \\Re \\sum_{q>0} F_q(\\Omega(t))\\, e^{i q \\theta(t)}

with F_q(Ω) the order harmonics of the cylinder torques placed on their inertias — the
excitation of the steady analysis (:func:`.excitation.engine_cylinder_harmonics`,
:func:`.excitation.node_excitation`) on a grid of speeds, interpolated linearly to the
instantaneous speed.  The mean torque (order 0) is left out as in the steady analysis: it and
the torque that accelerates the rigid rotation are taken by the load (their quasi-static
twist is not a vibration).  The harmonics are those at constant speed (the J(θ)·dΩ/dt term
of the reciprocating masses, ~1e-4 of the inertia torque at 100 rpm/s, is neglected).

Damping in time: viscous link, absolute and modal damping as they are; a hysteretic loss
factor (i η k, defined only for harmonic motion) becomes the modal viscous damping with the
same energy loss per cycle at each natural frequency,
:math:`C_\\eta = M\\Phi\\,\\mathrm{diag}(\\phi_i^T K_\\eta \\phi_i/\\omega_i)\\,\\Phi^T M`
(Φ mass-normalised), equal to it at every resonance and smaller below / larger above it,
where damping hardly matters.  Links tabulated over frequency (rubber dampers) take their
stiffness and loss factor at the first elastic natural frequency (a constant-matrix model).

The linear first-order system (constant Jacobian, given to the solver) is integrated by
SciPy's ``solve_ivp`` with LSODA (ODEPACK: Adams while the problem is not stiff, BDF when it
detects stiffness, e.g. the stiff high modes of a condensed crankshaft; no hand-written
integrator: the project's generalized-α integrator is for the multibody model).  On a lightly
damped resonance passage it gives Radau's peak (0.01 %) at a fraction of its cost, while
fixed-order BDF damps it numerically (0.1 %).  It starts from the steady state at Ω₀, so that
no start-up transient is superposed, and the result is sampled on a uniform crank-angle grid.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
import xarray as xr

from cranktrain.dynamics.torsion.model import TorsionModel

__all__ = [
    "engine_run_up",
    "run_up",
    "time_domain_matrices",
]


def time_domain_matrices(model: TorsionModel):
    """Real (M, C, K) of `model` for time integration (see the module docstring).

    Returns
    -------
    m, c, k : arrays (n, n)
    frequency : float
        Frequency [Hz] at which tabulated links were evaluated (NaN: none tabulated).
    """
    from scipy.linalg import eigh

    from cranktrain.dynamics.torsion.modes import normal_modes

    f_ref = math.nan
    if np.any(model.frequency_dependent):
        modes = normal_modes(model)
        f_ref = float(modes.frequency[modes.elastic()][0])
    freq = 0.0 if math.isnan(f_ref) else f_ref  # any value when no link is tabulated
    m = model.mass_matrix()
    k = model.stiffness_matrix(freq)
    k_eta = model.loss_stiffness_matrix(freq)
    c = model.viscous_damping_matrix()
    if np.any(k_eta):
        w2, phi = eigh(k, m)  # mass-normalised
        omega = np.sqrt(np.clip(w2, 0.0, None))
        elastic = omega > 1e-6 * omega.max()
        h = np.einsum("ji,jk,ki->i", phi, k_eta, phi)
        coef = np.where(elastic, h / np.where(elastic, omega, 1.0), 0.0)
        mp = m @ phi
        c = c + mp @ (coef[:, None] * mp.T)
    return m, c, k, f_ref


def _crank_time(theta, omega0: float, accel: float) -> np.ndarray:
    """Time [s] at which the ramp reaches crank angle `theta` [rad] (θ = Ω₀t + ½Ω̇t²)."""
    theta = np.asarray(theta, float)
    if accel == 0.0:
        return theta / omega0
    # stable form of (-Ω₀ + sqrt(Ω₀² + 2 Ω̇ θ)) / Ω̇
    return 2.0 * theta / (omega0 + np.sqrt(omega0**2 + 2.0 * accel * theta))


def run_up(
    model: TorsionModel,
    speed_grid,
    orders,
    excitation,
    start: float,
    stop: float,
    rate: float,
    *,
    cycle_angle: float = 4 * np.pi,
    resolution: float = 1.0,
    section: int | str | None = None,
    rtol: float = 1e-6,
    method: str = "LSODA",
) -> xr.Dataset:
    """Time integration of the torsional vibration through a linear speed ramp.

    Parameters
    ----------
    model : TorsionModel
    speed_grid : array (S,)
        Increasing speeds [rad/s] at which `excitation` is given; must cover [start, stop].
    orders : array (O,)
        Engine orders of the excitation (order 0 is ignored).
    excitation : complex array (S, O, n_dof) or (O, n_dof)
        Torque harmonics on the inertias [N m] (:func:`.excitation.node_excitation`); a 2-D
        array is the same at every speed.
    start, stop : float
        Speeds at the start and end of the ramp [rad/s] (stop < start: a run-down).
    rate : float
        |dΩ/dt| [rad/s²], positive.
    cycle_angle : float
        Crank angle of one cycle [rad] (the envelope is taken per cycle).
    resolution : float
        Crank-angle step of the output samples [deg].
    section : int or str, optional
        Link (index or name) whose twist envelope is reported as ``section_twist_envelope``
        (default: the link with the largest twist in the run).
    rtol : float
        Relative tolerance of the integrator (absolute: `rtol` × the largest steady amplitude).
    method : str
        ``solve_ivp`` method: "LSODA" (default), "Radau" or "BDF" (stiff-capable, with the
        constant Jacobian), or an explicit one ("DOP853") for a non-stiff model.

    Returns
    -------
    xarray.Dataset with ``time``, ``speed`` and ``crank_angle`` over ``sample``, ``twist``
    (sample, link) of every shaft section, the per-cycle envelope ``twist_envelope`` (cycle,
    link) with the mean speed of each cycle ``envelope_speed``, the chosen section's
    ``section_twist_envelope`` and its steady-state counterpart ``section_twist_steady`` (the
    synthesised peak of the steady analysis at the cycle's speed).
    """
    from scipy.integrate import solve_ivp

    from cranktrain.errors import SolverError

    grid = np.atleast_1d(np.asarray(speed_grid, float))
    orders = np.atleast_1d(np.asarray(orders, float))
    exc = np.asarray(excitation, complex)
    if exc.ndim == 2:
        exc = np.broadcast_to(exc, (grid.size, *exc.shape))
    n = model.n_dof
    if exc.shape != (grid.size, orders.size, n):
        raise ValueError(
            f"excitation: expected (speed={grid.size}, order={orders.size}, mass={n}), got {exc.shape}"
        )
    if not (rate > 0 and math.isfinite(rate)):
        raise ValueError(f"rate must be a positive speed change per second, got {rate}")
    if not (start > 0 and stop > 0) or start == stop:
        raise ValueError("start and stop must be two different positive speeds")
    lo, hi = min(start, stop), max(start, stop)
    if grid.size > 1 and (
        np.any(np.diff(grid) <= 0) or grid[0] > lo * (1 + 1e-12) or grid[-1] < hi * (1 - 1e-12)
    ):
        raise ValueError("speed_grid must increase and cover the ramp's speeds")
    keep = orders > 0
    orders, exc = orders[keep], exc[:, keep, :]

    accel = rate if stop > start else -rate
    duration = (stop - start) / accel
    theta_end = start * duration + 0.5 * accel * duration**2

    m, c, k, f_ref = time_domain_matrices(model)
    m_inv = np.linalg.inv(m)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -m_inv @ k
    a[n:, n:] = -m_inv @ c
    g = exc @ m_inv.T  # (S, O, n): M⁻¹ F, rows are per order
    gr, gi = np.ascontiguousarray(g.real), np.ascontiguousarray(g.imag)

    nodes = grid.tolist()
    last = grid.size - 2
    dgr, dgi = np.diff(gr, axis=0), np.diff(gi, axis=0)

    def force(omega: float):
        if last < 0:
            return gr[0], gi[0]
        j = min(max(bisect.bisect_right(nodes, omega) - 1, 0), last)
        f = (omega - nodes[j]) / (nodes[j + 1] - nodes[j])
        return gr[j] + f * dgr[j], gi[j] + f * dgi[j]

    def rhs(t, y):
        omega = start + accel * t
        th = orders * (start * t + 0.5 * accel * t * t)
        fr, fi = force(omega)
        out = a @ y
        out[n:] += np.cos(th) @ fr - np.sin(th) @ fi
        return out

    # steady state of the time-domain model at the start speed: no start-up transient
    x0 = _steady(m, c, k, start, orders, _interp(grid, exc, start))
    y0 = np.concatenate([x0.real.sum(axis=0), (1j * start * orders[:, None] * x0).real.sum(axis=0)])
    step = math.radians(resolution)
    theta = np.arange(0.0, theta_end + 1e-9 * step, step)
    t_eval = np.clip(_crank_time(theta, start, accel), 0.0, duration)
    # absolute tolerance from the largest steady amplitude through the ramp (resonances included)
    probe = grid if grid.size > 1 else np.array([lo, hi])
    probe = np.union1d(probe, np.linspace(lo, hi, 400))
    scale = max(
        float(np.max(np.abs(_steady(m, c, k, s, orders, _interp(grid, exc, s))))) for s in probe
    )
    scale = scale if scale > 0 else 1.0
    atol = np.concatenate(
        [np.full(n, rtol * scale), np.full(n, rtol * scale * hi * max(orders.max(), 1))]
    )
    jac = {"Radau": a, "BDF": a, "LSODA": lambda t, y: a}.get(method)
    sol = solve_ivp(
        rhs,
        (0.0, duration),
        y0,
        method=method,
        t_eval=t_eval,
        rtol=rtol,
        atol=atol,
        **({} if jac is None else {"jac": jac}),
    )
    if not sol.success:
        raise SolverError(f"run-up integration failed: {sol.message}")
    x = sol.y[:n].T  # (N, n)
    b = model.twist_operator()
    twist = x @ b.T  # (N, links)
    speed = start + accel * sol.t

    # envelope: largest |twist| over every complete cycle
    per = round(cycle_angle / step)
    n_cyc = theta.size // per
    blocks = np.abs(twist[: n_cyc * per]).reshape(n_cyc, per, -1)
    env = blocks.max(axis=1)
    env_speed = speed[: n_cyc * per].reshape(n_cyc, per).mean(axis=1)
    if section is None:
        sec = int(np.argmax(np.max(np.abs(twist), axis=0)))
    elif isinstance(section, str):
        if section not in model.link_names:
            raise KeyError(f"no shaft section {section!r} (have {', '.join(model.link_names)})")
        sec = model.link_names.index(section)
    else:
        sec = int(section)
    steady = _steady_link_peak(model, env_speed, orders, grid, exc, cycle_angle, step, sec)

    links = list(model.link_names)
    ds = xr.Dataset(
        {
            "time": (
                ("sample",),
                sol.t,
                {"units": "s", "long_name": "time from the start of the ramp"},
            ),
            "speed": (
                ("sample",),
                speed,
                {"units": "rad/s", "long_name": "crank speed (prescribed ramp)"},
            ),
            "speed_rpm": (
                ("sample",),
                speed * 30 / np.pi,
                {"units": "rpm", "long_name": "crank speed"},
            ),
            "crank_angle": (
                ("sample",),
                theta[: sol.t.size],
                {
                    "units": "rad",
                    "long_name": "rigid crank angle of throw 1 from top, 0 at t = 0",
                },
            ),
            "twist": (
                ("sample", "link"),
                twist,
                {"units": "rad", "long_name": "vibratory twist of the shaft section (x_j - x_i)"},
            ),
            "twist_envelope": (
                ("cycle", "link"),
                env,
                {"units": "rad", "long_name": "largest |twist| of the section over each cycle"},
            ),
            "envelope_speed": (
                ("cycle",),
                env_speed,
                {"units": "rad/s", "long_name": "mean speed of the cycle"},
            ),
            "envelope_speed_rpm": (
                ("cycle",),
                env_speed * 30 / np.pi,
                {"units": "rpm", "long_name": "mean speed of the cycle"},
            ),
            "section_twist_envelope": (
                ("cycle",),
                env[:, sec],
                {
                    "units": "rad",
                    "long_name": f"largest |twist| of {links[sec]} over each cycle (run-up)",
                },
            ),
            "section_twist_steady": (
                ("cycle",),
                steady,
                {
                    "units": "rad",
                    "long_name": f"largest |twist| of {links[sec]} over the cycle, steady state at the cycle's speed",
                },
            ),
        },
        coords={"link": links},
    )
    ds.attrs.update(
        {
            "title": "cranktrain torsional run-up"
            if accel > 0
            else "cranktrain torsional run-down",
            "start_speed_rpm": start * 30 / np.pi,
            "stop_speed_rpm": stop * 30 / np.pi,
            "rate_rpm_per_s": rate * 30 / np.pi,
            "section": links[sec],
            "integrator": f"scipy.integrate.solve_ivp {method}, rtol {rtol:g}",
            "rhs_evaluations": int(sol.nfev),
            "hysteretic_damping": "modal viscous equivalent matched at each natural frequency",
            "tabulated_links_at_hz": f_ref,
        }
    )
    return ds


def _interp(grid, exc, omega):
    if grid.size == 1:
        return exc[0]
    j = int(np.clip(np.searchsorted(grid, omega) - 1, 0, grid.size - 2))
    f = (omega - grid[j]) / (grid[j + 1] - grid[j])
    return exc[j] + f * (exc[j + 1] - exc[j])


def _steady(m, c, k, omega, orders, f) -> np.ndarray:
    """Complex amplitudes (O, n) of the real (M, C, K) system at speed `omega`."""
    w = omega * orders
    z = k[None] - w[:, None, None] ** 2 * m[None] + 1j * w[:, None, None] * c[None]
    return np.linalg.solve(z, f[..., None])[..., 0]


def _steady_link_peak(model, speeds, orders, grid, exc, cycle_angle, step, link) -> np.ndarray:
    """Synthesised steady-state peak |twist| of `link` at `speeds` (the steady analysis:
    :func:`.forced.forced_response` with the model's own damping)."""
    from cranktrain.dynamics.torsion.forced import forced_response, synthesise

    if speeds.size == 0:
        return np.zeros(0)
    f = np.stack([_interp(grid, exc, s) for s in speeds])  # (s, O, n)
    x = forced_response(model, speeds, orders, f)
    tw = x @ model.twist_operator()[link]  # (s, O)
    theta = np.arange(0.0, cycle_angle - 0.5 * step, step)
    return np.max(np.abs(synthesise(tw[..., None], orders, theta)[:, 0, :]), axis=-1)


def engine_run_up(
    engine,
    start: float,
    stop: float,
    rate: float,
    *,
    resolution: float = 1.0,
    max_order: float | None = None,
    reduced_body=None,
    section: int | str | None = None,
    misfire: int | None = None,
    rtol: float = 1e-6,
    model: TorsionModel | None = None,
) -> xr.Dataset:
    """:func:`run_up` of an engine file's ``[torsion]`` model excited by the steady analysis's
    cylinder torque harmonics (:func:`.excitation.engine_cylinder_harmonics`, with cylinder
    `misfire` (1-based) motored if given) on a speed grid through the ramp's speeds that
    contains the pressure operating points (between which the gas torque is linear in speed).
    `model`: ``engine_torsion_model(engine, reduced_body)`` when the caller has built it.
    """
    from cranktrain.dynamics.torsion.analysis import default_orders, engine_torsion_model
    from cranktrain.dynamics.torsion.excitation import engine_cylinder_harmonics, node_excitation

    spec = engine.section("torsion")
    if model is None:
        model = engine_torsion_model(engine, reduced_body)
    max_order = spec.max_order if max_order is None else max_order
    orders = default_orders(max_order, engine.cycle_angle)
    lo, hi = min(start, stop), max(start, stop)
    grid = np.linspace(lo, hi, 201)
    points = [p.speed for p in engine.pressure if lo < p.speed < hi]
    grid = np.unique(np.concatenate([grid, points]))
    harm = engine_cylinder_harmonics(engine, grid, orders, resolution, misfire=misfire)
    by_cyl = {cyl: model.index(name) for name, cyl in model.excited.items()}
    exc = node_excitation(harm, model.n_dof, [by_cyl[cc] for cc in range(len(engine.cylinders))])
    ds = run_up(
        model,
        grid,
        orders,
        exc,
        start,
        stop,
        rate,
        cycle_angle=engine.cycle_angle,
        resolution=resolution,
        section=section,
        rtol=rtol,
    )
    ds.attrs["engine"] = engine.name
    ds.attrs["misfire_cylinder"] = 0 if misfire is None else int(misfire)
    return ds
