"""The firing order of an engine file and the firing angle of every cylinder: given for every
cylinder (each at one of its top dead centres) or from ``firing_order`` (each next cylinder
at its next top dead centre), and the check that the two agree.
"""

from __future__ import annotations

import math
from dataclasses import replace

from cranktrain.errors import EngineSpecError
from cranktrain.spec.engine import Cylinder, Piston
from cranktrain.spec.reader import Table


def _tdc_tolerance(p: Piston) -> float:
    """How far [rad] a firing angle may lie from ``throw_angle + axis_angle``: 0.1 deg, plus the
    shift of the dead centre by a pin offset (``asin(e / (L + R))``)."""
    return math.radians(0.1) + abs(math.asin(p.pin_offset / (p.rod.length + p.crank_radius)))


def order_of_angles(cylinders: list[Cylinder], cycle_angle: float) -> tuple[int, ...]:
    """Cylinders by firing angle, from cylinder 1 on (explicit firing angles, no firing_order)."""
    fa1 = cylinders[0].firing_angle
    return tuple(
        c.index
        for c in sorted(cylinders, key=lambda c: ((c.firing_angle - fa1) % cycle_angle, c.index))
    )


def check_firing_order(cylinders: list[Cylinder], order: tuple[int, ...], cycle: float) -> None:
    """The firing order (from cylinder 1 on) lists the cylinders by increasing firing angle."""
    fa = {c.index: c.firing_angle for c in cylinders}
    k = order.index(1)
    seq = order[k:] + order[:k]
    rel = [(fa[i] - fa[1]) % cycle for i in seq]
    for a, b, i, j in zip(rel, rel[1:], seq, seq[1:], strict=False):
        if b < a - 1e-9:
            raise EngineSpecError(
                f"firing_order: {list(order)} has cylinder {j} (firing at "
                f"{math.degrees(fa[j] - fa[1]):g} deg) after cylinder {i} (at "
                f"{math.degrees(fa[i] - fa[1]):g} deg); "
                "list the cylinders in the order of their firing angles"
            )


def parse_firing_order(top: Table, n: int) -> tuple[int, ...]:
    order = top.integers("firing_order", tuple(range(1, n + 1)))
    if sorted(order) != list(range(1, n + 1)):
        raise EngineSpecError(
            f"firing_order: {list(order)} is not a permutation of the cylinders 1..{n}"
        )
    return tuple(order)


def assign_firing_angles(cylinders, order, cycle_angle, tables) -> list[Cylinder]:
    """Firing TDC of each cylinder, as a crank angle: cylinder 1 at its TDC ``psi_1 + gamma_1``
    (0 for an upright cylinder 1 on throw 1; a V or boxer engine's cylinder 1 is tilted), then
    each next cylinder in the firing order at its next TDC (a crank angle where its throw lines
    up with its axis) after the previous one.  Explicit ``firing_angle`` values are relative to
    cylinder 1's TDC, as ``docs/engine-file.md`` says."""
    by_index = {c.index: c for c in cylinders}
    explicit = [c for c in cylinders if not math.isnan(c.firing_angle)]
    if explicit and len(explicit) != len(cylinders):
        missing = next(c for c in cylinders if math.isnan(c.firing_angle))
        raise EngineSpecError(
            f"cylinder[{missing.index}].firing_angle: give it for every cylinder or for none"
        )
    first = by_index[1]
    p1 = first.pistons[0]
    base = p1.throw_angle + p1.axis_angle
    if explicit:
        for c in cylinders:  # a cylinder fires at one of its top dead centres
            p = c.pistons[0]
            tdc = p.throw_angle + p.axis_angle - base
            off = math.remainder(c.firing_angle - tdc, 2 * math.pi)
            if abs(off) > _tdc_tolerance(p):
                raise EngineSpecError(
                    f"cylinder[{c.index}].firing_angle: {math.degrees(c.firing_angle):g} deg is not a "
                    f"top dead centre of this cylinder (its TDCs are at "
                    f"{math.degrees(tdc % (2 * math.pi)):g} deg + k 360 deg, from throw_angle and "
                    "axis_angle)"
                )
        return [replace(c, firing_angle=c.firing_angle + base) for c in cylinders]
    if order[0] != 1:
        k = order.index(1)
        order = order[k:] + order[:k]
    angles = {1: 0.0}
    prev = 0.0
    for idx in order[1:]:
        p = by_index[idx].pistons[0]
        tdc = (p.throw_angle + p.axis_angle - base) % (2 * math.pi)
        cand = tdc
        while cand <= prev + 1e-9:
            cand += 2 * math.pi
        angles[idx] = cand
        prev = cand
    if prev >= cycle_angle - 1e-9:
        raise EngineSpecError(
            f"firing_order: {list(order)} does not fit the throw angles within one cycle "
            f"(last cylinder would fire at {math.degrees(prev):.1f} deg)"
        )
    return [replace(c, firing_angle=angles[c.index] + base) for c in cylinders]
