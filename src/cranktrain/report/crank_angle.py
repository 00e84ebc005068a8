"""The crank-angle axis every report plot over the engine cycle shares, and periodic closing.

:func:`crank_angle_axis` puts one cycle on the x axis: 0-720 deg in 180-deg steps for a
four-stroke, 0-360 deg in 90-deg steps for a two-stroke, with dotted marks at cylinder 1's top
dead centres (its firing TDC, 0 for an upright cylinder 1; 360 deg later the gas-exchange TDC of a
four-stroke).  :func:`closed`
appends the first sample of a periodic signal after its last one, so a curve over one cycle
(a polar diagram, a history on the 0-720 axis) is drawn without a gap at the cycle's end.
"""

from __future__ import annotations

import numpy as np

__all__ = ["closed", "crank_angle_axis", "cycle_degrees", "cylinder_1_tdc", "one_cycle"]

#: ``gid`` of the TDC marks (vertical lines) and of their labels (texts), for tests.
TDC_GID = "tdc"


def cycle_degrees(angles=None, cycle: str | None = None) -> float:
    """The engine cycle in degrees: 720 for a four-stroke, 360 for a two-stroke.

    `cycle` (``"four-stroke"``, ``"two-stroke"``, as in an engine file or a Dataset's ``cycle``
    attribute) decides when given; otherwise the crank angles [deg] do: a grid reaching beyond
    360 deg is a four-stroke cycle.
    """
    if cycle is not None:
        return 720.0 if str(cycle).startswith("four") else 360.0
    a = np.asarray(angles, dtype=float)
    return 720.0 if a.size and float(np.nanmax(a)) > 360.0 + 1e-9 else 360.0


def cylinder_1_tdc(firing_deg: float, cycle_deg: float):
    """TDC marks [deg] of cylinder 1, which fires at crank angle `firing_deg` [deg]: None (the
    default marks at 0 and 360) for an upright cylinder 1, else its TDCs every 360 deg within
    the cycle (a V or boxer engine's tilted cylinder 1, e.g. 315 and 675 deg for the v8)."""
    f = float(firing_deg) % 360.0
    if min(f, 360.0 - f) < 1e-9:
        return None
    return tuple(np.arange(f, float(cycle_deg) - 1e-9, 360.0))


def crank_angle_axis(ax, cycle_deg: float, *, span=None, tdc=None, label_tdc: bool = True) -> None:
    """Make `ax`'s x axis one engine cycle: limits 0..`cycle_deg`, ticks every 180 deg (720-deg
    cycle) or 90 deg (360-deg cycle), a light grid, and dotted TDC marks.

    `span` ``(low, high)`` [deg] replaces the limits for a history over several cycles (a time
    integration); the ticks stay on multiples of 180 (90) deg, coarsened by doubling to at most
    ten.  `tdc` are the angles to mark [deg] (default: cylinder 1's TDCs, every 360 deg; ``()``
    for none, where angle 0 is no piston's TDC); `label_tdc` writes "TDC" at the top of each mark
    (off for the lower panels of a stack sharing the x axis).
    """
    cycle_deg = float(cycle_deg)
    lo, hi = (0.0, cycle_deg) if span is None else (float(span[0]), float(span[1]))
    step = 180.0 if cycle_deg > 360.0 else 90.0
    while (hi - lo) / step > 10.0:
        step *= 2.0
    ax.set_xlim(lo, hi)
    if hi - lo >= 2.0 * step:  # else (part of a cycle) matplotlib's own ticks
        ax.set_xticks(np.arange(np.ceil(lo / step - 1e-9) * step, hi + 1e-9, step))
    ax.grid(True, lw=0.4, alpha=0.6)
    if tdc is None:
        marks = np.arange(np.ceil(lo / 360.0 - 1e-9) * 360.0, hi + 1e-9, 360.0)
    else:
        marks = np.asarray(tdc, dtype=float)
    trans = ax.get_xaxis_transform()
    for x in marks:
        ax.axvline(x, color="0.35", lw=0.9, ls=":", gid=TDC_GID)
        if label_tdc:
            ha = "left" if x <= lo else ("right" if x >= hi else "center")
            ax.text(
                x + (2.0 if ha == "left" else -2.0 if ha == "right" else 0.0),
                0.98,
                "TDC",
                transform=trans,
                ha=ha,
                va="top",
                fontsize=7,
                color="0.35",
                gid=TDC_GID,
            )


def one_cycle(angles, *values, cycle_deg: float):
    """Crank angles wrapped into one cycle and sorted, with `values` in the same order, closed
    at the cycle's end (:func:`closed`), when `angles` are one periodic cycle (a steady state);
    else the arrays as given, sorted by angle (a time integration's unwrapped angle, over more
    or less than a cycle).  Returns ``(angles, *values, whole_cycle)``, `whole_cycle` telling
    which."""
    a = np.asarray(angles, dtype=float)
    step = float(np.median(np.diff(np.sort(a)))) if a.size > 1 else 0.0
    if a.size > 1 and abs(float(np.ptp(a)) + step - cycle_deg) <= 0.5 * step:
        w = np.mod(a, cycle_deg)
        o = np.argsort(w, kind="stable")
        out = closed(w[o], *(np.asarray(v)[..., o] for v in values), cycle_deg=cycle_deg)
        return (*out, True)
    o = np.argsort(a, kind="stable")
    return (a[o], *(np.asarray(v)[..., o] for v in values), False)


def closed(angles, *values, cycle_deg: float | None = None):
    """`angles` and each of `values` (last axis over the cycle) with the first sample appended
    at the end: angle ``angles[0] + cycle_deg`` (when given), the values' first samples.

    A periodic grid holds one cycle without its end point (0, 2, ..., 718 deg); the curve
    drawn through it stops one step short of the start.  Returns a tuple of arrays.
    """
    a = np.asarray(angles, dtype=float)
    end = a[:1] + cycle_deg if cycle_deg is not None else a[:1]
    out = [np.concatenate([a, end])]
    for v in values:
        v = np.asarray(v)
        out.append(np.concatenate([v, v[..., :1]], axis=-1))
    return tuple(out)
