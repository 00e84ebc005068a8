"""Fatigue building blocks against the peer libraries pyLife 2.x and rainflow 3.x.

References
----------
* pyLife (Bosch Research), ``pylife.materiallaws.WoehlerCurve`` (Basquin with knee, scatter,
  ``transform_to_failure_probability``), ``pylife.strength.fatigue.Fatigue.damage``,
  ``pylife.strength.meanstress.HaighDiagram.fkm_goodman``, ``pylife.stress.equistress``,
  ``pylife.stress.rainflow.FourPointDetector``.
* rainflow (I. Janiszewski), ``rainflow.count_cycles`` / ``extract_cycles`` (ASTM E1049-85).
* ASTM E1049-85 (2017) §5.4.4, Fig. 6 example: the sequence -2, 1, -3, 5, -1, 3, -4, 4, -2
  gives ranges 3 (½), 4 (1½), 6 (½), 8 (1), 9 (½) — the worked example in rainflow's tests.

Tolerances: all compared quantities are the same closed-form expressions evaluated in double
precision (cycles to failure over ~10 decades), so 1e-10 relative is the expected agreement;
cycle counts must agree exactly.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("pylife")
rainflow = pytest.importorskip("rainflow")

import pylife.strength.fatigue  # noqa: E402,F401  (registers the .fatigue accessor)
import pylife.stress.rainflow as RF  # noqa: E402
from pylife.materiallaws import WoehlerCurve  # noqa: E402,F401
from pylife.strength.meanstress import HaighDiagram  # noqa: E402
from pylife.stress import equistress  # noqa: E402

from cranktrain.durability.critical_plane import abs_max_principal, signed_von_mises  # noqa: E402
from cranktrain.durability.mean_stress import FKMHaigh  # noqa: E402
from cranktrain.durability.rainflow import periodic_rainflow  # noqa: E402
from cranktrain.durability.sn_curve import SNCurve  # noqa: E402
from cranktrain.durability.sn_fit import staircase_likelihood  # noqa: E402

CURVES = [
    {"SD": 300e6, "ND": 2e6, "k_1": 5.0},
    {"SD": 470e6, "ND": 1.5e6, "k_1": 7.0, "k_2": 13.0, "TN": 3.0},
    {"SD": 250e6, "ND": 1e6, "k_1": 4.0, "k_2": 7.0, "TS": 1.25},
]


def _pylife(params):
    return pd.Series(params).woehler


@pytest.mark.parametrize("params", CURVES)
def test_cycles_and_strength_match_pylife(params):
    ours = SNCurve(**params)
    S = np.geomspace(100e6, 1500e6, 41)
    assert np.allclose(ours.cycles(S), _pylife(params).cycles(S), rtol=1e-10, atol=0)
    N = np.geomspace(1e3, 1e9, 37)
    assert np.allclose(ours.amplitude(N), _pylife(params).load(N), rtol=1e-10)


@pytest.mark.parametrize("params", CURVES)
@pytest.mark.parametrize("survival", [0.01, 0.1, 0.9, 0.999])
def test_survival_transformation_matches_pylife(params, survival):
    if "TN" not in params and "TS" not in params:
        params = {**params, "TN": 2.5}
    ours = SNCurve(**params).at_survival(survival)
    theirs = _pylife(params).transform_to_failure_probability(1.0 - survival)
    assert pytest.approx(float(theirs.SD), rel=1e-12) == ours.SD
    assert pytest.approx(float(theirs.ND), rel=1e-12) == ours.ND
    S = np.geomspace(150e6, 1200e6, 17)
    assert np.allclose(ours.cycles(S), theirs.cycles(S), rtol=1e-10)


@pytest.mark.parametrize("params", CURVES)
def test_damage_of_collective_matches_pylife(params):
    rng = np.random.default_rng(7)
    amp = rng.uniform(100e6, 900e6, 200)
    n = rng.integers(1, 10_000, 200).astype(float)
    collective = pd.DataFrame({"range": 2 * amp, "mean": 0.0, "cycles": n})
    theirs = pd.Series(params).fatigue.damage(collective.load_collective).to_numpy()
    ours = n * SNCurve(**params).damage_per_cycle(amp)
    assert np.allclose(ours, theirs, rtol=1e-10, atol=0)


def test_fkm_haigh_matches_pylife_docstring_example():
    # pylife.strength.meanstress.HaighDiagram.fkm_goodman docstring: M = 0.5, ranges
    # 600/300/500 with means 100/50/80 transform to ranges 700/350/580 at R = -1.
    corr = FKMHaigh(M=0.5)
    amp = np.array([300.0, 150.0, 250.0])
    mean = np.array([100.0, 50.0, 80.0])
    assert np.allclose(2 * corr.equivalent_amplitude(amp, mean), [700.0, 350.0, 580.0], rtol=1e-14)


@pytest.mark.parametrize("M", [0.1, 0.28, 0.5])
def test_fkm_haigh_matches_pylife_on_random_cycles(M):
    rng = np.random.default_rng(3)
    amp = rng.uniform(1.0, 300.0, 400)
    mean = rng.uniform(-600.0, 600.0, 400)
    collective = pd.DataFrame({"range": 2 * amp, "mean": mean, "cycles": 1.0})
    theirs = HaighDiagram.fkm_goodman(pd.Series({"M": M})).transform(collective, -1.0)
    theirs_amp = theirs.load_collective.amplitude.to_numpy()
    # pyLife has no FKM range IV (R ≥ 0.5); without it the two agree everywhere
    ours_no_iv = FKMHaigh(M=M, upper_plateau=False).equivalent_amplitude(amp, mean)
    assert np.allclose(ours_no_iv, theirs_amp, rtol=1e-10)
    R = (mean - amp) / (mean + amp)
    below = (R < 0.5) | (mean < -amp)
    ours = FKMHaigh(M=M).equivalent_amplitude(amp, mean)
    assert np.allclose(ours[below], theirs_amp[below], rtol=1e-10)


def _closed(x):
    i = int(np.argmax(x))
    return np.concatenate([x[i:], x[:i], [x[i]]])


def _rainflow_full_cycles(x):
    """rainflow on the closed sequence; its two residual half cycles form the max-min cycle."""
    full, halves = [], []
    for rng_, mean, count, _, _ in rainflow.extract_cycles(_closed(x)):
        (full if count == 1.0 else halves).append((rng_ / 2, mean))
    assert len(halves) % 2 == 0
    return sorted(full + sorted(halves)[::2])


def _pylife_full_cycles(x):
    det = RF.FourPointDetector(recorder=RF.LoopValueRecorder())
    det.process(_closed(x))
    f, t = np.asarray(det.recorder.values_from), np.asarray(det.recorder.values_to)
    res = np.asarray(det.residuals)
    cycles = list(zip(np.abs(f - t) / 2, (f + t) / 2, strict=True))
    assert res.size == 3 and res[0] == res[2]  # residue [max, min, max]
    cycles.append((abs(res[0] - res[1]) / 2, (res[0] + res[1]) / 2))
    return sorted(cycles)


def _ours(x):
    c = periodic_rainflow(x)
    keep = c.count > 0
    return sorted(zip(c.amplitude[keep], c.mean[keep], strict=True))


def test_astm_e1049_example_open_sequence_reference():
    # The published ASTM E1049 rainflow result, through the peer (documents the convention).
    assert rainflow.count_cycles([-2, 1, -3, 5, -1, 3, -4, 4, -2]) == [
        (3, 0.5),
        (4, 1.5),
        (6, 0.5),
        (8, 1.0),
        (9, 0.5),
    ]


def test_astm_e1049_example_periodic():
    # As a repeating block the ASTM sequence closes into full cycles.  By hand: rotated to its
    # maximum it reads 5 -1 3 -4 4 -2 1 -3 5, which closes (-1, 3), (-2, 1), (4, -3) and finally
    # the max-min cycle (5, -4): ranges 4, 3, 7, 9.  The open count instead keeps 9 as a half cycle.
    x = np.array([-2, 1, -3, 5, -1, 3, -4, 4, -2], dtype=float)
    ours = _ours(x)
    assert ours == _rainflow_full_cycles(x) == _pylife_full_cycles(x)
    ranges = sorted(2 * a for a, _ in ours)
    assert ranges == [3.0, 4.0, 7.0, 9.0]


@pytest.mark.parametrize("seed", range(4))
def test_random_signals_match_rainflow_and_pylife(seed):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.normal(size=500))
    ours = np.array(_ours(x))
    assert np.allclose(ours, np.array(_rainflow_full_cycles(x)), rtol=1e-12, atol=1e-12)
    assert np.allclose(ours, np.array(_pylife_full_cycles(x)), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_signals_with_plateaus_match_rainflow_and_pylife(seed):
    # Rounded random walks hold flat stretches, repeated extremes and ties of the global
    # maximum: the turning-point rules of the compiled count (plateaus take the previous slope,
    # the first global maximum starts the block) against both peers' own reversal detection.
    rng = np.random.default_rng(100 + seed)
    x = np.cumsum(rng.normal(size=400)).round(0)
    assert np.any(np.diff(x) == 0)
    ours = np.array(_ours(x))
    assert np.allclose(ours, np.array(_rainflow_full_cycles(x)), rtol=1e-12, atol=1e-12)
    assert np.allclose(ours, np.array(_pylife_full_cycles(x)), rtol=1e-12, atol=1e-12)


def test_vectorised_count_equals_one_by_one():
    rng = np.random.default_rng(11)
    x = rng.normal(size=(50, 120)).round(1)  # rounding makes plateaus and ties
    c = periodic_rainflow(x)
    for i in range(x.shape[0]):
        keep = c.count[i] > 0
        one = periodic_rainflow(x[i])
        assert sorted(zip(c.amplitude[i][keep], c.mean[i][keep], strict=True)) == _ours(x[i])
        assert one.n_cycles == c.n_cycles[i]


def test_equivalent_stresses_match_pylife():
    rng = np.random.default_rng(5)
    s = rng.normal(size=(2000, 6)) * 100e6
    s[:20, 3:] = 0.0  # principal axes
    s[20:40] = 0.0  # zero tensor
    s[40:60, :3] = -50e6  # hydrostatic
    s[40:60, 3:] = 0.0
    # hydrostatic offsets from -1.5 to 1.5 x the deviatoric size: every regime of the sign
    # test (q >= p/2, q < -p/2 and the cubic in between)
    s[60:1000, :3] += rng.uniform(-150e6, 150e6, size=(940, 1))
    args = [s[:, i] for i in range(6)]
    assert np.allclose(
        signed_von_mises(s), equistress.signed_mises_abs_max_principal(*args), rtol=1e-10, atol=1e-3
    )
    assert np.allclose(
        signed_von_mises(s, "trace"), equistress.signed_mises_trace(*args), rtol=1e-10, atol=1e-3
    )
    assert np.allclose(
        abs_max_principal(s), equistress.abs_max_principal(*args), rtol=1e-10, atol=1e-3
    )


def test_staircase_likelihood_matches_pylife():
    from pylife.materialdata.woehler.likelihood import LikelihoodAllFractures
    from scipy import optimize

    amp = (
        np.array(
            [
                480,
                495,
                480,
                465,
                480,
                495,
                480,
                465,
                450,
                465,
                450,
                435,
                450,
                465,
                450,
                465,
                450,
                465,
            ]
        )
        * 1e6
    )
    failed = np.array([0, 1, 1, 0, 0, 1, 1, 1, 0, 1, 1, 0, 0, 1, 0, 1, 0, 0], dtype=bool)
    ours = staircase_likelihood(amp, failed)
    fd = pd.DataFrame(
        {"load": amp, "cycles": np.where(failed, 1e6, 1e7), "fracture": failed}
    ).fatigue_data
    lh = LikelihoodAllFractures(fd)
    SD, TS = optimize.fmin(
        lambda p: -lh.likelihood_infinite(p[0], p[1]),
        [460e6, 1.1],
        disp=False,
        xtol=1e-10,
        ftol=1e-12,
        maxiter=10000,
    )
    # pyLife's Nelder-Mead on (SD, TS) in raw units stops at ~1e-6 relative
    assert pytest.approx(SD, rel=1e-5) == ours.SD
    assert pytest.approx(TS, rel=1e-4) == ours.TS


def test_pylife_woehler_worked_examples():
    # Worked examples of pyLife's own tests (tests/materiallaws/test_woehlercurve.py), in
    # survival probability P_s = 1 - failure probability.
    wc = SNCurve(SD=300 * np.sqrt(2.0), ND=3e6, k_1=2.0, TN=9.0, TS=2.0)
    low = wc.at_survival(0.1)  # failure probability 0.9
    assert np.allclose([low.SD, low.ND], [600.0, 4.5e6], rtol=1e-12)
    high = wc.at_survival(0.9)  # failure probability 0.1
    assert np.allclose([high.SD, high.ND], [300.0, 2e6], rtol=1e-12)
    assert np.isclose(low.at_survival(0.5).SD, wc.SD, rtol=1e-12)
    wc7 = SNCurve(SD=300.0, ND=1e6, k_1=7.0, TN=1.75)
    assert np.allclose(
        wc7.cycles([200.0, 300.0, 400.0, 500.0]), [np.inf, 1e6, 133484, 27994], rtol=1e-4
    )
    assert np.allclose(wc7.amplitude([1e6, 133484, 27994]), [300.0, 400.0, 500.0], rtol=1e-4)
    ratio = (
        wc7.at_survival(0.1).cycles([300.0, 400.0, 500.0])[1:]
        / wc7.at_survival(0.9).cycles([300.0, 400.0, 500.0])[1:]
    )
    assert np.allclose(ratio, 1.75)
    load_ratio = wc7.at_survival(0.1).amplitude([1e2, 1e7]) / wc7.at_survival(0.9).amplitude(
        [1e2, 1e7]
    )
    assert np.allclose(load_ratio, 1.75 ** (1 / 7), rtol=1e-4)
