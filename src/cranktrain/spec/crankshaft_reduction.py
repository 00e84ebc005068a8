"""The ``[crankshaft.reduction]`` table of an engine file: defaults of the Craig-Bampton
reduction, i.e. the spider kind (rigid RBE2-like or averaging RBE3-like) of each interface.

.. code-block:: toml

    [crankshaft.reduction]
    spider = "rigid"        # every interface; or per kind / per interface:
    # spider = { default = "rigid", journal = "average", pin = "rigid", pin_2 = "average" }
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from cranktrain.errors import EngineSpecError
from cranktrain.spec.reader import Table

__all__ = [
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
    """

    spider: tuple[tuple[str, str], ...] = (("default", "rigid"),)
    damping: float = DEFAULT_DAMPING

    @property
    def spider_map(self) -> dict[str, str]:
        return dict(self.spider)


def parse_reduction(t: Table) -> CrankshaftReductionOptions:
    """``[crankshaft.reduction]``: ``spider`` as one kind or a table of kinds per key."""
    raw = t.data.get("spider", "rigid")
    if isinstance(raw, dict):
        t.table("spider")
    else:
        t.string("spider", "rigid", choices=SPIDER_KINDS)
    damping = t.number("damping", DEFAULT_DAMPING, minimum=0.0, maximum=0.5)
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
        pairs.insert(0, ("default", "rigid"))
    return CrankshaftReductionOptions(spider=tuple(pairs), damping=damping)
