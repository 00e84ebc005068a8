"""Short hydrodynamic (Ocvirk) main bearings in the flexible crank train, time domain.

References:

* steady load: the short-bearing closed form (Ocvirk 1952; Hamrock, *Fundamentals of Fluid
  Film Lubrication*, ch. 12): load capacity ``W = mu omega r b³/(4 c²) · eps/(1-eps²)² ·
  sqrt(16 eps² + π²(1-eps²))`` (the Sommerfeld-number relation) and attitude angle
  ``tan phi = π sqrt(1-eps²)/(4 eps)``, for the bearing loads of a statically determinate
  two-bearing shaft (its reactions on rigid supports);
* firing engine: over a cycle the mean of the inertia forces vanishes (up to the momentum
  change over the window), so the cycle-mean bearing reactions' resultant and moment equal
  those of the same crank train on rigid bearings (harmonic balance, 144 harmonics).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from dynamics_support import RJ, synthetic_crank

FILM = {"clearance": 30e-6, "width": 0.02, "radius": RJ}


@pytest.fixture(scope="module")
def body():
    from cranktrain.dynamics.multibody.bodies import body_from_reduced

    return body_from_reduced(synthetic_crank()[0])


def test_steady_load_eccentricity_matches_the_short_bearing_closed_form(engine, body):
    from cranktrain.dynamics.multibody.bearings import OcvirkBearing, RigidSupport
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.outputs import dynamics_dataset
    from cranktrain.dynamics.multibody.time_domain import integrate

    omega = 2000 * np.pi / 30
    # a balanced shaft (no own unbalance) under a steady block-frame load: its weight at
    # g = 130 m/s² (about 750 N), no rods; two bearings, so the split is statics
    balanced = dataclasses.replace(body, centrifugal_load=np.zeros(body.n))
    brs = (
        OcvirkBearing("journal_1", viscosity=0.01, axial_stiffness=1e8, **FILM),
        OcvirkBearing("journal_4", viscosity=0.01, **FILM),
    )
    model = crank_train_model(engine, balanced, omega, bearings=brs, gas=False, gravity=130.0)
    model = dataclasses.replace(model, cylinders=())
    rigid = dataclasses.replace(
        model,
        bearings=(RigidSupport("journal_1", axial=True), RigidSupport("journal_4")),
    )
    qs = rigid.expand(rigid.quasi_static([0.0]))
    ref = dynamics_dataset(rigid, [0.0], qs, 0 * qs, 0 * qs)
    spc = 360
    res = integrate(model, 3, spc, cycle_angle=2 * np.pi, tangent_interval=1, max_iterations=100)
    sl = slice(-spc - 1, -1)  # the third revolution: the start (centred journals) has decayed
    ds = dynamics_dataset(model, res.t[sl], res.q[sl], res.qd[sl], res.qdd[sl])
    for k, br in enumerate(brs):
        load = np.array(
            [ref["main_bearing_force_x"].values[k, 0], ref["main_bearing_force_y"].values[k, 0]]
        )
        W = float(np.hypot(*load))
        eps_ref = brentq(lambda e, br=br, W=W: float(br.load_capacity(e, omega)) - W, 1e-9, 0.99)
        phi_ref = math.atan(math.pi * math.sqrt(1 - eps_ref**2) / (4 * eps_ref))
        e = np.stack([ds["journal_orbit_x"].values[k], ds["journal_orbit_y"].values[k]], -1)
        eps = np.hypot(e[:, 0], e[:, 1]) / br.clearance
        phi = np.arctan2(load[0] * e[:, 1] - load[1] * e[:, 0], e @ load)
        # the flexible shaft's weight turns in its own frame and leaves a 1x vibration of
        # ±4e-4 in eps; measured mean deviations 1.3e-3 (eps) and 0.13 deg (attitude)
        assert np.mean(eps) == pytest.approx(eps_ref, rel=5e-3), k
        assert math.degrees(abs(np.mean(phi) - phi_ref)) < 0.5, k
        assert np.ptp(eps) < 2e-3
        # the film carries the static load
        mean = [
            ds["main_bearing_force_x"].values[k].mean(),
            ds["main_bearing_force_y"].values[k].mean(),
        ]
        assert np.hypot(*(np.array(mean) - load)) < 5e-3 * W


@pytest.mark.slow  # ~1 min: the film needs 1 deg steps (at 2 deg the first Newton step fails)
def test_three_cylinder_engine_on_film_bearings(engine, body):
    from cranktrain.dynamics.multibody.bearings import MAX_ECCENTRICITY
    from cranktrain.dynamics.multibody.engine_model import crank_train_model
    from cranktrain.dynamics.multibody.outputs import dynamics_dataset
    from cranktrain.dynamics.multibody.steady_state import periodic_steady_state
    from cranktrain.dynamics.multibody.time_domain import integrate

    omega = 3800 * np.pi / 30
    model = crank_train_model(
        engine,
        body,
        omega,
        bearings="ocvirk",
        clearance=FILM["clearance"],
        width=FILM["width"],
        journal_radius=RJ,
        viscosity=0.02,
    )
    spc = 720  # 1 deg steps
    res = integrate(model, 1.1, spc, tangent_interval=1, max_iterations=100)
    sl = slice(-spc - 1, -1)
    t = res.t[sl]
    ds = dynamics_dataset(model, t, res.q[sl], res.qd[sl], res.qdd[sl])
    eps = np.hypot(ds["journal_orbit_x"], ds["journal_orbit_y"]).values / FILM["clearance"]
    assert np.max(eps) < MAX_ECCENTRICITY  # inside the clearance (dynamics_dataset checks too)
    assert np.min(np.max(eps, axis=1)) > 0.5  # every bearing carries real load
    rigid = crank_train_model(engine, body, omega)
    ss = periodic_steady_state(rigid, harmonics=144, adaptive=False)
    dr = dynamics_dataset(rigid, t, *ss.sample(t))
    z = body.reference_positions[[body.reference(j) for j in ds["bearing_reference"].values], 2]
    total = None
    for c in ("x", "y"):
        got = ds[f"main_bearing_force_{c}"].values.mean(axis=1)
        ref = dr[f"main_bearing_force_{c}"].values.mean(axis=1)
        total = abs(ref.sum()) if total is None else max(total, abs(ref.sum()))
        # momentum change over a not yet periodic window: ~1 N against 6.8 kN
        assert abs(got.sum() - ref.sum()) < 2e-3 * 6837.0, c
        assert abs(got @ z - ref @ z) < 2e-3 * 6837.0 * np.ptp(z), c
    assert total > 6000.0  # the reference is the real mean load, not a cancellation
