"""How large engine quantities can be, and how large they usually are.

Two tiers, both checked when an engine file is loaded:

* :data:`LIMITS`: values no crank engine has (a 1 km bore, a 1e30 kg piston, a compression
  ratio of 1e12).  They are errors (:class:`~cranktrain.errors.EngineSpecError`), raised by the
  loader as the field is read, because every analysis downstream would give a meaningless
  number for them.  The limits lie well beyond the largest engines built: two-stroke marine
  diesels have bores up to 1.08 m, strokes up to 3.5 m, pistons of about 10 t and run at
  60-100 rpm; model engines have bores of 5 mm and run at up to 40 000 rpm.
* :data:`USUAL`: ranges that engines normally fall in.  A value outside is possible (a racing
  engine, a research engine) but often a slip of the unit, so :func:`plausibility_warnings`
  gives one line naming the value and the usual range, and the analysis goes on.

Sources of the usual ranges: J. B. Heywood, *Internal Combustion Engine Fundamentals*
(McGraw-Hill), Ch. 1-2: mean piston speed 8-15 m/s at rated power for most engines, up to
about 25 m/s in racing engines; bore/stroke 0.8-1.2 for small and medium engines, about 0.5
for large slow-speed ones, more in racing engines; connecting rod length / crank radius 3-4
for small and medium engines, 5-9 for large slow-speed ones (crank radius / rod length
0.11-0.33); compression ratio 8-12 spark-ignition, 12-24 diesel.  Peak cylinder pressure:
gasoline engines reach 50-100 bar, heavy-duty diesels about 200-250 bar.  Crankpin and main
journal diameters relative to the bore: the bundled examples have 0.52-0.60 and 0.65-0.70;
the usual ranges below are wider.  Each range is widened beyond these figures so that only
the unusual is flagged.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from cranktrain.errors import PlausibilityWarning

_RPM = 2.0 * math.pi / 60.0

#: Hard limits [SI] of the engine file's fields: (minimum, maximum); None for no bound.
LIMITS: dict[str, tuple[float | None, float | None]] = {
    "bore": (1e-3, 2.0),
    "crank_radius": (5e-4, 2.5),
    "rod_length": (1e-3, 10.0),
    "compression_ratio": (1.0, 100.0),
    "combustion_scale": (0.0, 2.0),  # a cylinder's pressure rise over its motored trace [-]
    "mass": (0.0, 1e5),  # pistons, pins, rods, rotating and counterweight masses [kg]
    "rod_inertia": (0.0, 1e6),
    "inertia": (0.0, 1e7),  # flywheel and crankshaft [kg m^2]
    "position": (-100.0, 100.0),  # axial positions along the crankshaft [m]
    "pitch": (1e-3, 5.0),
    "radius": (0.0, 10.0),  # counterweight and balance-shaft mass radius [m]
    "unbalance": (0.0, 1e6),  # balance-shaft unbalance m e [kg m]
    "speed": (0.0, 1e5 * _RPM),
    "crankcase_pressure": (0.0, 1e7),
    "oil_viscosity": (0.0, 10.0),  # dynamic [Pa s]: engine oils are 1e-3 .. 1 Pa s
    "film_thickness": (0.0, 1e-4),  # minimum oil-film limit [m]
    "oil_temperature": (200.0, 600.0),  # [K]
}

#: Most speeds a speed grid may hold (the engine file's ``speed_range`` at ``speed_step``, a
#: fidelity's sweep, ``--speeds``): 500-12 000 rpm at the fine fidelity's 5 rpm is 2301.
MAX_SPEEDS = 4000

#: Usual ranges (low, high) of the quantities checked by :func:`plausibility_warnings`.
USUAL: dict[str, tuple[float, float]] = {
    "mean_piston_speed": (3.0, 25.0),  # [m/s] at rated speed
    "peak_pressure": (15e5, 300e5),  # [Pa] largest over the operating points
    "rod_ratio": (0.1, 0.4),  # crank radius / rod length of a push rod [-]
    "bore_stroke": (0.4, 2.5),  # bore / stroke (opposed pistons: the sum of the strokes) [-]
    "compression_ratio": (6.0, 25.0),
    "piston_density": (200.0, 4000.0),  # piston group mass / bore^3 [kg/m^3]
    "pin_bore": (0.4, 0.9),  # crankpin diameter / bore [-]
    "journal_bore": (0.45, 1.1),  # main-journal diameter / bore [-]
}


def bounds(key: str) -> dict:
    """Bounds of a field from :data:`LIMITS` as the reader's getter keywords
    (``minimum``, ``maximum``)."""
    lo, hi = LIMITS[key]
    return {"minimum": lo, "maximum": hi}


def _outside(value: float, key: str) -> bool:
    lo, hi = USUAL[key]
    return not lo <= value <= hi


def _peak_pressure(engine) -> tuple[float, int] | None:
    """Largest absolute cylinder pressure [Pa] of cylinder 1 over the operating points and
    the (1-based) point that has it; None when a source cannot be evaluated here."""
    from cranktrain.core.pressure import source_pressure
    from cranktrain.errors import CranktrainError

    cyl = engine.cylinders[0]
    alpha = np.linspace(-engine.cycle_angle / 2, engine.cycle_angle / 2, 1441)[:-1]
    best = None
    for k, op in enumerate(engine.pressure):
        try:
            p = float(np.max(source_pressure(engine, cyl, op.source, alpha)))
        except CranktrainError:
            return None
        if best is None or p > best[0]:
            best = (p, k + 1)
    return best


def plausibility_warnings(engine) -> list[str]:
    """One line per unusual value of `engine` (a loaded :class:`~cranktrain.spec.engine.Engine`),
    naming the field, the value and its usual range (:data:`USUAL`); empty for a usual engine.
    Cylinders with the same unusual value (from ``[defaults]``) share one line."""
    out: list[str] = []
    op = engine.operating
    rpm = op.rated_speed / _RPM
    shared: dict[tuple[str, str], list[int]] = {}  # (key, message) -> cylinders

    def cylinder_line(c, key: str, text: str) -> None:
        shared.setdefault((key, text), []).append(c.index)

    for c in engine.cylinders:
        stroke = sum(p.stroke for p in c.pistons)
        cm = 2.0 * max(p.stroke for p in c.pistons) * op.rated_speed / (2.0 * math.pi)
        if _outside(cm, "mean_piston_speed"):
            lo, hi = USUAL["mean_piston_speed"]
            cylinder_line(
                c,
                "",
                f"mean piston speed {cm:.3g} m/s at the rated {rpm:.0f} rpm is outside the "
                f"usual {lo:g}-{hi:g} m/s (stroke and operating.rated_speed)",
            )
        if _outside(c.bore / stroke, "bore_stroke"):
            lo, hi = USUAL["bore_stroke"]
            cylinder_line(
                c,
                ".bore",
                f"{c.bore * 1e3:.4g} mm over a stroke of {stroke * 1e3:.4g} mm is a bore/stroke "
                f"ratio of {c.bore / stroke:.3g}, outside the usual {lo:g}-{hi:g}",
            )
        if _outside(c.compression_ratio, "compression_ratio"):
            lo, hi = USUAL["compression_ratio"]
            cylinder_line(
                c,
                ".compression_ratio",
                f"{c.compression_ratio:g} is outside the usual {lo:g}-{hi:g}",
            )
        for p in c.pistons:
            piston = f" {p.name} piston" if len(c.pistons) > 1 else ""
            if p.linkage == "push" and _outside(p.rod_ratio, "rod_ratio"):
                lo, hi = USUAL["rod_ratio"]
                cylinder_line(
                    c,
                    piston,
                    f"rod ratio crank_radius/rod_length = {p.rod_ratio:.3g} is outside the "
                    f"usual {lo:g}-{hi:g}",
                )
            density = p.piston_group_mass / c.bore**3
            if _outside(density, "piston_density"):
                lo, hi = USUAL["piston_density"]
                cylinder_line(
                    c,
                    piston,
                    f"piston_mass + pin_mass + ring_mass = {p.piston_group_mass:.4g} kg is "
                    f"unusual for a {c.bore * 1e3:.4g} mm bore (usually {lo * c.bore**3:.3g}-"
                    f"{hi * c.bore**3:.3g} kg, i.e. {lo:g}-{hi:g} kg/m^3 x bore^3)",
                )
    for (key, text), cylinders in shared.items():
        also = (
            f" (the same for cylinders {', '.join(map(str, cylinders))})"
            if len(cylinders) > 1
            else ""
        )
        out.append(f"cylinder[{cylinders[0]}]{key}: {text}{also}")
    peak = _peak_pressure(engine)
    if peak is not None and _outside(peak[0], "peak_pressure"):
        lo, hi = USUAL["peak_pressure"]
        hint = ""
        if not 1e-2 * lo <= peak[0] <= 1e2 * hi:
            hint = ": is the pressure unit right?"
        out.append(
            f"pressure.point[{peak[1]}]: peak cylinder pressure {peak[0] / 1e5:.4g} bar is "
            f"outside the usual {lo / 1e5:g}-{hi / 1e5:g} bar{hint}"
        )
    lo, hi = op.speed_min / _RPM, op.speed_max / _RPM
    for key, w in (("rated_speed", op.rated_speed), ("max_torque_speed", op.max_torque_speed)):
        if w is not None and not op.speed_min - 1e-9 <= w <= op.speed_max + 1e-9:
            out.append(
                f"operating.{key}: {w / _RPM:.0f} rpm lies outside operating.speed_range "
                f"{lo:.0f}-{hi:.0f} rpm"
            )
    shaft = engine.crankshaft
    if shaft is not None:
        bore = engine.cylinders[0].bore
        for key, items in (
            ("pin_diameter", shaft.throws),
            ("main_journal_diameter", shaft.journals),
        ):
            usual = "pin_bore" if key == "pin_diameter" else "journal_bore"
            lo, hi = USUAL[usual]
            for item in items:
                if _outside(item.diameter / bore, usual):
                    out.append(
                        f"crankshaft.{key}: {item.diameter * 1e3:.4g} mm is {item.diameter / bore:.3g} "
                        f"of the {bore * 1e3:.4g} mm bore, outside the usual {lo:g}-{hi:g}"
                    )
                    break
    return out


def warn_implausible(engine) -> None:
    """Issue each of :func:`plausibility_warnings` as a
    :class:`~cranktrain.errors.PlausibilityWarning` (the command line prints one line each)."""
    for text in plausibility_warnings(engine):
        warnings.warn(text, PlausibilityWarning, stacklevel=3)
