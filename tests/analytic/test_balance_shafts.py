"""Balance shafts against closed forms (issue "Journal bearings, balance shafts, V engines and
transient operation", item 2).

Notation: m the reciprocating mass (piston group + rod small-end share; a rigid rod's free force is
exactly its two-mass equivalent's, ``cranktrain.core.balance``), m_rot the rotating mass (throw
unbalance + rod big-end share), R the crank radius, L the rod length, λ = R/L, a the cylinder
pitch.  In the complex notation z = x + i y of the block plane a crank-fixed direction at crank
angle θ is i e^{iθ}; a planar harmonic of order q is A₊ e^{iqθ} + A₋ e^{-iqθ} (turning with and
against the crank), and its ellipse's semi-major axis is |A₊| + |A₋|.

* Inline four, throws 0/180/180/0: every cylinder's second harmonic has the same phase, so the
  second-order free force is a line along the bores, 4 m ω² · 4 y₂ cos 2θ, with y₂ the cos 2θ
  Fourier coefficient of the pin height y(θ) = R cos θ + √(L² − R² sin² θ) (computed here by
  quadrature of that closed form; 4 y₂ = R A₂, A₂ = λ + λ³/4 + ..., the textbook
  4 m R ω² λ cos 2θ to leading order).  A line is half turning each way: a Lanchester pair of
  shafts at +2 and −2 × crank speed in the middle of the engine, masses at phase 180 deg (down
  at θ = 0, when the line force 16 m y₂ ω² points up), each with the force U (2ω)² of half the
  line's amplitude, i.e. U = 2 m y₂, cancels it exactly.
* Inline three, throws 0/240/120 at z = 0, a, 2a: about the middle cylinder the reciprocating
  first-order moment is M_x = −Σ (z_k − a) m R ω² cos(θ − ψ_k) = −√3 a m R ω² sin(θ − 60°), a line
  of amplitude √3 a m R ω²; the rotating masses give a circle turning with the crank,
  |Σ (z_k − a) e^{-iψ_k}| m_rot R ω² = √3 a m_rot R ω².  So the first-order moment (semi-major
  √3 a (m + m_rot) R ω², Heisler, Advanced Engine Technology, ch. 1) is √3 a (m/2 + m_rot) R ω²
  turning with the crank plus √3 a (m/2) R ω² turning against it.  A counter-rotating shaft with
  a couple of two masses U at z = 0 and 2a (lever arm 2a) cancels the latter when
  U ω² · 2a = √3 a (m/2) R ω², i.e. U = √3 m R / 4, and leaves √3 a (m/2 + m_rot) R ω².
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from cranktrain.core.balance import balance_shaft_bearing_loads, balance_summary
from cranktrain.core.balance_shaft_sizing import rotating_components, size_balance_shaft
from cranktrain.spec import example_path, load_engine
from cranktrain.spec.engine import BalanceShaft, EccentricMass
from rigid_support import make_engine

OMEGA = 3800 * np.pi / 30
R, L, A = 0.038, 0.128, 0.082  # the three-cylinder example's crank radius, rod, pitch
M_REC = 0.280 + 0.080 + 0.025 + 0.420 * 0.036 / 0.128  # its piston group + rod small-end share


def y2_exact(r: float = R, rod: float = L) -> float:
    """cos 2θ Fourier coefficient of the pin height R cos θ + √(L² − R² sin² θ) (trapezoid rule
    on a periodic analytic function: exact to round-off)."""
    th = np.arange(4096) * 2 * np.pi / 4096
    y = r * np.cos(th) + np.sqrt(rod**2 - (r * np.sin(th)) ** 2)
    return float(2 * np.mean(y * np.cos(2 * th)))


def _blocks(text: str) -> list[tuple[str, str]]:
    """The example file cut at its table headers: (header or '', text)."""
    out, header, lines = [], "", []
    for line in text.splitlines():
        if re.match(r"^\[", line):
            out.append((header, "\n".join(lines)))
            header, lines = line.split("#")[0].strip(), []
        lines.append(line)
    out.append((header, "\n".join(lines)))
    return out


def inline_four_file(tmp_path, shafts: str = "") -> str:
    """An inline-four engine file made from the bundled three-cylinder: its top level, defaults,
    operating range, pressure and materials; four cylinders at 0/180/180/0 deg firing 1-3-4-2,
    no counterweights, no crankshaft or torsion sections; plus the given balance shafts."""
    keep = ("", "[defaults]", "[operating]", "[pressure]", "[[pressure.point]]", "[criteria]")
    text = example_path("three-cylinder").read_text()
    parts = [b for h, b in _blocks(text) if h in keep or h.startswith("[materials.")]
    parts[0] = parts[0].replace('name = "three-cylinder"', 'name = "inline-four"')
    parts[0] = parts[0].replace("firing_order = [1, 2, 3]", "firing_order = [1, 3, 4, 2]")
    assert "inline-four" in parts[0] and "[1, 3, 4, 2]" in parts[0]
    cyls = "\n".join(f'[[cylinder]]\nthrow_angle = "{psi} deg"\n' for psi in (0, 180, 180, 0))
    path = tmp_path / "inline-four.toml"
    path.write_text("\n".join(parts) + "\n" + cyls + "\n" + shafts)
    return str(path)


def lanchester(unbalance: float, middle: float = 1.5 * A) -> str:
    return "".join(
        f"""
[[balance_shaft]]
name = "lanchester {sign}"
speed_ratio = {sign}2
[[balance_shaft.mass]]
unbalance = {unbalance!r}
phase = "180 deg"
position = "{middle * 1e3:g} mm"
"""
        for sign in ("+", "-")
    )


def test_lanchester_pair_cancels_the_inline_four_second_order_force(tmp_path):
    y2 = y2_exact()
    bare = load_engine(inline_four_file(tmp_path))
    f2 = 16 * M_REC * OMEGA**2 * y2  # = 4 m R ω² A₂ (≈ 4 m R ω² λ)
    assert f2 == pytest.approx(4 * M_REC * R * OMEGA**2 * (R / L), rel=(R / L) ** 2 / 4 * 1.2)
    engine = load_engine(inline_four_file(tmp_path, lanchester(2 * M_REC * y2)))
    s = balance_summary(engine, OMEGA)
    o2 = s.order(2.0)
    assert o2.force == pytest.approx(f2, rel=1e-12)  # the crank train's own
    assert o2.residual_force < 1e-12 * f2 and o2.residual_force_balanced  # measured ~1e-15
    assert not o2.force_balanced
    # the shafts sit in the middle of a mirror-symmetric engine: no moment from them either
    assert all(o.residual_moment_balanced for o in s.orders)
    # the other orders do not move (the shafts have order 2 only)
    for o in s.orders:
        if o.order != 2.0:
            assert o.residual_force == pytest.approx(o.force, rel=1e-9, abs=1e-9 * f2)
    # each shaft: one mass, no bearings given: its centrifugal force U (2ω)² = f2 / 2
    loads = s.shaft_loads
    assert [ld.where for ld in loads] == ["mass", "mass"]
    assert [ld.force for ld in loads] == pytest.approx([f2 / 2, f2 / 2], rel=1e-12)
    # the sizing helper finds the same shafts on the bare engine
    for ratio in (2, -2):
        sz = size_balance_shaft(bare, 2, ratio, "force", omega=OMEGA)
        assert sz.positions == pytest.approx((1.5 * A,))
        assert sz.unbalances[0] == pytest.approx(2 * M_REC * y2, rel=1e-10)
        assert math.degrees(sz.phases[0]) == pytest.approx(180.0, abs=1e-8)
        assert sz.force_component == pytest.approx(f2 / 2, rel=1e-10)
    # sized on the textbook λ alone, the pair leaves the O(λ³) rest: 4 m ω² (4 y₂ − R λ)
    approx = load_engine(inline_four_file(tmp_path, lanchester(M_REC * R * (R / L) / 2)))
    rest = balance_summary(approx, OMEGA).order(2.0).residual_force
    assert rest == pytest.approx(4 * M_REC * OMEGA**2 * (4 * y2 - R**2 / L), rel=1e-9)


def _inline_three():
    engine = make_engine([0, 240, 120], firing_order=[1, 2, 3], pitch=A, rotating_mass=0.3)
    p = engine.cylinders[0].piston
    return engine, p.reciprocating_mass, p.rotating_mass + p.rod.big_end_mass


def test_inline_three_moment_balancer_removes_the_counter_rotating_half():
    engine, m, m_rot = _inline_three()
    rw2 = R * OMEGA**2
    full = math.sqrt(3) * A * (m + m_rot) * rw2
    co = math.sqrt(3) * A * (m / 2 + m_rot) * rw2
    counter = math.sqrt(3) * A * (m / 2) * rw2
    assert balance_summary(engine, OMEGA).primary_moment == pytest.approx(full, rel=1e-10)
    _, _, mp, mm = rotating_components(engine, 1)
    assert abs(mp) * OMEGA**2 == pytest.approx(co, rel=1e-10)
    assert abs(mm) * OMEGA**2 == pytest.approx(counter, rel=1e-10)

    sz = size_balance_shaft(engine, 1, -1, "moment", omega=OMEGA)
    assert sz.positions == (0.0, 2 * A)  # first and last cylinder: lever arm 2a
    u1, u2 = sz.unbalances
    assert u1 == u2 == pytest.approx(math.sqrt(3) * m * R / 4, rel=1e-10)
    # unbalance × (shaft speed)² × lever arm = the moment component to cancel
    assert u1 * OMEGA**2 * 2 * A == pytest.approx(counter, rel=1e-10)
    assert sz.moment_component == pytest.approx(counter, rel=1e-10)
    assert abs(math.remainder(sz.phases[1] - sz.phases[0], 2 * math.pi)) == pytest.approx(math.pi)

    one = dataclasses.replace(engine, balance_shafts=(sz.shaft,))
    s = balance_summary(one, OMEGA).order(1.0)
    assert s.moment == pytest.approx(full, rel=1e-10)  # the crank train's own
    assert s.residual_moment == pytest.approx(co, rel=1e-10)  # reduced by the designed amount
    assert full - s.residual_moment == pytest.approx(counter, rel=1e-9)
    assert s.residual_force_balanced  # a couple adds no force
    _, _, mp1, mm1 = rotating_components(one, 1)
    assert abs(mm1) < 1e-12 * abs(mp1)  # what is left is a circle turning with the crank

    # a co-rotating balancer sized on what is left cancels the rest
    sz2 = size_balance_shaft(one, 1, 1, "moment", omega=OMEGA)
    assert sz2.unbalances[0] * OMEGA**2 * 2 * A == pytest.approx(co, rel=1e-10)
    both = dataclasses.replace(engine, balance_shafts=(sz.shaft, sz2.shaft))
    s2 = balance_summary(both, OMEGA).order(1.0)
    assert s2.residual_moment < 1e-12 * full and s2.residual_moment_balanced  # measured ~1e-15


def test_bundled_inline_three_balancer_and_the_force_and_moment_sizing():
    engine = load_engine("three-cylinder")
    sz = size_balance_shaft(engine, 1, -1, "moment", omega=OMEGA)
    # counterweights turn with the crank: the counter-rotating half is √3 a (m/2) R ω² still
    assert sz.moment_component == pytest.approx(math.sqrt(3) * A * M_REC / 2 * R * OMEGA**2)
    s = balance_summary(dataclasses.replace(engine, balance_shafts=(sz.shaft,)), OMEGA)
    assert s.order(1.0).moment == pytest.approx(667.7, abs=0.05)
    assert s.order(1.0).residual_moment == pytest.approx(
        667.7 - sz.moment_component, abs=0.05
    )  # 452.7 N m
    # "both": two masses that cancel an order's force and moment components together
    off = make_engine([0], rotating_mass=0.5)  # a single cylinder: first-order force and moment
    off = dataclasses.replace(
        off, cylinders=(dataclasses.replace(off.cylinders[0], position=0.05),)
    )
    for ratio in (1, -1):
        both = size_balance_shaft(off, 1, ratio, "both", positions=(0.0, 0.1), omega=OMEGA)
        off = dataclasses.replace(off, balance_shafts=(*off.balance_shafts, both.shaft))
    o = balance_summary(off, OMEGA, reference_position=0.0).order(1.0)
    assert o.force > 10 and o.residual_force < 1e-12 * o.force
    assert o.residual_moment < 1e-12 * o.force * 0.05


def test_shaft_bearing_loads_lever_rule():
    engine, _, _ = _inline_three()
    u, b = 2e-3, 0.02
    couple = BalanceShaft(
        speed_ratio=-1,
        masses=(EccentricMass(u, 0.3, 0.0), EccentricMass(u, 0.3 + math.pi, 2 * A)),
        bearing_positions=(-b, 2 * A + b),
    )
    single = BalanceShaft(
        speed_ratio=2, masses=(EccentricMass(u, 1.0, 0.03),), bearing_positions=(0.0, 0.1)
    )
    bare = dataclasses.replace(couple, bearing_positions=())
    e = dataclasses.replace(engine, balance_shafts=(couple, single, bare))
    loads = balance_shaft_bearing_loads(e, OMEGA)
    f = u * OMEGA**2
    # a couple U ω² × 2a on a span 2a + 2b: each bearing U ω² 2a / (2a + 2b)
    expected = [f * 2 * A / (2 * A + 2 * b)] * 2
    expected += [4 * f * 0.07 / 0.1, 4 * f * 0.03 / 0.1]  # U (2ω)² split by the lever rule
    expected += [f, f]  # no bearings: the force at each mass
    assert [ld.force for ld in loads] == pytest.approx(expected, rel=1e-12)
    assert [ld.where for ld in loads] == ["bearing"] * 4 + ["mass"] * 2
    assert [ld.position for ld in loads] == pytest.approx([-b, 2 * A + b, 0.0, 0.1, 0.0, 2 * A])
