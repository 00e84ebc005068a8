"""Fatigue safety factor on the fillets, at every speed of the durability sweep: a developed
view of each fillet for the report, interactive with a speed slider and static at the critical
speed for print.

The developed view
------------------
Every fillet is a ring around a pin or journal axis (parallel to the crankshaft axis ``z``),
so a fillet node is placed by two numbers an engineer reads directly:

* **angle around the fillet** [deg], measured about the axis of its own pin or journal in the
  sense of the throw angle ψ (from ``+y`` towards ``+x`` of the crank frame at θ = 0,
  :mod:`cranktrain.spec.crankshaft`).  For a crankpin fillet (``fillet_pin_k``) it starts
  at the side away from the crank axis: **0° is the outer side of the pin, 180° the side
  facing the crank axis** (where bending puts the pin fillet's hot spot).  For a journal
  fillet (``fillet_journal_j``) it starts at ``+y``, the direction of a throw with ψ = 0;
* **axial position** ``z`` [mm] along the crankshaft, from the nose.

The fillets of the crankshaft then lie in separate bands of ``z`` (a pin fillet and the
journal fillet next to it are a web thickness apart), all in one plot.  Colour is the safety
factor clipped at :func:`cranktrain.report.durability_vtu.safety_clip` (three times the
required one: the colour map resolves the critical region, as in ``safety_factor.vtu``); hover
gives the unclipped value, the node and the fillet.  Nodes of degenerate elements
(``fillet_spurious``, set aside from the minimum) are drawn as crosses, the critical node of
each speed as a star.
"""

from __future__ import annotations

import numpy as np

from cranktrain.report.durability_vtu import CLIP_FACTOR, safety_clip
from cranktrain.report.interactive import _go, _layout

__all__ = ["developed_coordinates", "fillet_contour", "fillet_contour_png"]

#: Low safety factors red, high ones blue (plotly's and matplotlib's name of the same map).
COLOUR_MAP = "RdYlBu"


def developed_coordinates(ds, crankshaft) -> tuple[np.ndarray, np.ndarray]:
    """Angle around its fillet [deg, 0-360] and axial position [mm] of every fillet node of the
    durability sweep `ds` (``x``, ``y``, ``z`` [m] and ``fillet`` of ``durability.nc``) on the
    `crankshaft` (:class:`~cranktrain.spec.crankshaft.CrankshaftGeometry` the mesh was built
    from).  See the module docstring for the convention."""
    x, y, z = (np.asarray(ds[a].values, dtype=float) for a in "xyz")
    labels = np.asarray(ds["fillet"].values, dtype=str)
    cx, cy, start = np.zeros_like(x), np.zeros_like(x), np.zeros_like(x)
    for t in crankshaft.throws:
        on = labels == f"fillet_pin_{t.index + 1}"
        cx[on], cy[on] = t.center
        start[on] = t.throw_angle
    angle = np.degrees(np.arctan2(x - cx, y - cy) - start) % 360.0
    return angle, 1e3 * z


def fillet_rings(ds, crankshaft, axial: np.ndarray) -> list[tuple[str, float]]:
    """(label, axial position [mm]) of every fillet ring for the axis ticks: the nodes of a
    fillet node set at either end of its pin or journal (two webs; one at the nose and flange
    journals) are a ring each, placed at the median of their `axial` positions."""
    labels = np.asarray(ds["fillet"].values, dtype=str)
    ends = {f"fillet_pin_{t.index + 1}": (t.z_start, t.z_end) for t in crankshaft.throws}
    ends |= {f"fillet_journal_{j.index + 1}": (j.z_start, j.z_end) for j in crankshaft.journals}
    out = []
    for name in _fillet_names(ds):
        z = axial[labels == name]
        a, b = (1e3 * v for v in ends.get(name, (-np.inf, -np.inf)))
        front = np.abs(z - a) <= np.abs(z - b)
        for side in (front, ~front):
            if side.any():
                out.append((name.removeprefix("fillet_"), float(np.median(z[side]))))
    return sorted(out, key=lambda r: r[1])


def _fillet_names(ds) -> list[str]:
    return sorted(set(np.asarray(ds["fillet"].values, dtype=str).tolist()) - {""})


def _shown(sf: np.ndarray, clip: float) -> np.ndarray:
    """The colour of each node: the safety factor clipped at `clip` (no damaging cycle, an
    infinite safety factor: the clip value)."""
    return np.minimum(np.where(np.isfinite(sf), sf, clip), clip).astype(np.float32)


def _hover_value(sf: np.ndarray) -> np.ndarray:
    """The safety factor for the hover text; -1 where no cycle damages (JSON has no inf)."""
    return np.where(np.isfinite(sf), sf, -1.0).astype(np.float32)


def _clip_text(clip: float, required: float | None) -> str:
    of = f"required {required:g}" if required else "the sweep's minimum"
    return f"safety factor, clipped at {clip:.2f} ({CLIP_FACTOR:g}x {of})"


def _rpm(ds) -> np.ndarray:
    return np.asarray(ds["speed_rpm"].values, dtype=float)


def fillet_contour(ds, crankshaft, required: float | None = None):
    """Interactive developed view of the fillets' safety factor with a speed slider: one
    plotly frame per sweep speed (in increasing speed), one trace per fillet node set (the
    legend toggles fillets) plus the speed's critical node; the slider starts at the critical
    speed.  Frame ``k``'s trace ``i`` colours are ``fillet_safety_factor`` of the nodes of
    fillet ``i`` at speed ``k``, clipped (:func:`_shown`); its ``customdata`` holds the
    unclipped value (-1: no damaging cycle) and the mesh node."""
    from cranktrain.durability.verdict import critical_speed_index

    go = _go()
    angle, axial = developed_coordinates(ds, crankshaft)
    clip = safety_clip(ds)
    labels = np.asarray(ds["fillet"].values, dtype=str)
    nodes = np.asarray(ds["fillet_node"].values, dtype=np.int64)
    spurious = (
        np.asarray(ds["fillet_spurious"].values, dtype=bool)
        if "fillet_spurious" in ds.coords
        else np.zeros(nodes.size, bool)
    )
    names = _fillet_names(ds)
    members = [np.nonzero(labels == n)[0] for n in names]
    rpm = _rpm(ds)
    order = np.argsort(rpm, kind="stable")
    start = int(np.nonzero(order == critical_speed_index(ds))[0][0])

    def colours(k: int) -> list:
        """Trace updates of speed `k`: the fillets' colours and hover values, the star."""
        sf = np.asarray(ds["fillet_safety_factor"].values[k], dtype=float)
        out = [
            go.Scatter(
                marker={"color": _shown(sf[rows], clip)},
                customdata=np.stack(
                    [_hover_value(sf[rows]), nodes[rows].astype(np.float32)], axis=1
                ),
            )
            for rows in members
        ]
        critical = np.nonzero(nodes == int(ds["critical_node"].values[k]))[0]
        out.append(
            go.Scatter(
                x=angle[critical],
                y=axial[critical],
                hovertemplate="critical node, safety factor "
                f"{float(ds['min_safety_factor'][k]):.3f}<extra></extra>",
            )
        )
        return out

    first = colours(int(order[start]))
    fig = go.Figure()
    for name, rows, update in zip(names, members, first, strict=False):
        fig.add_trace(
            go.Scatter(
                x=angle[rows].astype(np.float32),
                y=axial[rows].astype(np.float32),
                customdata=update.customdata,
                mode="markers",
                name=name.removeprefix("fillet_"),
                marker={
                    "color": update.marker.color,
                    "coloraxis": "coloraxis",
                    "size": 5,
                    "symbol": np.where(spurious[rows], "x-thin-open", "circle").tolist(),
                },
                hovertemplate=f"{name}<br>node %{{customdata[1]:.0f}}<br>angle %{{x:.1f}}°"
                "<br>z %{y:.1f} mm<br>safety factor %{customdata[0]:.3f}<extra></extra>",
            )
        )
    star = first[-1]
    fig.add_trace(
        go.Scatter(
            x=star.x,
            y=star.y,
            mode="markers",
            name="critical node",
            marker={"symbol": "star", "size": 14, "color": "black"},
            hovertemplate=star.hovertemplate,
        )
    )
    every = list(range(len(names) + 1))
    fig.frames = [
        go.Frame(data=colours(int(k)), traces=every, name=f"{rpm[k]:.0f} rpm") for k in order
    ]
    frames = fig.frames
    steps = [
        {
            "label": f.name,
            "method": "animate",
            "args": [
                [f.name],
                {
                    "mode": "immediate",
                    "frame": {"duration": 0, "redraw": True},
                    "transition": {"duration": 0},
                },
            ],
        }
        for f in frames
    ]
    bar = _clip_text(clip, required)
    _layout(
        fig,
        "Fatigue safety factor on the fillets (developed view)",
        "angle around the fillet [deg] (pins: 0 outer side, 180 towards the crank axis)",
        "fillet ring, axial position z [mm]",
        width=760,
        height=640,
        coloraxis={
            "colorscale": COLOUR_MAP,
            "cmin": float(np.nanmin(ds["min_safety_factor"].values)),
            "cmax": clip,
            "colorbar": {"title": {"text": bar, "side": "right"}},
        },
        sliders=[
            {
                "active": start,
                "currentvalue": {"prefix": "speed: "},
                "pad": {"t": 50},
                "steps": steps,
            }
        ],
    )
    fig.update_layout(
        legend={"orientation": "h", "x": 0, "y": 1.0, "yanchor": "bottom"},
        margin={"t": 90},
        title={"y": 0.97},
    )
    fig.update_xaxes(range=[0, 360], tickvals=list(range(0, 361, 45)))
    rings = fillet_rings(ds, crankshaft, axial)
    fig.update_yaxes(
        tickvals=[z for _, z in rings], ticktext=[f"{n}  {round(z)}" for n, z in rings]
    )
    return fig


def fillet_contour_png(ds, crankshaft, k: int, required: float | None = None):
    """The developed view of :func:`fillet_contour` at speed number `k` of `ds` (the critical
    speed in the report), for print: a matplotlib figure."""
    from matplotlib.figure import Figure as MplFigure

    angle, axial = developed_coordinates(ds, crankshaft)
    clip = safety_clip(ds)
    sf = np.asarray(ds["fillet_safety_factor"].values[k], dtype=float)
    spurious = (
        np.asarray(ds["fillet_spurious"].values, dtype=bool)
        if "fillet_spurious" in ds.coords
        else np.zeros(sf.size, bool)
    )
    lowest = float(np.nanmin(ds["min_safety_factor"].values))
    fig = MplFigure(figsize=(6.8, 5.4), layout="constrained")
    ax = fig.subplots()
    shown = _shown(sf, clip)
    art = ax.scatter(
        angle[~spurious],
        axial[~spurious],
        c=shown[~spurious],
        s=6,
        cmap=COLOUR_MAP,
        vmin=lowest,
        vmax=clip,
    )
    ax.scatter(
        angle[spurious],
        axial[spurious],
        c=shown[spurious],
        s=12,
        marker="x",
        cmap=COLOUR_MAP,
        vmin=lowest,
        vmax=clip,
        linewidths=0.6,
    )
    crit = np.nonzero(ds["fillet_node"].values == int(ds["critical_node"].values[k]))[0]
    ax.scatter(angle[crit], axial[crit], marker="*", s=120, color="k", label="critical node")
    rings = fillet_rings(ds, crankshaft, axial)
    ax.set_yticks([z for _, z in rings], [f"{n}  {round(z)}" for n, z in rings], fontsize=7)
    ax.set_xlim(0, 360)
    ax.set_xticks(range(0, 361, 45))
    ax.set_xlabel("angle around the fillet [deg] (pins: 0 outer side, 180 towards the axis)")
    ax.set_ylabel("fillet ring, axial position z [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    bar = _clip_text(clip, required)
    fig.colorbar(art, ax=ax, label=bar, pad=0.08)
    ax.set_title(
        f"Safety factor on the fillets at {_rpm(ds)[k]:.0f} rpm "
        f"(minimum {float(ds['min_safety_factor'][k]):.3f})",
        fontsize=10,
    )
    return fig
