"""The ``[crankshaft]`` section of an engine file: a parametric crankshaft in SI units.

The crankshaft is a sequence of main journals ``J`` and throws ``T`` along its axis ``z``,
from the nose (front, free end, ``z < 0``) to the flywheel flange (rear).  A throw is
web · crankpin · web; two throws with no journal between them share one web (opposed-piston
inner/outer throws, V engines with split pins).  The geometry is drawn in the crank frame at
crank angle ``θ = 0``: the pin of a throw with crank radius ``r`` and throw angle ``ψ`` is
centred at ``(r sin ψ, r cos ψ)`` (it points along ``+y`` when ``θ = ψ``, see
:mod:`cranktrain.spec.engine`).  Crank radii and throw angles come from the engine's
pistons, not from this section.

.. code-block:: toml

    [crankshaft]
    layout = "J T J T J T J"            # from the nose; J = main journal, T = throw
    main_journal_diameter = "48 mm"     # a value, or a list with one value per journal
    main_journal_length = "22 mm"       # value or list
    # main_journal_positions = ["0 mm", "84 mm", ...]  # optional centres; webs then fill the bays
    pin_diameter = "42 mm"              # value or list per throw
    pin_length = "24 mm"                # value or list per throw
    web_thickness = "17 mm"             # value or list per web (omit with main_journal_positions)
    web_width = "64 mm"                 # width of the web at the pin end
    web_shape = "obround"               # "obround" (equal ends) or "tapered" (web_axis_width)
    # web_axis_width = "70 mm"          # width at the main-axis end (tapered)
    fillet_radius_pin = "2.5 mm"
    fillet_radius_journal = "2.5 mm"
    undercut_depth_pin = "0 mm"         # recess of the pin fillet into the web face
    undercut_depth_journal = "0 mm"
    counterweight_radius = "68 mm"      # outer radius of the sector opposite each pin
    counterweight_angle = "150 deg"     # sector angle
    counterweight_webs = [1, 2, 3, 4, 5, 6]  # webs (1-based, from the nose) carrying one; [] = none
    nose_diameter = "30 mm"
    nose_length = "40 mm"
    flange_diameter = "90 mm"
    flange_thickness = "14 mm"
    oil_bore_diameter = "5 mm"          # optional: one drilling per pin, from its nearest journal

    [crankshaft.mesh]
    size = "6 mm"                       # global element size
    fillet_size_factor = 0.8            # element size in fillets = factor x fillet radius
    curved = true                       # mid-edge nodes on the CAD surfaces

    [crankshaft.reduction]              # the reduced crankshaft (run, dynamics, reduce)
    spider = "average"                  # every interface; or per kind / per interface:
    # spider = { default = "average", flange = "rigid" }  (rigid journals/pins: load = "spider")
    damping = 0.02                      # modal damping ratio of the elastic modes
    modes = 24                          # modes (default: the --fidelity preset's, else 24)

Web numbering: webs are counted from the nose; a shared web counts once.  Each web extends
from the main axis to the pin(s) it carries; the web before the first throw of a bay is
attached to the preceding journal, and so on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from cranktrain.errors import EngineSpecError, GeometryError
from cranktrain.spec.crankshaft_geometry import (
    MAX_DIMENSION,
    WEB_SHAPES,
    CrankshaftGeometry,
    CrankshaftMeshOptions,
    Journal,
    Throw,
    Web,
)
from cranktrain.spec.crankshaft_reduction import parse_reduction
from cranktrain.spec.reader import Table


def _per_item(
    table: Table, key: str, kind: str, n: int, what: str, default=None
) -> tuple[float, ...]:
    """A positive value or a list of `n` positive values."""
    if not table.has(key) and default is not None:
        table.quantity(key, kind, None)
        return (default,) * n
    raw = table.data.get(key)
    if isinstance(raw, list):
        values = table.quantities(key, kind, positive=True, maximum=MAX_DIMENSION)
        if len(values) != n:
            raise EngineSpecError(
                f"{table.field(key)}: {len(values)} values given, the layout has {n} {what}"
            )
        return values
    value = table.quantity(key, kind, positive=True, maximum=MAX_DIMENSION)
    return (value,) * n


def _parse_layout(table: Table) -> tuple[str, ...]:
    raw = (
        table.raw_list("layout")
        if isinstance(table.data.get("layout"), list)
        else table.string("layout")
    )
    items = raw if isinstance(raw, list) else raw.replace(",", " ").split()
    out = []
    for i, item in enumerate(items):
        token = str(item).strip().upper()
        if token in ("J", "JOURNAL"):
            out.append("J")
        elif token in ("T", "THROW"):
            out.append("T")
        else:
            raise EngineSpecError(
                f"{table.field('layout')}[{i}]: {item!r} is neither J (journal) nor T (throw)"
            )
    if "J" not in out:
        raise EngineSpecError(f"{table.field('layout')}: needs at least one main journal (J)")
    return tuple(out)


def parse_crankshaft(table: Table, throws: Sequence[tuple[float, float]]) -> CrankshaftGeometry:
    """Read a ``[crankshaft]`` table.

    Parameters
    ----------
    table : Table
        The section (see the module docstring for its keys).
    throws : sequence of (crank_radius [m], throw_angle [rad])
        One entry per crank throw, in the order of the ``T`` entries of ``layout``.

    Returns
    -------
    CrankshaftGeometry
        Validated; :class:`GeometryError` names the fields of inconsistent parts,
        :class:`EngineSpecError` the malformed or unknown keys.
    """
    layout = _parse_layout(table)
    n_j, n_t = layout.count("J"), layout.count("T")
    if n_t != len(throws):
        raise EngineSpecError(
            f"{table.field('layout')}: {n_t} throws (T) but the engine has {len(throws)} throws"
        )
    dj = _per_item(table, "main_journal_diameter", "length", n_j, "journals")
    lj = _per_item(table, "main_journal_length", "length", n_j, "journals")
    dp = _per_item(table, "pin_diameter", "length", n_t, "throws")
    lp = _per_item(table, "pin_length", "length", n_t, "throws")
    # webs: one before and after every run of throws between journals (shared inside a run)
    web_slots = _web_slots(layout)
    n_w = len(web_slots)
    positions = table.quantities(
        "main_journal_positions", "length", None, minimum=-100.0, maximum=100.0
    )
    if positions is not None and table.has("web_thickness"):
        raise EngineSpecError(
            f"{table.field('web_thickness')}: give either web_thickness or "
            "main_journal_positions (the webs then fill the bays), not both"
        )
    tw = None if positions is not None else _per_item(table, "web_thickness", "length", n_w, "webs")
    if positions is not None and len(positions) != n_j:
        raise EngineSpecError(
            f"{table.field('main_journal_positions')}: {len(positions)} values given, "
            f"the layout has {n_j} journals"
        )
    shape = table.string("web_shape", "obround", choices=WEB_SHAPES)
    width = table.quantity("web_width", "length", positive=True, maximum=MAX_DIMENSION)
    axis_width = table.quantity(
        "web_axis_width", "length", None, positive=True, maximum=MAX_DIMENSION
    )
    if shape == "tapered" and axis_width is None:
        raise EngineSpecError(
            f"{table.field('web_axis_width')}: required for web_shape = 'tapered'"
        )
    if shape == "obround" and axis_width is not None:
        raise EngineSpecError(
            f"{table.field('web_axis_width')}: only used with web_shape = 'tapered'"
        )
    cw_webs = table.integers("counterweight_webs", None)
    cw_radius = table.quantity(
        "counterweight_radius", "length", 0.0, nonnegative=True, maximum=MAX_DIMENSION
    )
    cw_angle = table.quantity("counterweight_angle", "angle", 0.0, nonnegative=True)
    if cw_radius and cw_webs is None:
        cw_webs = tuple(range(1, n_w + 1))
    cw_webs = tuple(cw_webs or ())
    for i, w in enumerate(cw_webs):
        if not 1 <= w <= n_w:
            raise EngineSpecError(
                f"{table.field('counterweight_webs')}[{i}]: web {w} does not exist (1..{n_w})"
            )
    if cw_webs and not (cw_radius and cw_angle):
        raise EngineSpecError(
            f"{table.field('counterweight_radius')}: counterweight_webs need "
            "counterweight_radius and counterweight_angle"
        )
    mesh_t = table.table("mesh", {})
    mesh = CrankshaftMeshOptions(
        size=mesh_t.quantity("size", "length", 0.006, positive=True, maximum=MAX_DIMENSION),
        fillet_size_factor=mesh_t.number("fillet_size_factor", 0.8, positive=True),
        curved=mesh_t.boolean("curved", True),
    )
    mesh_t.done()
    reduction = parse_reduction(table.table("reduction", {}))

    journals, pins, webs = _place(
        layout, web_slots, dj, lj, dp, lp, tw, positions, throws, set(cw_webs), table
    )
    geom = CrankshaftGeometry(
        journals=journals,
        throws=pins,
        webs=webs,
        web_width=width,
        web_axis_width=axis_width if axis_width is not None else width,
        web_shape=shape,
        fillet_radius_pin=table.quantity(
            "fillet_radius_pin", "length", nonnegative=True, maximum=MAX_DIMENSION
        ),
        fillet_radius_journal=table.quantity(
            "fillet_radius_journal", "length", nonnegative=True, maximum=MAX_DIMENSION
        ),
        undercut_depth_pin=table.quantity(
            "undercut_depth_pin", "length", 0.0, nonnegative=True, maximum=MAX_DIMENSION
        ),
        undercut_depth_journal=table.quantity(
            "undercut_depth_journal", "length", 0.0, nonnegative=True, maximum=MAX_DIMENSION
        ),
        counterweight_radius=cw_radius,
        counterweight_angle=cw_angle,
        nose_diameter=table.quantity(
            "nose_diameter", "length", 0.0, nonnegative=True, maximum=MAX_DIMENSION
        ),
        nose_length=table.quantity(
            "nose_length", "length", 0.0, nonnegative=True, maximum=MAX_DIMENSION
        ),
        flange_diameter=table.quantity(
            "flange_diameter", "length", 0.0, nonnegative=True, maximum=MAX_DIMENSION
        ),
        flange_thickness=table.quantity(
            "flange_thickness", "length", 0.0, nonnegative=True, maximum=MAX_DIMENSION
        ),
        oil_bore_diameter=table.quantity(
            "oil_bore_diameter", "length", 0.0, nonnegative=True, maximum=MAX_DIMENSION
        ),
        mesh=mesh,
        layout=layout,
        reduction=reduction,
    )
    return geom.validate(table.path or "crankshaft")


def _web_slots(layout: tuple[str, ...]) -> list[tuple[int, ...]]:
    """For each web, the 0-based throws it carries (one, or two for a shared web)."""
    slots: list[tuple[int, ...]] = []
    t = 0
    prev = None
    for item in layout:
        if item == "T":
            if prev == "T":
                slots.append((t - 1, t))
            else:
                slots.append((t,))
            t += 1
        elif prev == "T":
            slots.append((t - 1,))
        prev = item
    if prev == "T":
        slots.append((t - 1,))
    return slots


def _place(layout, web_slots, dj, lj, dp, lp, tw, positions, throws, cw_set, table):
    """Axial positions of journals, pins and webs."""
    journals, pins, webs = [], [], []
    if positions is None:
        z, j, t, w = 0.0, 0, 0, 0
        prev = None
        for item in layout:
            if item == "J":
                if prev == "T":  # closing web of the run
                    webs.append(Web(w, z, z + tw[w], web_slots[w], w + 1 in cw_set))
                    z += tw[w]
                    w += 1
                journals.append(Journal(j, z + lj[j] / 2, dj[j], lj[j]))
                z += lj[j]
                j += 1
            else:
                webs.append(Web(w, z, z + tw[w], web_slots[w], w + 1 in cw_set))
                z += tw[w]
                w += 1
                r, psi = throws[t]
                pins.append(Throw(t, z + lp[t] / 2, dp[t], lp[t], float(r), float(psi)))
                z += lp[t]
                t += 1
            prev = item
        if prev == "T":
            webs.append(Web(w, z, z + tw[w], web_slots[w], w + 1 in cw_set))
        # shift so that the first journal's front face is at z = 0 when the layout starts with J
        return tuple(journals), tuple(pins), tuple(webs)
    # explicit journal centres: the webs of each bay share the free length equally
    jpos = list(positions)
    for a, b in zip(range(len(jpos)), range(1, len(jpos)), strict=False):
        if jpos[b] <= jpos[a]:
            raise EngineSpecError(
                f"{table.field('main_journal_positions')}: must increase from the nose"
            )
    journals = [Journal(i, jpos[i], dj[i], lj[i]) for i in range(len(jpos))]
    bays: list[list[int]] = []
    run: list[int] = []
    t = 0
    seen_j = 0
    for item in layout:
        if item == "T":
            run.append(t)
            t += 1
        else:
            if run:
                if seen_j == 0:
                    raise EngineSpecError(
                        f"{table.field('main_journal_positions')}: throws before the first "
                        "journal need web_thickness instead"
                    )
                bays.append(run)
            run = []
            seen_j += 1
    if run:
        raise EngineSpecError(
            f"{table.field('main_journal_positions')}: throws after the last journal need "
            "web_thickness instead"
        )
    w = 0
    for k, bay in enumerate(bays):
        a, b = journals[k], journals[k + 1]
        free = b.z_start - a.z_end - sum(lp[i] for i in bay)
        thick = free / (len(bay) + 1)
        z = a.z_end
        for n, ti in enumerate(bay):
            webs.append(Web(w, z, z + thick, web_slots[w], w + 1 in cw_set))
            z += thick
            w += 1
            r, psi = throws[ti]
            pins.append(Throw(ti, z + lp[ti] / 2, dp[ti], lp[ti], float(r), float(psi)))
            z += lp[ti]
            if n == len(bay) - 1:
                webs.append(Web(w, z, z + thick, web_slots[w], w + 1 in cw_set))
                w += 1
    return tuple(journals), tuple(pins), tuple(webs)


def engine_throws(engine) -> list[tuple[float, float]]:
    """(crank_radius [m], throw_angle [rad]) per throw number 1..n of an engine's pistons."""
    by_throw: dict[int, tuple[float, float]] = {}
    for c in engine.cylinders:
        for p in c.pistons:
            by_throw.setdefault(p.throw, (p.crank_radius, p.throw_angle))
    return [by_throw[k] for k in sorted(by_throw)]


def parse(table: Table, engine) -> CrankshaftGeometry:
    """Entry point used by :func:`cranktrain.spec.load_engine` for the ``[crankshaft]`` section.

    Without ``main_journal_positions`` the crankshaft is placed so that the first crankpin's
    centre lies at the axial position of the cylinder that uses throw 1 (engine ``z``).
    """
    geom = parse_crankshaft(table, engine_throws(engine))
    if not table.has("main_journal_positions") and geom.throws:
        for c in engine.cylinders:
            if any(p.throw == 1 for p in c.pistons):
                geom = geom.shifted(c.position - geom.throws[0].position)
                break
    path = table.path or "crankshaft"
    _check_against_engine(geom, engine, path)
    geom.check_mesh_size(geom.mesh.size, geom.mesh.fillet_size_factor, field=f"{path}.mesh.size")
    return geom


def _check_against_engine(geom: CrankshaftGeometry, engine, path: str) -> None:
    """The crankshaft fits its engine: each crankpin lies under the cylinders that act on it
    (the crankshaft's lengths add up to the cylinder positions; not checked for opposed-piston
    engines, whose cylinder position is nominal), and no web or counterweight reaches the
    piston pin of a push rod at bottom dead centre (``rod_length - crank_radius`` from the
    axis)."""
    mm = lambda v: f"{v * 1e3:g} mm"  # noqa: E731
    pins = {t.index + 1: t for t in geom.throws}
    clearance = math.inf
    for c in engine.cylinders:
        for p in c.pistons:
            pin = pins[p.throw]
            if engine.layout != "opposed-piston" and abs(c.position - pin.position) > (
                pin.length / 2 + 1e-9
            ):
                raise GeometryError(
                    f"{path}: the crankpin of throw {p.throw} spans {mm(pin.z_start)} to "
                    f"{mm(pin.z_end)} along the crankshaft, but cylinder {c.index} sits at "
                    f"{mm(c.position)}: main_journal_length, web_thickness and pin_length must "
                    "add up to the cylinder positions (cylinder_pitch)"
                )
            if p.linkage == "push":
                clearance = min(clearance, p.rod.length - p.crank_radius)
    if any(w.counterweight for w in geom.webs) and geom.counterweight_radius >= clearance:
        raise GeometryError(
            f"{path}.counterweight_radius: {mm(geom.counterweight_radius)} reaches the piston pin "
            f"at bottom dead centre ({mm(clearance)} from the axis: rod_length - crank_radius)"
        )
    reach = max(t.crank_radius for t in geom.throws) + geom.web_radius_pin()
    if reach >= clearance:
        raise GeometryError(
            f"{path}.web_width: the webs reach {mm(reach)} from the axis, the piston pin at "
            f"bottom dead centre {mm(clearance)} (rod_length - crank_radius)"
        )
