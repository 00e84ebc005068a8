"""Free crank rotation (flywheel inertia + load torque) against the rigid energy equation.

References (closed forms, independent of the integrator and of the drive's equations):

* speed fluctuation at a load torque equal to the mean torque: for a rigid crank train the
  energy equation ``d/dθ (½ J(θ) ω²) = T_gas(θ) - T_load`` with the rigid torque at constant
  speed ω0, ``T_rig = T_gas - ½ J'(θ) ω0²`` (:func:`cranktrain.core.rigid.rigid_analysis`),
  integrates to ``ω(θ)² = ω0² + 2 ∫(T_rig - T_load) dθ / J(θ)``, where ``J(θ) = J(0) -
  (2/ω0²) ∫ T_inertia dθ``; and the first-order flywheel estimate
  ``Δω ≈ ΔE / (J ω0)`` (:func:`cranktrain.core.torque.speed_irregularity`);
* run-up under a constant driving torque: ``ω(t) = T t / J`` for a rotor alone, and
  ``½ J(θ) ω² = T θ`` with the slider-crank's angle-dependent inertia.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dynamics_support import drive_dataset, synthetic_crank

W0 = 3800 * np.pi / 30
FLYWHEEL = 0.12


@pytest.fixture(scope="module")
def stiff_body():
    from cranktrain.dynamics.multibody.bodies import body_from_reduced

    return body_from_reduced(synthetic_crank()[0]).stiffened(1e4)


def _slider_inertia(model, theta):
    """Σ 2 T_slider at unit crank speed on the rigid trajectory [kg m²] (rods and pistons)."""
    from cranktrain.dynamics.multibody.slider_crank import slider_energy, slider_state

    theta = np.atleast_1d(theta)
    z = np.zeros((theta.size, model.body.n))
    R = model.rotation(theta)
    one, zero = np.ones(theta.size), np.zeros(theta.size)
    J = np.zeros(theta.size)
    for k, c in enumerate(model.cylinders):
        p, v, a = model.pin_kinematics(k, R, z, z, z, one, zero)
        J += 2 * slider_energy(c.slider, slider_state(c.slider, p, v, a), p, v)
    return J


@pytest.mark.slow  # the drive against its energy equation stays in the default suite: the run-up tests below
def test_load_at_mean_torque_gives_the_rigid_speed_fluctuation(engine, stiff_body):
    from cranktrain.core.rigid import rigid_analysis
    from cranktrain.core.torque import speed_irregularity
    from cranktrain.dynamics.multibody.drive import LoadDrive, integrate_drive
    from cranktrain.dynamics.multibody.engine_model import crank_train_model

    model = crank_train_model(engine, stiff_body, W0)

    def pressure(omega, theta):
        return np.array(
            [
                c.gas_force(theta) / c.slider.area + engine.crankcase_pressure
                for c in model.cylinders
            ]
        )

    rg = rigid_analysis(engine, W0, resolution=0.5, pressure=pressure)
    t_mean = float(rg["mean_torque"])
    drive = LoadDrive(FLYWHEEL, t_mean)
    period = 4 * np.pi / W0
    spc = 360
    res = integrate_drive(model, drive, 2 * period, period / spc)
    # closed form on the rigid analysis' grid
    th = np.radians(rg["crank_angle"].values)
    dth = th[1] - th[0]
    t_rig, t_in = rg["torque"].values, rg["inertia_torque"].values
    work = np.concatenate([[0.0], np.cumsum(0.5 * (t_rig[1:] + t_rig[:-1] - 2 * t_mean) * dth)])
    i_in = np.concatenate([[0.0], np.cumsum(0.5 * (t_in[1:] + t_in[:-1]) * dth)])
    j0 = stiff_body.spin_inertia + FLYWHEEL + _slider_inertia(model, 0.0)[0]
    omega_ref = np.sqrt(W0**2 + 2 * work / (j0 - 2 * i_in / W0**2))
    got = res.speed
    ref = np.interp(np.mod(res.angle, 4 * np.pi), th, omega_ref, period=4 * np.pi)
    swing = np.ptp(omega_ref)
    # measured 3e-4 of the swing at 0.5 deg steps (time discretisation, O(h²)); the crankshaft's
    # elastic share at 1e4 x stiffness is ~1e-6
    assert np.max(np.abs(got - ref)) < 2e-3 * swing
    # no drift: both cycles take the closed form's time ∮ dθ / ω (0.7 % less than 4π/ω0 here,
    # since ω(θ) >= ω0 over most of the cycle from this start)
    t_cycle = np.sum(0.5 * (1 / omega_ref[1:] + 1 / omega_ref[:-1]) * dth) + dth / omega_ref[-1]
    t1, t2 = np.interp([4 * np.pi, 8 * np.pi], res.angle, res.t)
    assert t1 == pytest.approx(t_cycle, rel=1e-5)
    assert t2 - t1 == pytest.approx(t_cycle, rel=1e-5)
    assert abs(4 * np.pi / t_cycle - W0) < swing  # mean speed stays within the swing of ω0
    # the torque on the flywheel (reaction row of the drive point) drives the flywheel and the
    # load: J_f α + T_load (measured 2.4e-7 of its swing)

    ds = drive_dataset(model, res)
    on_flywheel = FLYWHEEL * res.acceleration + t_mean
    err = np.max(np.abs(ds["flywheel_torque"].values - on_flywheel))
    assert err < 1e-5 * np.ptp(on_flywheel)
    # first-order flywheel estimate: Δω ≈ ΔE / (J ω0); its neglected terms are Δω/ω0 (1.3 %)
    # and the slider inertia's swing over J (1.5 %), so a 4 % tolerance
    delta = speed_irregularity(t_rig, 4 * np.pi, stiff_body.spin_inertia + FLYWHEEL, W0)
    last = res.speed[-spc - 1 :]
    assert np.ptp(last) == pytest.approx(float(delta) * W0, rel=0.04)


def test_run_up_of_the_crankshaft_alone_is_linear_in_time(engine, stiff_body):
    from cranktrain.dynamics.multibody.drive import LoadDrive, integrate_drive
    from cranktrain.dynamics.multibody.engine_model import crank_train_model

    model = crank_train_model(engine, stiff_body, 0.0, gas=False)
    model = dataclasses.replace(model, cylinders=())
    torque = 150.0
    drive = LoadDrive(FLYWHEEL, -torque)
    res = integrate_drive(model, drive, 0.06, 2e-4, omega0=0.0)
    J = stiff_body.spin_inertia + FLYWHEEL
    # exact for a rigid rotor.  The torque applied suddenly at the flywheel rings the
    # (stiffened) torsion mode, 1.7e-6 of the final speed at first, damped out within ~25 ms
    # (modal damping, rho_inf = 0.9); afterwards the elastic share is ~1e-10
    late = res.t > 0.03
    err = np.abs(res.speed - torque * res.t / J)
    assert np.max(err) < 1e-5 * res.speed[-1]
    assert np.max(err[late]) < 1e-8 * res.speed[-1]
    assert np.max(np.abs(res.angle - 0.5 * torque * res.t**2 / J)) < 1e-7 * res.angle[-1]


def test_run_up_with_rods_and_pistons_follows_the_energy_equation(engine, stiff_body):
    from cranktrain.dynamics.multibody.drive import LoadDrive, integrate_drive
    from cranktrain.dynamics.multibody.engine_model import crank_train_model

    model = crank_train_model(engine, stiff_body, 0.0, gas=False)
    torque = 400.0
    drive = LoadDrive(FLYWHEEL, -torque)
    res = integrate_drive(model, drive, 0.08, 2e-4, omega0=0.0)
    J = stiff_body.spin_inertia + FLYWHEEL + _slider_inertia(model, res.angle)
    ref = np.sqrt(2 * torque * res.angle / J)
    assert res.angle[-1] > 2 * np.pi  # more than a revolution: the slider inertia swings
    # measured 2e-6 of the final speed (O(h²) of the integrator)
    assert np.max(np.abs(res.speed - ref)) < 1e-4 * res.speed[-1]


def test_speed_dependent_load_law():
    from cranktrain.dynamics.multibody.drive import LoadDrive
    from cranktrain.errors import SolverError

    d = LoadDrive(0.1, 10.0, 2e-4)
    assert d.torque(np.array([0.0, 300.0, -300.0])) == pytest.approx([10.0, 28.0, -8.0])
    with pytest.raises(SolverError):
        LoadDrive(-1.0)


def _piston_group_potential(model, theta, gravity):
    """Weight potential of each cylinder's rod and piston [J], closed-form slider-crank
    geometry of a vertical bore without pin offset: piston pin at height
    ``p_y + sqrt(L² - p_x²)``, rod centre of gravity at ``p_y + (c/L) sqrt(L² - p_x²)``,
    with the crankpin ``p = R(θ) X_pin`` (rigid crank)."""
    V = np.zeros(theta.size)
    for cyl in model.cylinders:
        s = cyl.slider
        assert s.pin_offset == 0.0 and s.axis_angle == 0.0
        X = model.body.reference_positions[model.body.reference(cyl.pin), :2]
        px = np.cos(theta) * X[0] - np.sin(theta) * X[1]
        py = np.sin(theta) * X[0] + np.cos(theta) * X[1]
        h = np.sqrt(s.rod_length**2 - px**2)
        V += gravity * (s.piston_mass * (py + h) + s.rod_mass * (py + s.rod_cg / s.rod_length * h))
    return V


@pytest.mark.slow  # the drive's energy balance stays in the default suite: test_run_up_with_rods_and_pistons_follows_the_energy_equation
def test_free_rotation_under_gravity_conserves_energy(engine, stiff_body):
    """No gas, no load torque, no damping, weight 20 g: one piston group makes the crank
    train a pendulum whose speed swings by ~8 %; kinetic plus weight potential energy,
    ``½ J(θ) ω² + V(θ)``, must stay constant (closed-form geometry; J(θ) from the slider
    kinetic energy).  The crankshaft's own weight torque is checked on a body whose first
    moment is moved off the axis: a physical pendulum, ``½ J ω² + g (R(θ) m c)_y``."""
    from cranktrain.dynamics.multibody.drive import LoadDrive, integrate_drive
    from cranktrain.dynamics.multibody.engine_model import crank_train_model

    g = 20 * 9.81
    # at 25 rad/s the stiffened body's deflections are ~1e-9 m: a 1e-9 Newton tolerance on
    # them is below round-off of the residual; 1e-7 still leaves the energy error O(h²)
    NEWTON = 1e-7
    body = dataclasses.replace(stiff_body, damping=0 * stiff_body.damping)
    full = crank_train_model(engine, body, 25.0, gas=False)
    one = dataclasses.replace(full, cylinders=full.cylinders[:1], gravity=g)
    res = integrate_drive(one, LoadDrive(FLYWHEEL, 0.0), 0.4, 2e-4, omega0=25.0, newton_tol=NEWTON)
    J = body.spin_inertia + FLYWHEEL + _slider_inertia(one, res.angle)
    c = body.first_moment
    V = _piston_group_potential(one, res.angle, g)
    V += g * (np.sin(res.angle) * c[0] + np.cos(res.angle) * c[1])
    E = 0.5 * J * res.speed**2 + V
    swing = np.ptp(res.speed) / res.speed.mean()
    assert swing > 0.05 and res.angle[-1] > 2 * np.pi  # the weight matters, a full turn
    # measured 1.6e-6 of the kinetic energy (O(h²)); without the rod-group weight 5e-2
    assert np.ptp(E) < 1e-4 * E.mean()

    kinetic = 0.5 * (body.spin_inertia + FLYWHEEL) * 25.0**2
    offset = np.array([0.16 * kinetic / (2 * g), 0.0, 0.0])  # m e [kg m]: a 16 % energy swing
    rotor = dataclasses.replace(body, first_moment=offset)
    alone = dataclasses.replace(full, body=rotor, cylinders=(), gravity=g)
    res = integrate_drive(
        alone, LoadDrive(FLYWHEEL, 0.0), 0.4, 2e-4, omega0=25.0, newton_tol=NEWTON
    )
    E = 0.5 * (rotor.spin_inertia + FLYWHEEL) * res.speed**2 + g * offset[0] * np.sin(res.angle)
    assert np.ptp(res.speed) / res.speed.mean() > 0.05
    assert np.ptp(E) < 1e-4 * E.mean()
