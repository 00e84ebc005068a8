"""The safety factor carried over the fillet-refinement levels
(cranktrain.durability.fillet_error.safety_factor_levels).

Closed form: with the stress amplitude and mean scaled together the FKM safety factor is
inversely proportional to the stress, so S_i = S K_a / K_i at level i and S K_a / K_inf in the
Richardson limit; the governing factor is the fillet kind's one of largest relative error.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from cranktrain.durability.fillet_error import safety_factor_levels


def _study(assessed: float) -> xr.Dataset:
    names = ["alpha_B", "alpha_T", "beta_B", "beta_T"]
    # (level, throw, factor); throw 2's alpha_T has the largest relative error of the pins
    scf = np.array(
        [
            [[2.2, 1.6, 2.0, 1.8], [2.2, 1.5, 2.0, 1.8]],
            [[2.3, 1.7, 2.1, 1.9], [2.3, 1.7, 2.1, 1.9]],
            [[2.35, 1.75, 2.12, 1.92], [2.35, 1.8, 2.12, 1.92]],
        ]
    )
    rel = np.array([[0.02, 0.05, 0.01, 0.01], [0.02, 0.20, 0.01, 0.01]])
    return xr.Dataset(
        {
            "scf": (("level", "throw", "factor"), scf),
            "relative_error": (("throw", "factor"), rel),
            "order": (("throw", "factor"), np.full((2, 4), 1.3)),
            "extrapolated": (("throw", "factor"), np.full((2, 4), 1.9)),
            "state": (("throw", "factor"), np.full((2, 4), "monotone")),
        },
        coords={
            "throw": [1, 2],
            "factor": names,
            "fillet_size_factor": ("level", [2.0, 1.414, 1.0]),
        },
        attrs={"assessed_fillet_size_factor": assessed},
    )


def test_safety_factor_is_carried_inversely_to_the_governing_factor():
    out = safety_factor_levels(_study(2.0), "pin", 1.5)
    assert out["safety_factor_governing"] == "throw 2 alpha_T"
    np.testing.assert_allclose(
        out["safety_factor_by_level"], [1.5, 1.5 * 1.5 / 1.7, 1.5 * 1.5 / 1.8]
    )
    assert out["safety_factor_extrapolated"] == pytest.approx(1.5 * 1.5 / 1.9)
    assert out["safety_factor_order"] == 1.3
    assert out["safety_factor_convergence"] == "monotone"
    # assessed at the finest level: that one equals the run's safety factor
    out = safety_factor_levels(_study(1.0), "pin", 1.5)
    assert out["safety_factor_by_level"][-1] == pytest.approx(1.5)
    assert out["safety_factor_by_level"][0] == pytest.approx(1.5 * 1.8 / 1.5)


def test_report_row_says_when_the_levels_oscillate():
    from cranktrain.report.summary import fillet_refinement_row

    attrs = {
        "min_safety_factor_by_level": [2.425, 2.153, 2.211],
        "fillet_size_factors": [2.0, 1.414, 1.0],
        "min_safety_factor_order": float("nan"),
        "min_safety_factor_extrapolated": 2.272,
        "min_safety_factor_governing": "throw 1 alpha_B",
        "min_safety_factor_convergence": "oscillating",
    }
    _, text, _ = fillet_refinement_row(xr.Dataset(attrs=attrs))
    assert text == (
        "fillets 2/1.41/1 r: 2.425, 2.153, 2.211; the levels oscillate (no observed order; "
        "limit at order 2: 2.272); governed by throw 1 alpha_B (oscillating)"
    )
    assert fillet_refinement_row(xr.Dataset()) is None
