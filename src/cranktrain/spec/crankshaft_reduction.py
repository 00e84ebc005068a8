"""The ``[crankshaft.reduction]`` table of an engine file: defaults of the Craig-Bampton
reduction, i.e. how the bearing loads enter the crankshaft and the spider kind (rigid
RBE2-like or averaging RBE3-like) of each interface.

.. code-block:: toml

    [crankshaft.reduction]
    load = "bearing-pressure"   # journal and crankpin forces as a bearing pressure (default),
                                # or "spider": through the interface spiders alone
    bearing_arc = "120 deg"     # loaded arc of the cosine pressure lobe
    bearing_profile = "parabolic"   # axial profile across the bearing: or "uniform"
    bearing_harmonics = 8       # circumferential harmonics of the pressure
    spider = "average"          # every interface; or per kind / per interface:
    # spider = { default = "average", flange = "rigid" }
    damping = 0.02              # modal damping ratio of the elastic modes
    modes = 24                  # modes of the modal analysis and fixed-interface modes of
                                # the reduction (default: the --fidelity preset's, else 24;
                                # --modes on the command line wins)

With ``load = "bearing-pressure"`` the journals and crankpins need averaging spiders (they
carry the interface motion, the pressure carries the load); ``spider = "rigid"`` there asks
for ``load = "spider"``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from cranktrain.errors import EngineSpecError
from cranktrain.spec.reader import Table

__all__ = [
    "LOAD_PATHS",
    "SPIDER_KINDS",
    "SPIDER_TYPES",
    "CrankshaftReductionOptions",
    "check_spider_key",
    "parse_reduction",
]

#: Spider kinds of the reduction interfaces (see :mod:`cranktrain.flex.reduction.interfaces`).
SPIDER_KINDS = ("rigid", "average")
#: Interface types a spider kind can be given for (besides single interfaces ``pin_2`` ...).
SPIDER_TYPES = ("default", "journal", "pin", "flange", "nose")
_SPIDER_NAME = re.compile(r"^(journal|pin)_[1-9][0-9]*$")


def check_spider_key(key: str, field: str) -> None:
    """Raise :class:`EngineSpecError` unless `key` is an interface type or interface name."""
    if key not in SPIDER_TYPES and not _SPIDER_NAME.match(key):
        raise EngineSpecError(
            f"{field}: {key!r} is not an interface type ({', '.join(SPIDER_TYPES)}) "
            "nor an interface name like journal_2 or pin_1"
        )


#: Modal damping ratio of the reduced crankshaft when the engine file gives none.
DEFAULT_DAMPING = 0.02
#: How journal and crankpin forces enter the crankshaft: a bearing pressure on the surface
#: (:mod:`cranktrain.flex.reduction.bearing_load`) or the interface spiders alone.
LOAD_PATHS = ("bearing-pressure", "spider")
#: Most modes an engine file or ``--modes`` asks for: the crankshaft's modes above the first
#: few dozen do not change any result, and each costs a Lanczos vector of the whole mesh.
MAX_MODES = 500
#: Default spider kind of every interface.
DEFAULT_SPIDER = "average"


@dataclass(frozen=True)
class CrankshaftReductionOptions:
    """Reduction defaults of the engine file (``[crankshaft.reduction]``).

    ``spider``: (key, kind) pairs; key ``default``, an interface type (``journal``, ``pin``,
    ``flange``, ``nose``) or one interface (``pin_2``); kind ``rigid`` (RBE2-like) or
    ``average`` (RBE3-like).  The most specific key wins: name, then type, then default.

    ``damping``: modal damping ratio of every elastic free-free mode of the reduced body
    (default 0.02, a typical structural value for a steel crankshaft).  Without damping a
    sweep speed that lands on a resonance of the reduced body answers with an amplitude set
    only by how close the speed grid falls to it (measured: minimum safety factor 0.41
    undamped against 1.63 at 2 % on one draft run).

    ``load``: :data:`LOAD_PATHS`; ``bearing_arc`` [rad], ``bearing_profile`` and
    ``bearing_harmonics`` shape the bearing pressure
    (:mod:`cranktrain.flex.reduction.bearing_load`).

    ``modes``: number of modes (None: the fidelity preset's or the default; the precedence is
    :func:`cranktrain.flex.crankshaft_fe.mode_count`).
    """

    spider: tuple[tuple[str, str], ...] = (("default", DEFAULT_SPIDER),)
    damping: float = DEFAULT_DAMPING
    load: str = "bearing-pressure"
    bearing_arc: float = math.radians(120.0)
    bearing_profile: str = "parabolic"
    bearing_harmonics: int = 8
    modes: int | None = None

    @property
    def spider_map(self) -> dict[str, str]:
        return dict(self.spider)


def parse_reduction(t: Table) -> CrankshaftReductionOptions:
    """``[crankshaft.reduction]``: ``spider`` as one kind or a table of kinds per key, the
    load path and its bearing pressure, damping."""
    raw = t.data.get("spider", DEFAULT_SPIDER)
    if isinstance(raw, dict):
        t.table("spider")
    else:
        t.string("spider", DEFAULT_SPIDER, choices=SPIDER_KINDS)
    damping = t.number("damping", DEFAULT_DAMPING, minimum=0.0, maximum=0.5)
    load = t.string("load", "bearing-pressure", choices=LOAD_PATHS)
    arc = t.quantity("bearing_arc", "angle", math.radians(120.0), minimum=math.radians(30.0))
    if arc > 2 * math.pi + 1e-12:
        raise EngineSpecError(f"{t.field('bearing_arc')}: more than 360 deg")
    profile = t.string("bearing_profile", "parabolic", choices=("parabolic", "uniform"))
    harmonics = t.integer("bearing_harmonics", 8, minimum=1)
    if harmonics > 32:
        raise EngineSpecError(f"{t.field('bearing_harmonics')}: {harmonics} is more than 32")
    modes = t.integer("modes", None, minimum=1, maximum=MAX_MODES)
    t.done()
    field = t.field("spider")
    items = {"default": raw} if isinstance(raw, str) else raw
    if not isinstance(items, dict) or not items:
        raise EngineSpecError(
            f"{field}: expected a kind ('rigid' or 'average') or a table such as "
            "{ journal = 'average', pin = 'rigid' }"
        )
    pairs = []
    for key, kind in items.items():
        where = field if isinstance(raw, str) else f"{field}.{key}"
        check_spider_key(key, where)
        if kind not in SPIDER_KINDS:
            raise EngineSpecError(f"{where}: {kind!r} is not one of 'rigid', 'average'")
        pairs.append((key, kind))
    if "default" not in items:
        pairs.insert(0, ("default", DEFAULT_SPIDER))
    if load == "bearing-pressure":
        table = dict(pairs)
        rigid = sorted(
            k
            for k, v in table.items()
            if v == "rigid" and (k in ("default", "journal", "pin") or _SPIDER_NAME.match(k))
        )
        # a rigid default matters only where journal/pin do not override it
        if (
            "default" in rigid
            and table.get("journal") == "average"
            and table.get("pin") == "average"
        ):
            rigid.remove("default")
        if rigid:
            raise EngineSpecError(
                f"{t.field('load')}: 'bearing-pressure' needs averaging spiders at the journals "
                f"and crankpins, but spider gives rigid for {', '.join(rigid)}; set "
                "load = 'spider' to keep rigid spiders there"
            )
    return CrankshaftReductionOptions(
        spider=tuple(pairs),
        damping=damping,
        load=load,
        bearing_arc=arc,
        bearing_profile=profile,
        bearing_harmonics=harmonics,
        modes=modes,
    )
