"""Flexible rod at zero deformation = the rigid slider (push and pull rods, tilted axes, pin
offsets, weight), and the rod rows' tangent consistent with the residual.

Reference: :func:`~cranktrain.dynamics.multibody.slider_crank.slider_state`, the closed-form
rigid rod checked against a Newton-Euler solution in ``tests/*/test_dynamics_slider*``."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dynamics_rod_support import reduced_rod
from dynamics_support import synthetic_crank


@pytest.fixture(scope="module")
def rod():
    from cranktrain.dynamics.multibody.flexible_rod import rod_from_reduced

    return rod_from_reduced(reduced_rod()[0])


@pytest.mark.parametrize(
    ("sign", "axis_deg", "offset"), [(1.0, 0.0, 0.0), (1.0, 30.0, 2e-3), (-1.0, 180.0, -1.5e-3)]
)
def test_undeformed_flexible_rod_gives_the_rigid_slider(rod, sign, axis_deg, offset):
    from cranktrain.dynamics.multibody.flexible_rod import rod_state
    from cranktrain.dynamics.multibody.slider_crank import slider_state

    # the rigid slider of the rod's own mass properties; the rod's CG lies on its chord
    # only to the mesh's asymmetry (first_moment y / m = -0.2 um), so the tolerance is 1e-6
    sl = rod.rigid_slider(
        0.4, 4.3e-3, axis_angle=np.radians(axis_deg), pin_offset=offset, linkage_sign=sign
    )
    rng = np.random.default_rng(11)
    th = rng.uniform(0, 2 * np.pi, 16)
    r = 0.038
    p = r * np.stack([-np.sin(th), np.cos(th)], -1)
    v = 400 * r * np.stack([-np.cos(th), -np.sin(th)], -1) + rng.standard_normal((16, 2))
    a = -(400**2) * p + 100 * rng.standard_normal((16, 2))
    z = np.zeros((16, rod.n))
    gas = rng.uniform(-5e3, 4e4, 16)
    got = rod_state(rod, sl, p, v, a, z, z, z, gas, 9.81)
    ref = slider_state(sl, p, v, a, gas, 9.81)
    scale = np.max(np.abs(ref.force))
    np.testing.assert_allclose(got.force, ref.force, atol=1e-6 * scale)
    np.testing.assert_allclose(got.piston_position, ref.piston_position, atol=1e-12)
    np.testing.assert_allclose(got.piston_acceleration, ref.piston_acceleration, rtol=1e-10)
    # the stretch row is the chord force (compression positive) on the rigid trajectory
    assert np.all(np.isfinite(got.rows))


def test_rod_tangent_blocks_match_finite_differences_of_the_residual(rod):
    """linear_parts' rod blocks (used by both solvers) against central differences of the
    full residual at a perturbed state (an independent evaluation path)."""
    from cranktrain.dynamics.multibody.bodies import body_from_reduced
    from cranktrain.dynamics.multibody.engine_model import crank_train_model, with_flexible_rods
    from cranktrain.spec import load_engine

    base = crank_train_model(
        load_engine("three-cylinder"), body_from_reduced(synthetic_crank()[0]), 400.0
    )
    model = with_flexible_rods(base, rod)
    model = dataclasses.replace(model, cylinders=model.cylinders[:1])
    rng = np.random.default_rng(5)
    n = model.n
    idx = model.rod_coordinates(0)
    scale = np.full(n, 1e-6)
    scale[idx] = 1e-6 / rod.coordinate_scale
    q, qd, qdd = (scale * rng.standard_normal(n) * f for f in (1.0, 400.0, 400.0**2))
    t = np.array([0.0031])
    Me, Ce, Ke = model.linearisation(t, q[None], qd[None], qdd[None])
    pin = [model.body.dof_index("pin_1", c) for c in ("ux", "uy")]
    cols = np.concatenate([pin, idx])  # the crankpin and the rod: where the rod blocks act
    for J, which in ((Ke, 0), (Ce, 1), (Me, 2)):
        for j in cols:
            # step 1e-2 of the state's scale: at 1e-3 the damping columns of the rod were
            # rounding-limited (worst entry at 0.5-1.5x the tolerance, depending on the
            # reduced body's last fixed-interface modes); at 1e-2 and 1e-1 it is 0.08-0.2x
            h = 1e-2 * scale[j] * (1.0, 400.0, 400.0**2)[which]
            args_p = [q.copy(), qd.copy(), qdd.copy()]
            args_m = [q.copy(), qd.copy(), qdd.copy()]
            args_p[which][j] += h
            args_m[which][j] -= h
            col = (
                model.residual(t, *(x[None] for x in args_p))
                - model.residual(t, *(x[None] for x in args_m))
            )[0] / (2 * h)
            assert np.allclose(J[0][:, j], col, rtol=1e-4, atol=1e-5 * np.max(np.abs(col)) + 1e-9)
