"""Opposed-piston engine (push and pull rods sharing one chamber) in the flexible crank train.

Reference: the rigid opposed-piston model :func:`cranktrain.core.opposed.analysis.opposed_analysis`
(an independent implementation: two-mass rods, rod force from the piston's equation of
motion, pull-rod kinematics from :mod:`cranktrain.core.opposed.model`).  Its rods are two-mass
equivalents, so the engine variant here gives every rod the inertia that makes the two-mass
model exact, ``I_cg = m c (L - c)``; the big-end share ``m (L - c) / L`` then turns with the
crankpin, and its centrifugal force is part of our crankpin force (the reference lists it
apart).  The crankshaft is a small synthetic two-throw shaft (inner throw R = 31 mm at 0 deg,
outer throw R = 27 mm at 170 deg, as in the example) stiffened 10⁴ times.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dynamics_support import synthetic_crank

W = 2000 * np.pi / 30


@pytest.fixture(scope="module")
def engine():
    from cranktrain.spec import load_engine

    eng = load_engine("opposed-piston")

    def two_mass(p):
        c, L, m = p.rod.cg_from_big_end, p.rod.length, p.rod.mass
        return dataclasses.replace(p, rod=dataclasses.replace(p.rod, inertia=m * c * (L - c)))

    cyls = tuple(
        dataclasses.replace(c, pistons=tuple(two_mass(p) for p in c.pistons)) for c in eng.cylinders
    )
    return dataclasses.replace(eng, cylinders=cyls)


def test_stiff_crankshaft_gives_the_rigid_opposed_piston_loads(engine):
    from cranktrain.core.opposed.analysis import opposed_analysis
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.outputs import dynamics_dataset
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state

    rb = synthetic_crank(radii=(0.031, 0.027), throw_angles_deg=(0.0, 170.0))[0]
    body = body_from_reduced(rb).stiffened(1e4)
    # the example's pressure is a Gaussian sum (smooth): no smoothing, the same samples
    model = crank_train_model(engine, body, W, gas_smoothing=0.0)
    signs = [c.slider.linkage_sign for c in model.cylinders]
    assert signs == [1.0, -1.0, 1.0, -1.0]  # inner push rods, outer pull rods
    ss = periodic_steady_state(model, cycle_angle=2 * np.pi, harmonics=48, adaptive=False)
    op = opposed_analysis(engine, [W], n=360)
    theta = op["theta"].values
    ds = dynamics_dataset(model, theta / W, *ss.sample(theta / W))
    ref_pin = op["crankpin_force"].isel(speed=0).values  # (cylinder, piston, xy, theta)
    k = 0
    for j, cyl in enumerate(engine.cylinders):
        for i, p in enumerate(cyl.pistons):
            pin = np.einsum("tij,j->it", model.rotation(theta), model.matrices.pins[k][1])
            ref = ref_pin[j, i] + p.rod.big_end_mass * W**2 * pin
            got = np.stack([ds["crankpin_force_x"].values[k], ds["crankpin_force_y"].values[k]])
            # issue 8: < 0.1 % of the peak; measured 3.8e-7 (elastic share at 1e4 x stiffness)
            assert np.max(np.abs(got - ref)) < 1e-3 * np.max(np.abs(ref)), (j, p.linkage)
            k += 1
    # pull rods are in tension under gas load: the rod force on the big end is negative
    axial = ds["big_end_force_axial"].values
    assert np.min(axial[1]) < -0.5 * np.max(np.abs(axial[1]))
    torque = op["torque"].isel(speed=0).values
    # measured 4.6e-6 of the peak torque
    got_t = ds["flywheel_torque"].values
    assert np.max(np.abs(got_t - torque)) < 1e-3 * np.max(np.abs(torque))
