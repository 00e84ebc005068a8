"""Limits of the flexible crank train (issue 8).

References: the rigid crank-train analysis (`cranktrain.core.rigid`, an independent Newton-Euler
implementation) for a very stiff crankshaft, and the static FE solution of the full mesh (same
rigid spiders, sparse direct solve) at zero speed.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from dynamics_support import synthetic_crank

W = 3800 * np.pi / 30


@pytest.fixture(scope="module")
def reduced():
    return synthetic_crank()


def _pressure(model, engine):
    def pressure(omega, theta):
        return np.array(
            [
                c.gas_force(theta) / c.slider.area + engine.crankcase_pressure
                for c in model.cylinders
            ]
        )

    return pressure


def _steady(model, theta, harmonics=48):
    from cranktrain.dynamics.multibody.outputs import dynamics_dataset
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state

    ss = periodic_steady_state(model, harmonics=harmonics, adaptive=False)
    t = theta / model.omega
    return dynamics_dataset(model, t, *ss.sample(t))


def test_stiff_crankshaft_gives_rigid_crankpin_forces(engine, reduced):
    from cranktrain.core.rigid import rigid_analysis
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model

    body = body_from_reduced(reduced[0]).stiffened(1e4)
    model = crank_train_model(engine, body, W)
    theta = np.radians(np.arange(0.0, 720.0, 2.0))
    ds = _steady(model, theta)
    rg = rigid_analysis(engine, W, resolution=2.0, pressure=_pressure(model, engine))
    for name in ("crankpin_force_radial", "crankpin_force_tangential"):
        ref = rg[name].values
        # issue 8 asks for < 0.1 % of the peak; the elastic share left at 1e4 x stiffness is ~1e-6
        assert np.max(np.abs(ds[name].values - ref)) < 1e-3 * np.max(np.abs(ref)), name


def test_stiff_crankshaft_on_two_bearings_gives_rigid_bearing_forces(engine, reduced):
    """Two bearings: the rigid split is exact statics.  The crankshaft's own centrifugal load
    (its FE mass, not the engine file's point masses) is removed by superposition with the
    same model without rods; the engine variant has no rotating masses or counterweights."""
    from cranktrain.core.rigid import rigid_analysis
    from cranktrain.dynamics.multibody.bearings import RigidSupport
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model

    body = body_from_reduced(reduced[0]).stiffened(1e4)
    brs = (RigidSupport("journal_1", axial=True), RigidSupport("journal_4"))
    model = crank_train_model(engine, body, W, bearings=brs)
    alone = dataclasses.replace(model, cylinders=())
    theta = np.radians(np.arange(0.0, 720.0, 2.0))
    # reactions need the forcing resolved: 144 harmonics (engine order 72); at 48 the
    # truncated gas-force harmonics leave ~0.13 % of unbalanced load
    with_rods, without = _steady(model, theta, 144), _steady(alone, theta, 144)
    cyls = tuple(
        dataclasses.replace(
            c, pistons=tuple(dataclasses.replace(p, rotating_mass=0.0) for p in c.pistons)
        )
        for c in engine.cylinders
    )
    variant = dataclasses.replace(
        engine, cylinders=cyls, counterweights=(), main_bearing_positions=(-0.041, 0.205)
    )
    rg = rigid_analysis(variant, W, resolution=2.0, pressure=_pressure(model, engine))
    for c in ("x", "y"):
        got = (
            with_rods[f"main_bearing_force_{c}"].values - without[f"main_bearing_force_{c}"].values
        )
        ref = rg[f"main_bearing_force_{c}"].values
        # issue 8: < 0.1 % of the peak (measured 2.6e-5)
        assert np.max(np.abs(got - ref)) < 1e-3 * np.max(np.abs(ref)), c


def test_zero_speed_constant_gas_load_gives_static_fe_solution(engine, reduced):
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.slider_crank import slider_state
    from cranktrain.flex.reduction.interfaces import DOF_NAMES, Interface, spider_system

    rb, _mesh, K, _M = reduced
    body = body_from_reduced(rb)
    model = crank_train_model(engine, body, 0.0, gas=False)
    gas = 2.0e4
    cyl = dataclasses.replace(model.cylinders[0], gas_force=lambda th: gas + 0 * th)
    model = dataclasses.replace(model, cylinders=(cyl,))
    q = model.expand(model.quasi_static([0.0]))[0]
    # full mesh: the same rigid spiders, journals held radially (journal_1 axially), drive twist held
    itfs = [Interface(i.name, i.nodes, reference=i.reference) for i in rb.interfaces]
    sp_ = spider_system(rb.nodes, itfs)
    T = sp_.transform
    Kx = (T.T @ K @ T).tocsc()
    n_free = sp_.free_dofs.size
    ref = {i.name: k for k, i in enumerate(rb.interfaces)}

    def dof(name, comp):
        return n_free + 6 * ref[name] + DOF_NAMES.index(comp)

    held = [dof(f"journal_{j}", c) for j in range(1, 5) for c in ("ux", "uy")]
    held += [dof("journal_1", "uz"), dof("flywheel", "rz")]
    f = np.zeros(Kx.shape[0])
    z2 = np.zeros((1, 2))
    # the rod force follows the deflected crankpin (rod angle changes by ~3e-4 rad): apply the
    # force at the converged pin position, as a dead load, to the full model
    pin = body.reference_positions[body.reference("pin_1"), :2] + np.array(
        [q @ body.dof("pin_1", "ux"), q @ body.dof("pin_1", "uy")]
    )
    force = slider_state(cyl.slider, pin[None], z2, z2, gas).force[0]
    f[dof("pin_1", "ux")], f[dof("pin_1", "uy")] = force
    keep = np.setdiff1d(np.arange(Kx.shape[0]), held)
    x = np.zeros(Kx.shape[0])
    x[keep] = spla.spsolve(Kx[keep][:, keep], f[keep])
    u_full = T @ x
    u_reduced = rb.displacement_modes @ q
    # Craig-Bampton is exact for static loads at interface DOFs: agreement to solver round-off
    assert np.max(np.abs(u_reduced - u_full)) < 1e-6 * np.max(np.abs(u_full))
    assert np.max(np.abs(u_full)) > 1e-7  # a real deflection (about 10 micrometres)
