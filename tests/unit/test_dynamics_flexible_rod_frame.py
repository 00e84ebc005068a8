"""The flexible rod's chord frame does not depend on how the rod mesh is placed: the same rod
meshed at another position and orientation (eye axes not along z) gives the same rod
(mass properties, reduced matrices of the eye coordinates, frequencies, big-end force and
rod rows), so any user rod mesh with two bore node sets is accepted."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.spatial.transform import Rotation

from dynamics_rod_support import E_ROD, NU_ROD, RHO_ROD, ROD_LENGTH, rod_mesh


@pytest.fixture(scope="module")
def rods():
    from cranktrain.dynamics.multibody.flexible_rod import reduce_rod_mesh, rod_from_reduced

    mesh = rod_mesh(0.01)
    refs = {"big_end": np.zeros(3), "small_end": np.array([ROD_LENGTH, 0.0, 0.0])}
    a = rod_from_reduced(reduce_rod_mesh(mesh, E_ROD, NU_ROD, RHO_ROD, 4, references=refs))
    R = Rotation.from_euler("xyz", [70.0, -25.0, 40.0], degrees=True).as_matrix()
    b = np.array([0.3, -0.1, 0.05])
    moved = type(mesh)(mesh.nodes @ R.T + b, mesh.cells, dict(mesh.node_sets), name="moved")
    refs2 = {k: R @ v + b for k, v in refs.items()}
    rb2 = reduce_rod_mesh(moved, E_ROD, NU_ROD, RHO_ROD, 4, references=refs2)
    return a, rod_from_reduced(rb2, axis=R[:, 2])


def test_mass_properties_and_eye_coordinates_are_placement_independent(rods):
    a, b = rods
    assert b.length == pytest.approx(a.length, rel=1e-12)
    assert b.mass == pytest.approx(a.mass, rel=1e-10)
    assert b.spin_inertia == pytest.approx(a.spin_inertia, rel=1e-9)
    np.testing.assert_allclose(b.first_moment, a.first_moment, atol=1e-9 * a.mass * a.length)
    s = slice(0, 3)  # stretch and eye rotations: physical, sign-defined coordinates
    for name in ("stiffness", "mass_matrix", "gyroscopic", "centrifugal"):
        A, B = getattr(a, name)[s, s], getattr(b, name)[s, s]
        np.testing.assert_allclose(B, A, atol=1e-7 * np.max(np.abs(A)), err_msg=name)
    for name in ("centrifugal_load", "spin_momentum"):
        A, B = getattr(a, name)[s], getattr(b, name)[s]
        np.testing.assert_allclose(B, A, atol=1e-7 * np.max(np.abs(A)), err_msg=name)
    fa = eigh(a.stiffness, a.mass_matrix, eigvals_only=True)
    fb = eigh(b.stiffness, b.mass_matrix, eigvals_only=True)
    np.testing.assert_allclose(fb, fa, rtol=1e-7)


def test_big_end_force_and_rod_rows_are_placement_independent(rods):
    from cranktrain.dynamics.multibody.flexible_rod import rod_state

    a, b = rods
    sl = a.rigid_slider(0.4, 4e-3)
    rng = np.random.default_rng(3)
    p = np.array([[0.02, 0.03], [-0.035, 0.01]])
    v, acc = 5 * rng.standard_normal((2, 2)), 3e3 * rng.standard_normal((2, 2))
    x = np.zeros((2, a.n))
    xd, xdd = np.zeros_like(x), np.zeros_like(x)
    x[:, :3] = [[-2e-5, 1e-4, -3e-4], [1e-5, -2e-4, 1e-4]]
    xd[:, :3] = 400 * rng.standard_normal((2, 3)) * 1e-4
    xdd[:, :3] = 1e5 * rng.standard_normal((2, 3)) * 1e-4
    sa = rod_state(a, sl, p, v, acc, x, xd, xdd, 1e4, 9.81)
    sb = rod_state(b, sl, p, v, acc, x, xd, xdd, 1e4, 9.81)
    np.testing.assert_allclose(sb.force, sa.force, rtol=1e-7, atol=1e-7 * np.abs(sa.force).max())
    np.testing.assert_allclose(
        sb.rows[:, :3], sa.rows[:, :3], atol=1e-7 * np.abs(sa.rows[:, :3]).max()
    )


def test_missing_interface_and_bad_axis_are_errors(rods):
    from cranktrain.dynamics.multibody.flexible_rod import rod_from_reduced
    from cranktrain.errors import SolverError
    from dynamics_rod_support import reduced_rod

    rb = reduced_rod()[0]
    with pytest.raises(SolverError, match="no interface 'eye'"):
        rod_from_reduced(rb, small_end="eye")
    with pytest.raises(SolverError, match="perpendicular to the eye axis"):
        rod_from_reduced(rb, axis=(1.0, 0.0, 0.0))
