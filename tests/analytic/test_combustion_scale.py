"""Per-cylinder pressure scaling (``combustion_scale`` of a ``[[cylinder]]``): the cylinder's
pressure rise over its motored trace scaled, ``p_s = p_m + s (p - p_m)``.

References (closed forms of the definition, independent of the pressure model):

* ``s = 1`` is the engine file's pressure, ``s = 0`` the misfire (motored) trace, bit for bit;
* indicated work is linear in the pressure, so ``W_s = W_m + s (W - W_m)`` exactly, and the
  engine's mean torque moves by ``(s - 1)(W - W_m) / cycle angle`` (a weak cylinder costs the
  share of its combustion work);
* only the scaled cylinder changes.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cranktrain.core.pressure import cylinder_pressure
from cranktrain.core.rigid import rigid_analysis
from cranktrain.spec import load_engine

OMEGA = 3800 * np.pi / 30


def _scaled(engine, cylinder: int, s: float):
    cyls = tuple(
        dataclasses.replace(c, combustion_scale=s) if c.index == cylinder else c
        for c in engine.cylinders
    )
    return dataclasses.replace(engine, cylinders=cyls)


@pytest.fixture(scope="module")
def engine():
    return load_engine("three-cylinder")


def test_scale_one_is_the_file_and_zero_the_misfire(engine):
    alpha = np.radians(np.arange(-360.0, 360.0, 0.5))
    p = cylinder_pressure(engine, 2, OMEGA, alpha)
    assert np.array_equal(cylinder_pressure(_scaled(engine, 2, 1.0), 2, OMEGA, alpha), p)
    motored = cylinder_pressure(engine, 2, OMEGA, alpha, motored=True)
    np.testing.assert_allclose(
        cylinder_pressure(_scaled(engine, 2, 0.0), 2, OMEGA, alpha), motored, rtol=1e-15
    )
    half = cylinder_pressure(_scaled(engine, 2, 0.5), 2, OMEGA, alpha)
    np.testing.assert_allclose(half, 0.5 * (p + motored), rtol=1e-14)


def test_indicated_work_and_mean_torque_follow_the_scale(engine):
    s = 0.9
    base = rigid_analysis(engine, OMEGA, 0.5)
    misfire = rigid_analysis(_scaled(engine, 2, 0.0), OMEGA, 0.5)  # = the motored trace (above)
    weak = rigid_analysis(_scaled(engine, 2, s), OMEGA, 0.5)
    w, w_m = (float(d["indicated_work"].sel(cylinder=2)) for d in (base, misfire))
    assert float(weak["indicated_work"].sel(cylinder=2)) == pytest.approx(
        w_m + s * (w - w_m), rel=1e-12
    )
    for c in (1, 3):  # the other cylinders are untouched
        assert float(weak["indicated_work"].sel(cylinder=c)) == float(
            base["indicated_work"].sel(cylinder=c)
        )
    expected = float(base["mean_torque"]) + (s - 1) * (w - w_m) / engine.cycle_angle
    assert float(weak["mean_torque"]) == pytest.approx(expected, rel=1e-9)
