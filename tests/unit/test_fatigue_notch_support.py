"""Per-node strength factors in the fatigue assessment and the durability sweep's FKM notch
support from the FE stress gradient.

* ``assess_nodes(..., strength_factor=f)`` must give at each node exactly what a criterion
  with that node's S-N curve scaled by ``f`` gives (``SNCurve.scaled``), for every method,
  correction and rule: the same closed forms, 1e-12 relative.
* The sweep (``speed_durability``) with ``[durability.factors] notch_support = true`` on the
  coarse synthetic crankshaft of tests/dynamics_support.py: the notch support of each fillet
  node is FKM's ``n(G)`` of its stress gradient, and with FKM Haigh (homogeneous of degree
  one) each node's safety factor is ``n`` times the one without support.
* The sweep keeps each fillet node's cycle maximum of von Mises (``fillet_max_von_mises``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cranktrain.durability import fkm_factors
from cranktrain.durability.mean_stress import FKMHaigh, Goodman
from cranktrain.durability.safety import FatigueCriterion, assess_nodes
from cranktrain.durability.sn_curve import SNCurve
from cranktrain.spec import example_path

CURVE = SNCurve(SD=300e6, ND=1e6, k_1=6.0, k_2=12.0, TS=1.2)


def _histories(n=5, theta=36, seed=3):
    rng = np.random.default_rng(seed)
    t = 2 * np.pi * np.arange(theta) / theta
    base = rng.normal(size=(n, 1, 6)) * 120e6 * np.sin(t)[None, :, None]
    wiggle = rng.normal(size=(n, 1, 6)) * 30e6 * np.sin(3 * t + 0.4)[None, :, None]
    return base + wiggle + rng.normal(size=(n, 1, 6)) * 40e6


CASES = [
    ("signed-von-mises", "endurance", FKMHaigh(M=0.25)),
    ("signed-von-mises", "endurance", Goodman(800e6)),
    ("signed-von-mises", "miner", FKMHaigh(M=0.25)),
    ("signed-von-mises", "miner", Goodman(800e6)),
    ("critical-plane", "endurance", Goodman(800e6)),
    ("critical-plane", "miner", FKMHaigh(M=0.25)),
    ("abs-max-principal", "miner", Goodman(800e6)),
]


@pytest.mark.parametrize(("method", "rule", "correction"), CASES)
def test_strength_factor_equals_a_scaled_curve_per_node(method, rule, correction):
    stress = _histories()
    f = np.linspace(0.9, 1.3, stress.shape[0])
    rtol = 1e-12 if rule == "endurance" else 1e-9  # the Miner bisection stops at 1e-10 in log s
    crit = FatigueCriterion(CURVE, correction, survival=0.9, design_cycles=1e7, rule=rule)
    both = assess_nodes(stress, crit, method=method, strength_factor=f)
    for i, fi in enumerate(f):
        alone = assess_nodes(
            stress[i : i + 1], dataclasses.replace(crit, sn_curve=CURVE.scaled(fi)), method=method
        )
        for name in ("safety_factor", "damage", "stress_amplitude", "mean_stress"):
            assert float(both[name][i]) == pytest.approx(float(alone[name][0]), rel=rtol), name


def test_strength_factor_of_the_wrong_size_is_refused():
    from cranktrain.errors import FatigueDataError

    crit = FatigueCriterion(CURVE)
    with pytest.raises(FatigueDataError, match="strength_factor"):
        assess_nodes(_histories(), crit, method="signed-von-mises", strength_factor=np.ones(3))


@pytest.fixture(scope="module")
def notch_case(small_rbody, tmp_path_factory):
    """The coarse synthetic crankshaft's reduced body (tests/conftest.py) and the three-cylinder
    engine without and with notch support."""
    folder = tmp_path_factory.mktemp("notch")
    text = example_path("three-cylinder").read_text()
    plain, notch = folder / "plain.toml", folder / "notch.toml"
    plain.write_text(text)
    notch.write_text(text + "\n[durability.factors]\nnotch_support = true\n")
    return small_rbody, str(plain), str(notch)


def _sweep_speed(rbody: str, engine: str):
    from cranktrain.study.durability_sweep import speed_durability

    return speed_durability(
        2600 * math.pi / 30, engine_path=engine, rbody_path=rbody, harmonics=6, n_angles=36
    )


@pytest.fixture(scope="module")
def plain_speed(notch_case):
    """One speed of the sweep without notch support (2600 rpm, 6 harmonics, 36 angles)."""
    rbody, plain, _ = notch_case
    return _sweep_speed(rbody, plain)


def test_sweep_notch_support_is_fkm_n_of_the_fe_gradient(notch_case, plain_speed):
    from cranktrain.spec import load_engine

    rbody, _, notch = notch_case
    a, b = plain_speed, _sweep_speed(rbody, notch)
    assert "fillet_notch_support" not in a
    G, n = b["fillet_stress_gradient"].values, b["fillet_notch_support"].values
    rm = load_engine(notch).materials["crankshaft"].tensile_strength
    np.testing.assert_allclose(n, fkm_factors.notch_support(G, rm), rtol=1e-6)  # float32 kept
    assert np.all(n >= 1.0) and np.nanmax(G) > 0 and np.any(n > 1.0)
    # FKM Haigh: each node's safety factor scales with its notch support
    np.testing.assert_allclose(
        b["fillet_safety_factor"].values, a["fillet_safety_factor"].values * n, rtol=1e-6
    )
    # the critical node: the smallest safety factor away from degenerate elements
    spurious = b["fillet_spurious"].values.astype(bool)
    k = int(np.argmin(np.where(spurious, np.inf, b["fillet_safety_factor"].values)))
    assert float(b["hot_spot_notch_support"]) == pytest.approx(float(n[k]), rel=1e-6)
    assert int(b["critical_node"]) == int(b["fillet_node"][k])


def test_sweep_keeps_the_cycle_maximum_of_von_mises(notch_case, plain_speed):
    """``fillet_max_von_mises``: the signed von Mises history has ``|s| = von Mises``, and its
    largest rainflow cycle (the governing one: measured at all 36 fillet nodes) runs from its
    minimum to its maximum, so ``amplitude + |mean|`` of that cycle is the cycle maximum of
    von Mises (float32 rounding: measured within 1.2e-7); at the critical node it is the
    maximum of the hot spot's von Mises history."""
    from cranktrain.durability.engine_fatigue import fatigue_settings
    from cranktrain.spec import load_engine

    assert fatigue_settings(load_engine(notch_case[1])).method == "signed-von-mises"
    ds = plain_speed
    peak = ds["fillet_max_von_mises"]
    assert peak.attrs["units"] == "Pa" and peak.dims == ("fillet_node",)
    a, m = ds["fillet_stress_amplitude"].values, ds["fillet_mean_stress"].values
    np.testing.assert_allclose(a + np.abs(m), peak.values, rtol=3e-7)
    k = int(np.nonzero(ds["fillet_node"].values == int(ds["critical_node"]))[0][0])
    assert float(peak[k]) == pytest.approx(float(ds["hot_spot_von_mises"].max()), rel=1e-7)
