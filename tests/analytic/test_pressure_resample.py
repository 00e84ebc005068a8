"""Periodic resampling, per-speed interpolation and cylinder phasing of pressure traces (issue 2)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from cranktrain.core.pressure import cylinder_pressure, gas_pressure_traces, speed_weights
from cranktrain.core.pressure_trace import PressureTrace, resample_periodic
from cranktrain.spec import load_engine
from cranktrain.spec.engine import GaussianModel, OperatingPoint

C = 4 * math.pi


def _sinusoid(x):
    return 3e5 + 2e5 * np.sin(x / 2 + 0.3) + 0.5e5 * np.cos(3 * x / 2)


def _grid(n, shift=0.0):
    return -C / 2 + shift + C * np.arange(n) / n


@pytest.mark.parametrize("method, order", [("cubic", 4.0), ("linear", 2.0)])
def test_resample_sinusoid_converges_at_the_method_order(method, order):
    target = np.linspace(-10, 10, 997)  # beyond one cycle on purpose: periodic
    errs = []
    ns = (45, 90, 180, 360)
    for n in ns:
        x = _grid(n)
        errs.append(
            np.max(
                np.abs(resample_periodic(x, _sinusoid(x), target, C, method) - _sinusoid(target))
            )
        )
    rate = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert rate == pytest.approx(order, abs=0.15)
    assert errs[-1] / 5e5 < (1e-7 if method == "cubic" else 1e-3)


def test_resample_is_exact_at_nodes_and_for_shifted_windows():
    x = _grid(72, shift=0.01)
    y = _sinusoid(x)
    for method in ("cubic", "linear"):
        np.testing.assert_allclose(resample_periodic(x, y, x + C, C, method), y, rtol=1e-13)
    trace = PressureTrace(alpha=x, pressure=y)
    assert not trace.alpha.flags.writeable
    np.testing.assert_allclose(trace(x - 2 * C), y, rtol=1e-13)


def _two_point_engine():
    base = load_engine("three-cylinder")
    rpm = math.pi / 30
    lo = GaussianModel(
        "pressure", a=(40e5,), b=(math.radians(15),), c=(math.radians(30),), offset=1e5
    )
    hi = GaussianModel(
        "pressure", a=(60e5,), b=(math.radians(20),), c=(math.radians(30),), offset=1e5
    )
    return replace(base, pressure=(OperatingPoint(1000 * rpm, lo), OperatingPoint(3000 * rpm, hi)))


def test_speed_interpolation_linear_between_points_and_constant_outside():
    engine = _two_point_engine()
    rpm = math.pi / 30
    alpha = np.radians(np.linspace(-360, 360, 145))
    p_lo = cylinder_pressure(engine, 1, 1000 * rpm, alpha)
    p_hi = cylinder_pressure(engine, 1, 3000 * rpm, alpha)
    np.testing.assert_allclose(
        cylinder_pressure(engine, 1, 1500 * rpm, alpha), 0.75 * p_lo + 0.25 * p_hi, rtol=1e-12
    )
    np.testing.assert_allclose(cylinder_pressure(engine, 1, 500 * rpm, alpha), p_lo, rtol=1e-14)
    np.testing.assert_allclose(cylinder_pressure(engine, 1, 5000 * rpm, alpha), p_hi, rtol=1e-14)
    many = cylinder_pressure(engine, 1, np.array([500, 1500, 5000]) * rpm, alpha)
    assert many.shape == (3, alpha.size)
    np.testing.assert_allclose(many[1], 0.75 * p_lo + 0.25 * p_hi, rtol=1e-12)
    w = speed_weights([1.0, 2.0, 4.0], [0.0, 1.5, 3.0, 9.0])
    np.testing.assert_allclose(w, [[1, 0, 0], [0.5, 0.5, 0], [0, 0.5, 0.5], [0, 0, 1]])


def test_gas_pressure_traces_are_phased_by_firing_angle():
    engine = load_engine("three-cylinder")
    w = engine.operating.rated_speed
    theta = np.radians(np.arange(0, 720, 1.0))
    traces = gas_pressure_traces(engine, w, theta)
    assert traces.shape == (3, theta.size)
    for k, cyl in enumerate(engine.cylinders):
        np.testing.assert_allclose(
            traces[k], cylinder_pressure(engine, cyl.index, w, theta - cyl.firing_angle)
        )
        # each cylinder's peak follows its firing TDC (240 deg apart, firing order 1-2-3)
        lag = math.degrees(theta[np.argmax(traces[k])] - theta[np.argmax(traces[0])]) % 720
        assert lag == pytest.approx(math.degrees(cyl.firing_angle), abs=1e-9)
    sweep = gas_pressure_traces(engine, np.array([w, w / 2]), theta)
    assert sweep.shape == (2, 3, theta.size)
    np.testing.assert_allclose(sweep[0], traces)


def test_unknown_cylinder_is_rejected():
    engine = load_engine("three-cylinder")
    with pytest.raises(ValueError, match=r"numbered 1\.\.3"):
        cylinder_pressure(engine, 0, 100.0, [0.0])
