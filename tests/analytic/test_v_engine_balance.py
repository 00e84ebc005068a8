"""The bundled 90° cross-plane V8 against the textbook results of its balance, and the firing
phase of tilted cylinders.

Balance (Taylor, *The Internal-Combustion Engine in Theory and Practice*, vol. 2, ch. 8, V
engines; Heisler, *Advanced Engine Technology*, ch. 1):

* the two primary reciprocating forces on one throw of a 90° V add up to a force of constant
  magnitude ``m R ω²`` turning with the crank, as a mass ``m`` at the crankpin would (``m``:
  reciprocating mass of one cylinder);
* cross-plane throws 0/90/270/180° at pitch ``a``: no first-order force, a first-order couple
  ``√10 a (m + 2 m_rot) R ω²`` turning with the crank (``|Σ z_k e^{iψ_k}| = √10 a``), which
  counterweights opposite each pin of ``(m + 2 m_rot) R`` cancel;
* second order: each bank is a cross-plane inline four, ``Σ e^{2iψ_k} = 0`` and
  ``Σ z_k e^{2iψ_k} = 0``: no second-order force or couple, counterweights or not;
* fourth order: each bank's four cylinders add in phase along its axis, ``4 m R ω² A₄``; the
  two banks at ±45° add to ``4√2 m R ω² |A₄|`` (``A₄ = -(λ³/4 + 3λ⁵/16 + ...)``; the test
  takes it exactly, by FFT of the closed-form piston position).

The example's rods sit side by side (banks 22 mm apart along the crank): the difference of the
two primary forces turns against the crank and sums to zero over the four throws
(``Σ e^{-iψ_k} = 0``), so the balance above holds exactly.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cranktrain.core.balance import BALANCE_RTOL, balance_scales, balance_summary
from cranktrain.core.pressure import cylinder_volume
from cranktrain.core.rigid import rigid_analysis
from cranktrain.spec import example_names, load_engine

OMEGA = 6000 * np.pi / 30
PITCH = 0.104  # throw pitch of the example [m]


@pytest.fixture(scope="module")
def v8():
    return load_engine("v8")


def test_cross_plane_v8_first_and_second_order_balanced(v8):
    s = balance_summary(v8, OMEGA, max_order=4.0)
    f_scale, m_scale = balance_scales(v8, OMEGA)
    for q in (1.0, 2.0):
        o = s.order(q)
        assert o.force < BALANCE_RTOL * f_scale and o.moment < BALANCE_RTOL * m_scale, q
    p = v8.cylinders[0].pistons[0]
    r, rod = p.crank_radius, p.rod.length
    # A4 exactly: the 4th Fourier coefficient of the exact piston acceleration
    # x'' = -d²/dφ² [r (1 - cos φ) + L (1 - sqrt(1 - λ² sin² φ))] / r, by FFT of the closed form
    phi = 2 * np.pi * np.arange(4096) / 4096
    x = r * (1 - np.cos(phi)) + rod * (1 - np.sqrt(1 - (r / rod * np.sin(phi)) ** 2))
    a4 = 16 * abs(2 * np.fft.rfft(x)[4] / phi.size) / r  # (4)² × the position's harmonic
    expected = 4 * np.sqrt(2) * p.reciprocating_mass * r * OMEGA**2 * a4
    assert s.order(4.0).force == pytest.approx(expected, rel=1e-9)
    lam = r / rod  # ... the textbook series to lambda^5 is 0.37 % short of it here
    assert a4 == pytest.approx(lam**3 / 4 + 3 * lam**5 / 16, rel=5e-3)


def test_cross_plane_v8_primary_couple_without_counterweights(v8):
    bare = dataclasses.replace(v8, counterweights=())
    p = v8.cylinders[0].pistons[0]
    m_rot = p.rotating_mass + p.rod.big_end_mass
    couple = np.sqrt(10) * PITCH * (p.reciprocating_mass + 2 * m_rot) * p.crank_radius * OMEGA**2
    s = balance_summary(bare, OMEGA, max_order=2.0)
    f_scale, m_scale = balance_scales(v8, OMEGA)
    assert s.order(1.0).moment == pytest.approx(couple, rel=1e-9)
    assert s.order(1.0).force < BALANCE_RTOL * f_scale
    assert s.order(2.0).force < BALANCE_RTOL * f_scale
    assert s.order(2.0).moment < BALANCE_RTOL * m_scale


@pytest.mark.parametrize("name", example_names())
def test_every_cylinder_fires_at_its_top_dead_centre(name):
    """The firing angle is a crank angle at which the (first) piston is at its top dead centre,
    ``phi = theta - psi - gamma = 0``, and a one-piston cylinder's volume is smallest: a tilted
    cylinder 1 (V, boxer) fires at ``psi_1 + gamma_1``, not at 0 (it did, 45° off in the V8).
    (An opposed-piston cylinder's smallest volume lies between its pistons' dead centres.)"""
    import math

    engine = load_engine(name)
    for c in engine.cylinders:
        p = c.pistons[0]
        phi = c.firing_angle - p.throw_angle - p.axis_angle
        assert abs(math.remainder(phi, 2 * math.pi)) < 1e-12, (name, c.index)
        if len(c.pistons) > 1:
            continue
        alpha = np.radians(np.linspace(-2.0, 2.0, 401))
        v = cylinder_volume(c, alpha)
        assert abs(np.degrees(alpha[np.argmin(v)])) <= 0.01 + 1e-12, (name, c.index)
        assert v.min() == pytest.approx(c.clearance_volume, rel=1e-6)


def test_tilting_the_cylinders_leaves_their_indicated_work(v8):
    """The V8's cylinders do the work of the same cylinders upright: an inline engine file
    whose throw angles ``psi + gamma - (psi_1 + gamma_1)`` put every TDC where the V8 has it,
    measured from cylinder 1's (so throw 1 is at 0 and cylinder 1 fires at 0), with the same
    firing order, loaded afresh.  Tilting a cylinder moves where its forces point, not its
    pressure cycle (the V8 had fired 45 deg late: IMEP 6.1 against 10.5 bar)."""
    import tomllib

    from cranktrain.spec import example_path, parse_engine

    doc = tomllib.loads(example_path("v8").read_text())
    doc["layout"] = "inline"

    def tdc(c):
        return float(c["throw_angle"].split()[0]) + float(c["axis_angle"].split()[0])

    first = tdc(doc["cylinder"][0])
    for k, c in enumerate(doc["cylinder"]):
        c.update(throw=k + 1, throw_angle=f"{(tdc(c) - first) % 360} deg", axis_angle="0 deg")
    for key in ("crankshaft", "bearings", "counterweight"):
        doc.pop(key)
    upright = parse_engine(doc)
    a = rigid_analysis(v8, OMEGA, resolution=1.0)
    b = rigid_analysis(upright, OMEGA, resolution=1.0)
    assert a["cylinder_imep"].values == pytest.approx(b["cylinder_imep"].values, rel=1e-12)
    assert float(a["mean_torque"]) == pytest.approx(float(b["mean_torque"]), rel=1e-12)
