"""Reduced flexible connecting rods in the crank train (issue 8: "a reduced flexible rod must
also be accepted, so the formulation is general, not crankshaft-specific").

References, none from the multibody code itself:
* the rigid-rod crank train (the closed-form slider of :mod:`~.slider_crank`) with the rod's
  own mass, CG and inertia, for a very stiff rod;
* the static FE solution of the full rod mesh (same rigid spiders, sparse direct solve) and
  the closed form F L / (E A) of a prismatic bar, at zero speed under a constant gas load;
* the constrained free-vibration modes of the full rod mesh (sparse shift-invert Lanczos).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from dynamics_rod_support import (
    BAR_HEIGHT,
    BAR_THICKNESS,
    E_ROD,
    ROD_LENGTH,
    reduced_bar,
    reduced_rod,
    rigid_slider_like,
    with_rods,
)
from dynamics_support import drive_dataset, synthetic_crank

W = 3800 * np.pi / 30


@pytest.fixture(scope="module")
def crank():
    from cranktrain.dynamics.multibody.bodies import body_from_reduced

    return body_from_reduced(synthetic_crank()[0])


@pytest.fixture(scope="module")
def rod():
    from cranktrain.dynamics.multibody.flexible_rod import rod_from_reduced

    return rod_from_reduced(reduced_rod()[0])


def _pin_forces(model, t, q, qd, qdd):
    theta = model.theta(t)
    R = model.rotation(theta)
    out = []
    for k, cyl in enumerate(model.cylinders):
        p, v, a = model.pin_kinematics(k, R, q, qd, qdd)
        st = model.cylinder_state(k, p, v, a, q, qd, qdd, model.gas(cyl, theta))
        out.append(st.force)
    return np.array(out)


def test_stiff_rod_gives_rigid_rod_pin_and_bearing_forces(engine, crank, rod):
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state

    base = crank_train_model(engine, crank, W)
    rigid = with_rods(base, rod, flexible=False)
    stiff = with_rods(base, rod.stiffened(1e4))
    t = np.radians(np.arange(0.0, 720.0, 2.0)) / W
    ss_r = periodic_steady_state(rigid, harmonics=48, adaptive=False)
    ss_f = periodic_steady_state(stiff, harmonics=48, adaptive=False)
    qr, qf = ss_r.sample(t), ss_f.sample(t)
    br = rigid.residual(t, *qr)[:, rigid.fixed]
    bf = stiff.residual(t, *qf)[:, stiff.fixed]
    # issue 8: < 0.1 % of the peak; measured 2.5e-7 (bearings) and 1.8e-7 (crankpins)
    assert np.max(np.abs(bf - br)) < 1e-3 * np.max(np.abs(br))
    Fr, Ff = _pin_forces(rigid, t, *qr), _pin_forces(stiff, t, *qf)
    assert np.max(np.abs(Ff - Fr)) < 1e-3 * np.max(np.abs(Fr))
    # and the real rod is not rigid: its compliance changes the bearing forces measurably
    flex = with_rods(base, rod)
    ss = periodic_steady_state(flex, harmonics=48, adaptive=False)
    q = ss.sample(t)
    bx = flex.residual(t, *q)[:, flex.fixed]
    assert np.max(np.abs(bx - br)) > 3e-4 * np.max(np.abs(br))  # measured 2.7e-3
    stretch = q[0][:, flex.rod_coordinates(0)[0]]
    assert -40e-6 < stretch.min() < -10e-6  # firing compresses the rod (measured -25 um)


def _static_model(engine, crank, rod, gas):
    from cranktrain.dynamics.multibody.engine_model import crank_train_model

    base = crank_train_model(engine, crank, 0.0, gas=False)
    model = with_rods(base, rod)
    cyl = dataclasses.replace(model.cylinders[0], gas_force=lambda th: gas + 0 * th)
    return dataclasses.replace(model, cylinders=(cyl, *model.cylinders[1:]))


def _chord_load(model, q, gas):
    """Compression of the rod of cylinder 1 from the piston's statics (two-force member):
    gas / cos(psi) with the rod angle of the converged (deflected) crankpin."""
    R = model.rotation(np.zeros(1))
    z = np.zeros_like(q)
    p, _, _ = model.pin_kinematics(0, R, q, z, z)
    sl = model.cylinders[0].slider
    w = sl.pin_offset - p[0] @ sl.axes[1]
    ell = ROD_LENGTH + q[0, model.rod_coordinates(0)[0]]
    return gas / np.sqrt(1 - (w / ell) ** 2)


def test_zero_speed_constant_gas_load_gives_static_fe_solution_of_the_rod(engine, crank, rod):
    from cranktrain.flex.reduction.interfaces import DOF_NAMES, Interface, spider_system

    rb, _mesh, K, _M = reduced_rod()
    gas = 2.0e4
    model = _static_model(engine, crank, rod, gas)
    q = model.expand(model.quasi_static([0.0]))
    x = q[0, model.rod_coordinates(0)]
    load = _chord_load(model, q, gas)
    # full mesh: the same rigid spiders; big end held (rotation about the pin free), small
    # end held across the chord and out of plane; the compression at the small end
    itfs = [Interface(i.name, i.nodes, reference=i.reference) for i in rb.interfaces]
    sp_ = spider_system(rb.nodes, itfs)
    T = sp_.transform
    Kx = (T.T @ K @ T).tocsc()
    n_free = sp_.free_dofs.size
    ref = {i.name: k for k, i in enumerate(rb.interfaces)}

    def dof(name, comp):
        return n_free + 6 * ref[name] + DOF_NAMES.index(comp)

    held = [dof("big_end", c) for c in ("ux", "uy", "uz", "rx", "ry")]
    held += [dof("small_end", c) for c in ("uy", "uz", "rx", "ry")]
    f = np.zeros(Kx.shape[0])
    f[dof("small_end", "ux")] = -load
    keep = np.setdiff1d(np.arange(Kx.shape[0]), held)
    u = np.zeros(Kx.shape[0])
    u[keep] = spla.spsolve(Kx[keep][:, keep], f[keep])
    u_full = T @ u
    u_red = rb.displacement_modes @ (rod.basis @ x)
    # Craig-Bampton is exact for loads at interface DOFs: agreement to solver round-off
    assert np.max(np.abs(u_red - u_full)) < 1e-6 * np.max(np.abs(u_full))
    shortening = -x[0]
    assert abs(shortening - (-u[dof("small_end", "ux")])) < 1e-6 * shortening
    assert 5e-6 < shortening < 5e-5  # measured 2.6e-5 m at 20 kN


def test_zero_speed_prismatic_bar_shortens_by_FL_over_EA(engine, crank):
    from cranktrain.dynamics.multibody.flexible_rod import rod_from_reduced

    bar = rod_from_reduced(reduced_bar()[0])
    gas = 2.0e4
    model = _static_model(engine, crank, bar, gas)
    q = model.expand(model.quasi_static([0.0]))
    load = _chord_load(model, q, gas)
    ref = load * ROD_LENGTH / (E_ROD * BAR_HEIGHT * BAR_THICKNESS)
    shortening = -q[0, model.rod_coordinates(0)[0]]
    # averaging end spiders with consistent-traction weights load the ends by a uniform
    # traction, whose exact (uniaxial, linear) displacement field tet10 elements reproduce:
    # agreement to the corner weights' 1e-9 and solver round-off
    assert abs(shortening / ref - 1) < 1e-6


def test_reduced_rod_frequencies_match_the_full_rod_fe_modes(rod):
    """Rod coordinates = the rod with its chord frame held (big end fixed, small end guided
    along the chord, eyes free to turn in the plane): the same conditions on the full mesh."""
    from scipy.linalg import eigh

    from cranktrain.flex.reduction.interfaces import DOF_NAMES, Interface, spider_system

    rb, _mesh, K, M = reduced_rod()
    itfs = [Interface(i.name, i.nodes, reference=i.reference) for i in rb.interfaces]
    sp_ = spider_system(rb.nodes, itfs)
    T = sp_.transform
    Kx, Mx = (T.T @ K @ T).tocsc(), (T.T @ M @ T).tocsc()
    n_free = sp_.free_dofs.size
    ref = {i.name: k for k, i in enumerate(rb.interfaces)}
    held = [
        n_free + 6 * ref["big_end"] + DOF_NAMES.index(c) for c in ("ux", "uy", "uz", "rx", "ry")
    ]
    held += [n_free + 6 * ref["small_end"] + DOF_NAMES.index(c) for c in ("uy", "uz", "rx", "ry")]
    keep = np.setdiff1d(np.arange(Kx.shape[0]), held)
    n_check = 4
    lam = spla.eigsh(Kx[keep][:, keep], n_check, Mx[keep][:, keep], sigma=0.0, which="LM")[0]
    f_full = np.sort(np.sqrt(lam)) / (2 * np.pi)
    f_red = np.sqrt(eigh(rod.stiffness, rod.mass_matrix, eigvals_only=True)) / (2 * np.pi)
    # brief: < 0.5 % for the first elastic frequencies (6 fixed-interface modes kept)
    assert np.all(np.abs(f_red[:n_check] / f_full - 1) < 5e-3), (f_red[:n_check], f_full)
    assert np.all(f_red[:n_check] >= f_full * (1 - 1e-9))  # Rayleigh-Ritz: from above


def test_time_domain_and_steady_state_agree_with_flexible_rods(engine, crank, rod):
    """Issue 8's consistency check with flexible rods: the periodic solution (harmonic
    balance) is a solution of the time-domain equations (generalized-alpha marching from it
    through cylinder 1's firing, 180 deg of crank angle): bearing forces and rod stretch
    within 0.5 % of the peak."""
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state
    from cranktrain.dynamics.multibody.time_domain import integrate

    damped = rod.with_damping(_modal_damping(rod))
    model = with_rods(crank_train_model(engine, crank, W), damped)
    ss = periodic_steady_state(model, harmonics=64, adaptive=False)
    f = model.free
    td = integrate(model, 0.25, 1440, rho_inf=1.0, q0=ss.q[0, f], qd0=ss.qd[0, f])
    qs = ss.sample(td.t)
    fx = model.fixed
    r_td = model.residual(td.t, td.q, td.qd, td.qdd)[:, fx]
    r_ss = model.residual(td.t, *qs)[:, fx]
    force_err = np.max(np.abs(r_td - r_ss)) / np.max(np.abs(r_ss))
    k = model.rod_coordinates(0)[0]
    stretch_err = np.max(np.abs(td.q[:, k] - qs[0][:, k])) / np.max(np.abs(qs[0][:, k]))
    # measured over 180 deg at 1440 steps per cycle: 0.15 % and 0.030 % (2nd order in the
    # step: 0.68 % at 720 over 360 deg)
    assert force_err < 5e-3, force_err
    assert stretch_err < 5e-3, stretch_err


def _modal_damping(rod, ratio: float = 0.02):
    """Modal damping of the rod's own constrained modes (ratio of critical), in rod
    coordinates: D = M Φ diag(2 ζ ω) Φᵀ M with mass-normalised modes Φ."""
    from scipy.linalg import eigh

    lam, phi = eigh(rod.stiffness, rod.mass_matrix)
    Mphi = rod.mass_matrix @ phi
    return Mphi @ np.diag(2 * ratio * np.sqrt(np.maximum(lam, 0))) @ Mphi.T


def test_stiff_rods_in_the_load_drive_follow_the_rigid_rods(engine, crank, rod):
    """Free crank rotation (flywheel and load torque, `residual_at`): stiff flexible rods give
    the rigid-rod model's speed and main-bearing forces (< 0.1 % of the swing / peak)."""
    from cranktrain.dynamics.multibody.drive import LoadDrive, integrate_drive
    from cranktrain.dynamics.multibody.engine_model import crank_train_model

    base = crank_train_model(engine, crank, W)
    out = []
    for model in (with_rods(base, rod, flexible=False), with_rods(base, rod.stiffened(1e4))):
        res = integrate_drive(model, LoadDrive(0.12, 90.0), 0.1 * 4 * np.pi / W, np.pi / W / 180)
        ds = drive_dataset(model, res)
        out.append((res.speed, ds["main_bearing_force"].values))
    (w_r, f_r), (w_f, f_f) = out
    # measured 2.2e-7 of the speed swing and 1.5e-5 of the peak bearing force
    assert np.max(np.abs(w_f - w_r)) < 1e-3 * np.ptp(w_r)
    assert np.max(np.abs(f_f - f_r)) < 1e-3 * np.max(f_r)


@pytest.mark.slow
def test_opposed_piston_pull_rods_flexible_stiff_limit_and_tension():
    """Opposed-piston engine: inner push rods (125 mm) and outer pull rods (330 mm) built from
    the engine file (:func:`engine_rod_geometry`).  Stiff rods give the rigid-rod model's
    crankpin forces (< 0.1 %); the real pull rods stretch under the gas load (tension), the
    push rods shorten."""
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import (
        crank_train_model,
        engine_rod_geometry,
        with_flexible_rods,
    )
    from cranktrain.dynamics.multibody.flexible_rod import reduce_rod_mesh, rod_from_reduced
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state
    from cranktrain.geometry.connecting_rod import mesh_connecting_rod
    from cranktrain.spec import load_engine

    eng = load_engine("opposed-piston")
    w = 2000 * np.pi / 30
    rb = synthetic_crank(radii=(0.031, 0.027), throw_angles_deg=(0.0, 170.0))[0]
    body = body_from_reduced(rb).stiffened(1e4)
    base = crank_train_model(eng, body, w, gas_smoothing=0.0)
    rods = {}
    per_slider = []
    for cyl in eng.cylinders:
        for pst in cyl.pistons:
            g = engine_rod_geometry(eng, pst)
            if g.length not in rods:
                mesh = mesh_connecting_rod(g, 0.010)
                refs = {"big_end": (0, 0, 0), "small_end": (g.length, 0, 0)}
                red = reduce_rod_mesh(mesh, E_ROD, 0.3, 7850.0, 4, references=refs)
                rods[g.length] = rod_from_reduced(red)
            per_slider.append(rods[g.length])
    assert len(rods) == 2

    def rigid_equivalent(model, stiff):
        cyls = []
        for c, rod in zip(model.cylinders, per_slider, strict=True):
            cyls.append(dataclasses.replace(c, slider=rigid_slider_like(rod, c.slider)))
        out = dataclasses.replace(model, cylinders=tuple(cyls))
        if stiff is None:
            return out
        return with_flexible_rods(out, [r.stiffened(stiff) for r in per_slider])

    rigid, stiff = rigid_equivalent(base, None), rigid_equivalent(base, 1e4)
    real = rigid_equivalent(base, 1.0)
    t = np.linspace(0, 2 * np.pi / w, 180, endpoint=False)
    sols = {
        name: periodic_steady_state(m, cycle_angle=2 * np.pi, harmonics=48, adaptive=False)
        for name, m in (("rigid", rigid), ("stiff", stiff), ("real", real))
    }
    Fr = _pin_forces(rigid, t, *sols["rigid"].sample(t))
    Fs = _pin_forces(stiff, t, *sols["stiff"].sample(t))
    # issue 8: < 0.1 % of the peak; measured 7.1e-7
    assert np.max(np.abs(Fs - Fr)) < 1e-3 * np.max(np.abs(Fr))
    q = sols["real"].sample(t)[0]
    # measured: push rods -51 um .. -1.8 um, pull rods +4.3 um .. +259 um
    for k, c in enumerate(real.cylinders):
        u = q[:, real.rod_coordinates(k)[0]]
        if c.slider.linkage_sign < 0:
            assert u.max() > 5e-6 and u.max() > 3 * abs(u.min())  # pull rod: tension
        else:
            assert u.min() < -5e-6 and -u.min() > 3 * abs(u.max())  # push rod: compression


@pytest.mark.slow
def test_time_domain_from_quasi_static_start_reaches_the_steady_state_with_flexible_rods(
    engine, crank, rod
):
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state
    from cranktrain.dynamics.multibody.time_domain import integrate

    model = with_rods(crank_train_model(engine, crank, W), rod.with_damping(_modal_damping(rod)))
    ss = periodic_steady_state(model, harmonics=64, tolerance=2e-3)
    spc = 1440
    td = integrate(model, 4, spc, rho_inf=0.9, tangent_interval=4)
    assert td.periodicity < 5e-3
    last = slice(-spc - 1, None)
    t = td.t[last]
    qs = ss.sample(t - 3 * ss.period)
    fx = model.fixed
    r_td = model.residual(t, td.q[last], td.qd[last], td.qdd[last])[:, fx]
    r_ss = model.residual(t, *qs)[:, fx]
    assert np.max(np.abs(r_td - r_ss)) < 5e-3 * np.max(np.abs(r_ss))
    k = model.rod_coordinates(0)[0]
    assert np.max(np.abs(td.q[last, k] - qs[0][:, k])) < 5e-3 * np.max(np.abs(qs[0][:, k]))
