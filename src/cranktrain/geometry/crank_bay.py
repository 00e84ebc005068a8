"""One bay of a parametric crankshaft: the throw(s) between two main journals, cut at the journal
centres — the model extent of the classification societies' finite-element guidance.

IACS UR M53 Appendix III ("Guidance for calculation of stress concentration factors in the web
fillet radii of crankshafts by utilising the finite element method", §2.1) asks for one
complete crank "from the main bearing centreline to the opposite side main bearing
centreline".  :func:`bay_geometry` makes that solid from a :class:`CrankshaftGeometry`: the
two main journals of the bay shortened to their halves on the web side (so that the model's
end faces are the journal centre planes), the webs and pins of the bay unchanged, nose,
flange and oil bores left out (the guidance does not model oil drillings further than 2 r
from a fillet, and its SCFs do not cover the oil bore, §1.1.5).  Counterweights stay on the
webs that carry them in the engine (they add to the throw's stiffness).

A bay of an inline engine holds one throw; a bay of the opposed-piston example holds two
throws sharing their middle web (layout ``J T T J``).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace

from cranktrain.errors import GeometryError
from cranktrain.spec.crankshaft_geometry import CrankshaftGeometry, Journal, Web


@dataclass(frozen=True)
class Bay:
    """The throws between two neighbouring main journals (0-based indices into the geometry)."""

    journals: tuple[int, int]
    throws: tuple[int, ...]
    webs: tuple[int, ...]

    @property
    def throw_numbers(self) -> tuple[int, ...]:
        """1-based throw numbers, as the engine file counts them."""
        return tuple(t + 1 for t in self.throws)


def crank_bays(geometry: CrankshaftGeometry) -> list[Bay]:
    """Every bay with at least one throw, from the nose (throws before the first or after the
    last journal, e.g. an overhung crank, have no bay and are left out)."""
    journals = sorted(geometry.journals, key=lambda j: j.position)
    out = []
    for a, b in itertools.pairwise(journals):
        throws = tuple(t.index for t in geometry.throws if a.position < t.position < b.position)
        if not throws:
            continue
        webs = tuple(w.index for w in geometry.webs if a.z_end - 1e-12 <= w.z_start < b.z_start)
        out.append(Bay((a.index, b.index), throws, webs))
    return out


def bay_geometry(geometry: CrankshaftGeometry, bay: Bay) -> CrankshaftGeometry:
    """The solid of one bay from journal centre to journal centre (module docstring).

    The result is placed as in the engine (same ``z``, same throw angles); its journals,
    webs and throws are renumbered from 0 in the bay.

    Raises
    ------
    GeometryError
        A half journal would be too short to carry its fillet (``length / 2 <= 2 r_G``).
    """
    ja, jb = (geometry.journals[i] for i in bay.journals)
    halves = []
    for k, (j, start) in enumerate(((ja, ja.position), (jb, jb.z_start))):
        half = 0.5 * j.length
        if half <= 2.0 * geometry.fillet_radius_journal:
            raise GeometryError(
                f"crankshaft.main_journal_length: half of journal {j.index + 1} "
                f"({half * 1e3:g} mm) cannot carry its fillet in the one-bay model"
            )
        halves.append(Journal(k, start + 0.5 * half, j.diameter, half))
    renumber = {t: k for k, t in enumerate(bay.throws)}
    throws = tuple(replace(geometry.throws[t], index=renumber[t]) for t in bay.throws)
    webs = tuple(
        Web(
            k,
            geometry.webs[w].z_start,
            geometry.webs[w].z_end,
            tuple(renumber[t] for t in geometry.webs[w].throws),
            geometry.webs[w].counterweight,
        )
        for k, w in enumerate(bay.webs)
    )
    out = replace(
        geometry,
        journals=tuple(halves),
        throws=throws,
        webs=webs,
        nose_diameter=0.0,
        nose_length=0.0,
        flange_diameter=0.0,
        flange_thickness=0.0,
        oil_bore_diameter=0.0,
        layout=("J",) + ("T",) * len(throws) + ("J",),
    )
    return out.validate()


def bay_key(geometry: CrankshaftGeometry, bay: Bay) -> tuple:
    """Dimensions that make two bays the same solid up to a rotation about the axis and a
    shift along it (rounded to 1 µm and 1e-6 rad): bays with equal keys have equal SCFs."""
    g = bay_geometry(geometry, bay)
    z0 = g.journals[0].z_start
    angle0 = g.throws[0].throw_angle

    def mm(x):
        return round(x * 1e6)

    return (
        tuple((mm(j.position - z0), mm(j.diameter), mm(j.length)) for j in g.journals),
        tuple(
            (
                mm(t.position - z0),
                mm(t.diameter),
                mm(t.length),
                mm(t.crank_radius),
                round(math.remainder(t.throw_angle - angle0, 2 * math.pi) * 1e6),
            )
            for t in g.throws
        ),
        tuple((mm(w.z_start - z0), mm(w.z_end - z0), w.throws, w.counterweight) for w in g.webs),
    )
