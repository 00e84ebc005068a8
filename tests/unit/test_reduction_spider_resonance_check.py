"""The resonance check behind the durability sweep: amplification law, flags and the warning
(the model-level behaviour is in tests/validation/test_reduction_spider_resonance.py)."""

from __future__ import annotations

import math
import warnings

import pytest

from cranktrain.durability.resonance import (
    ResonanceCheck,
    ResonanceWarning,
    amplification,
    warn_if_undamped_resonance,
)


def _check(resonant: bool, zeta: float) -> ResonanceCheck:
    r = 0.998
    return ResonanceCheck(
        harmonic=18,
        order=9.0,
        frequency=600.0,
        share=0.96,
        natural_frequency=600.0 / r,
        mode=0,
        frequency_ratio=r,
        damping_ratio=zeta,
        amplification=amplification(r, zeta),
        resonant=resonant,
    )


def test_amplification_is_the_sdof_law():
    # static limit, resonance peak 1/(2 zeta), undamped 1/|1 - r^2|, far above resonance ~1/r^2
    assert amplification(0.0, 0.05) == pytest.approx(1.0)
    assert amplification(1.0, 0.02) == pytest.approx(25.0)
    assert amplification(0.998, 0.0) == pytest.approx(1 / (1 - 0.998**2))
    assert amplification(10.0, 0.0) == pytest.approx(1 / 99)
    assert amplification(1.0, 0.0) == math.inf


def test_warning_only_for_an_undamped_resonance():
    with pytest.warns(ResonanceWarning, match=r"4000 rpm: engine order 9 .*undamped resonance"):
        warn_if_undamped_resonance(_check(True, 0.0), 4000 * math.pi / 30)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warn_if_undamped_resonance(_check(True, 0.01), 4000 * math.pi / 30)  # damped: data only
        warn_if_undamped_resonance(_check(False, 0.0), 4000 * math.pi / 30)  # not resonant


def test_message_names_order_mode_and_amplification():
    text = _check(True, 0.0).message(4000 * math.pi / 30)
    assert "engine order 9 (600.0 Hz)" in text
    assert "96 %" in text
    assert "natural frequency 601.2 Hz of mode 1" in text
    assert "amplification 250" in text
