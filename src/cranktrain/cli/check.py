"""``cranktrain check ENGINE``: validate an engine file and print its summary."""

from __future__ import annotations

import itertools
import math

from cranktrain.cli.common import add_engine_argument


def register(sub):
    p = sub.add_parser(
        "check",
        help="validate an engine file and print a summary",
        description=(
            "Validate ENGINE and print displacement, compression ratio, rod ratios, reciprocating "
            "and rotating masses per cylinder and firing intervals. Exit status 2 on invalid input."
        ),
    )
    add_engine_argument(p)
    p.set_defaults(func=run)
    return p


def summary_lines(engine) -> list[str]:
    """The human-readable summary printed by ``cranktrain check``."""
    lines = [
        f"engine        {engine.name}: {engine.description}".rstrip(": "),
        f"layout        {engine.layout}, {engine.cycle}, {len(engine.cylinders)} cylinder(s), {engine.n_throws} throw(s)",
        f"displacement  {engine.displacement * 1e6:.1f} cm^3 ({engine.displacement * 1e3:.3f} l)",
        f"rated speed   {engine.operating.rated_speed * 30 / math.pi:.0f} rpm; range "
        f"{engine.operating.speed_min * 30 / math.pi:.0f}-{engine.operating.speed_max * 30 / math.pi:.0f} rpm",
        f"firing order  {'-'.join(map(str, engine.firing_order))}",
        "",
        "cyl  bore[mm]  CR     piston       R[mm]  L[mm]  lambda  stroke[mm]  m_rec[kg]  m_rot[kg]  firing[deg]",
    ]
    fa1 = engine.cylinders[0].firing_angle  # firing angles shown from cylinder 1's, as written
    for c in engine.cylinders:
        for j, p in enumerate(c.pistons):
            head = (
                f"{c.index:<4d} {c.bore * 1e3:8.2f}  {c.compression_ratio:5.2f}"
                if j == 0
                else " " * 20
            )
            fire = f"{math.degrees(c.firing_angle - fa1):11.1f}" if j == 0 else ""
            rot = p.rotating_mass + p.rod.big_end_mass
            lines.append(
                f"{head}  {p.name:<11s} {p.crank_radius * 1e3:6.2f} {p.rod.length * 1e3:6.1f}  {p.rod_ratio:6.4f}"
                f"  {p.stroke * 1e3:10.3f}  {p.reciprocating_mass:9.4f}  {rot:9.4f}  {fire}"
            )
    order = list(engine.firing_order)
    k = order.index(1)
    order = order[k:] + order[:k]
    fa = {c.index: c.firing_angle - fa1 for c in engine.cylinders}
    angles = [fa[i] for i in order] + [engine.cycle_angle]
    intervals = [math.degrees(b - a) for a, b in itertools.pairwise(angles)]
    lines += ["", "firing intervals [deg]  " + ", ".join(f"{x:.1f}" for x in intervals)]
    scaled = [c for c in engine.cylinders if c.combustion_scale != 1.0]
    if scaled:
        lines.append(
            "combustion scale        "
            + ", ".join(f"cylinder {c.index} {c.combustion_scale:g}" for c in scaled)
            + " (pressure rise over the motored trace)"
        )
    lines.append(
        "(m_rec: piston group + rod small-end share; m_rot: throw unbalance + rod big-end share)"
    )
    for k, shaft in enumerate(engine.balance_shafts):
        masses = "; ".join(
            f"{m.unbalance * 1e3:.4g} kg mm at {math.degrees(m.phase):.1f} deg, "
            f"z = {m.position * 1e3:.1f} mm"
            for m in shaft.masses
        )
        lines.append(
            f"balance shaft {shaft.name or k + 1}: {shaft.speed_ratio:+d} x crank speed; {masses}"
        )
    return lines


def run(args) -> int:
    from cranktrain.spec import load_engine

    engine = load_engine(args.engine)
    lines = summary_lines(engine)
    if engine.section("durability") is not None:
        from cranktrain.cli.run import fatigue_lines

        lines += ["", *fatigue_lines(engine)]  # reads and fits a fatigue-test file
    print("\n".join(lines))
    return 0
