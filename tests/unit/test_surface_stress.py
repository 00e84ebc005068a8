"""Membrane-coating surface stress (:mod:`cranktrain.flex.surface_stress`) against closed forms.

* Uniaxial stress ``σ e_x e_x`` (``u = σ/E (x, −ν y, −ν z)``, traction-free on the four long
  faces of a box, loaded on its ends): the plane stress of those faces' tangential strain is
  ``σ e_x e_x`` exactly at every node off the ends (tet10 represents the linear field
  exactly, so to round-off); on the loaded ends the membrane reading does not hold, as it
  should not.
* Pure shear ``τ (e_x e_y + e_y e_x)`` (``u = τ/G (y, 0, 0)``, traction-free on the faces
  normal to z): the nodes inside those faces carry ``τ`` in xy and nothing else.
* It is linear in the displacement fields (several at once, scaled and summed).
"""

from __future__ import annotations

import numpy as np
import pytest

from cranktrain.flex.stress import boundary_node_ids
from cranktrain.flex.surface_stress import membrane_stress

E, NU = 206e9, 0.3


def test_uniaxial_stress_is_exact_on_every_face(box_mesh):
    x = box_mesh.nodes
    sigma = 100e6
    u = (sigma / E * np.column_stack([x[:, 0], -NU * x[:, 1], -NU * x[:, 2]])).reshape(-1, 1)
    ids = boundary_node_ids(x, box_mesh.cells)
    ids = ids[(x[ids, 0] > 1e-9) & (x[ids, 0] < 0.06 - 1e-9)]  # off the loaded ends
    s = membrane_stress(x, box_mesh.cells, u, E, NU, ids)[:, :, 0]
    expected = np.zeros(6)
    expected[0] = sigma
    np.testing.assert_allclose(s, np.tile(expected, (ids.size, 1)), atol=1e-6 * sigma)


def test_pure_shear_on_the_faces_it_leaves_free(box_mesh):
    x = box_mesh.nodes
    tau = 50e6
    G = E / (2 * (1 + NU))
    u = np.zeros((len(x), 3))
    u[:, 0] = tau / G * x[:, 1]
    on_z = np.isclose(x[:, 2], 0.0) | np.isclose(x[:, 2], 0.02)
    inside = (x[:, 0] > 1e-9) & (x[:, 0] < 0.06 - 1e-9) & (x[:, 1] > 1e-9) & (x[:, 1] < 0.02 - 1e-9)
    ids = np.flatnonzero(on_z & inside)
    s = membrane_stress(x, box_mesh.cells, u.reshape(-1, 1), E, NU, ids)[:, :, 0]
    expected = np.zeros(6)
    expected[5] = tau  # Voigt (xx, yy, zz, yz, xz, xy)
    np.testing.assert_allclose(s, np.tile(expected, (ids.size, 1)), atol=1e-6 * tau)


def test_linear_in_the_fields(box_mesh):
    rng = np.random.default_rng(3)
    x = box_mesh.nodes
    u = rng.normal(size=(3 * len(x), 2)) * 1e-6
    ids = boundary_node_ids(x, box_mesh.cells)[::7]
    both = membrane_stress(x, box_mesh.cells, u, E, NU, ids)
    combo = membrane_stress(x, box_mesh.cells, u @ np.array([2.0, -0.5]), E, NU, ids)[:, :, 0]
    np.testing.assert_allclose(combo, both @ np.array([2.0, -0.5]), rtol=1e-10, atol=1e-3)


def test_a_node_inside_is_refused(box_mesh):
    from cranktrain.errors import MeshError

    inside = np.setdiff1d(
        np.arange(len(box_mesh.nodes)), boundary_node_ids(box_mesh.nodes, box_mesh.cells)
    )
    with pytest.raises(MeshError, match="no boundary face"):
        membrane_stress(
            box_mesh.nodes,
            box_mesh.cells,
            np.zeros((3 * len(box_mesh.nodes), 1)),
            E,
            NU,
            inside[:1],
        )
