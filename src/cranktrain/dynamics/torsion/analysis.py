"""A complete torsional analysis over a speed sweep, as one labelled Dataset.

Input is plain arrays (a model, speeds, the cylinder torques over one cycle or their order
harmonics, the firing angles) so this runs with or without an engine file; ``cranktrain
torsion`` feeds it the harmonics of the rigid crank-train torque
(:func:`~cranktrain.dynamics.torsion.excitation.engine_cylinder_harmonics`, without a rigid
analysis per speed).  Results (see :func:`torsion_analysis`) are the natural frequencies, mode
shapes, critical speeds, phase-vector sums, per-order amplitudes of every angle, link torque,
shear stress and damper power, and their synthesis over the cycle.

Memory: the per-order results are kept (they are results); the synthesis over the cycle is
formed a block of speeds at a time and only its peaks, ranges and the free-end twist are kept,
so a sweep costs about 30 kB per speed (24 orders, 7 inertias, 720 angles) instead of the
synthesised angles and torques of every inertia and link at every speed.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from cranktrain.dynamics.torsion.campbell import campbell_dataset
from cranktrain.dynamics.torsion.excitation import (
    engine_cylinder_harmonics,
    major_orders,
    node_excitation,
    order_harmonics,
    phase_vector_sum,
)
from cranktrain.dynamics.torsion.forced import (
    absolute_dissipated_power,
    forced_response,
    link_dissipated_power,
    link_torque,
    resonance_peaks,
    synthesise,
)
from cranktrain.dynamics.torsion.model import TorsionModel
from cranktrain.dynamics.torsion.modes import modal_damping_ratios, mode_nodes, normal_modes

__all__ = [
    "default_orders",
    "engine_torsion_analysis",
    "engine_torsion_model",
    "harmonic_torsion_analysis",
    "torsion_analysis",
]

MAX_PEAKS = 4

#: Synthesised samples (speeds x inertias and links x crank angles) formed at once (16 MB).
_SYNTHESIS_ENTRIES = 2_000_000


def default_orders(max_order: float, cycle_angle: float) -> np.ndarray:
    """All orders from the lowest harmonic of the cycle (0.5 four-stroke, 1 two-stroke) to `max_order`."""
    base = 2 * np.pi / cycle_angle
    return base * np.arange(1, int(np.floor(max_order / base + 1e-9)) + 1)


def _amp_phase(name: str, dims, values, units: str, long_name: str) -> dict:
    return {
        f"{name}_amplitude": (
            dims,
            np.abs(values),
            {"units": units, "long_name": f"{long_name}, amplitude"},
        ),
        f"{name}_phase": (
            dims,
            np.angle(values),
            {
                "units": "rad",
                "long_name": f"{long_name}, phase (x = amplitude cos(q theta + phase))",
            },
        ),
    }


def torsion_analysis(
    model: TorsionModel,
    speeds,
    cylinder_torque,
    crank_angle,
    firing_angles,
    *,
    cycle_angle: float = 4 * np.pi,
    orders=None,
    max_order: float = 12.0,
    synthesis_points: int = 720,
    cylinder_nodes=None,
    reference: str | None = None,
    inertia_fluctuation=None,
) -> xr.Dataset:
    """Natural frequencies, critical speeds and forced response over a speed sweep.

    Parameters
    ----------
    model : TorsionModel
        With ``model.excited`` naming the inertia of each cylinder (or give `cylinder_nodes`).
    speeds : array (speed,)
        Crank speeds [rad/s].
    cylinder_torque : array (speed, cylinder, N) or (cylinder, N)
        Torque of each cylinder on the crankshaft over one cycle [N m] vs the common crank angle
        (θ = 0: throw 1 at top), gas + reciprocating inertia.
    crank_angle : array (N,)
        Crank angle of the samples [rad], uniform over one cycle.
    firing_angles : array (cylinder,)
        Firing TDC angle of each cylinder [rad] (for the phase-vector sums and major orders).
    cycle_angle : float
        4π four-stroke, 2π two-stroke [rad].
    orders : array, optional
        Engine orders analysed (default: all harmonics of the cycle up to `max_order`).
    synthesis_points : int
        Crank-angle samples over one cycle for the synthesised response.
    cylinder_nodes : sequence (cylinder,) of inertia indices, optional
    reference : str, optional
        Inertia against which twist is measured (default: the largest inertia, the flywheel).
        ``angle_*`` variables are absolute vibratory angles (they include the rigid-body speed
        irregularity of a free crank train); ``twist_*`` are angles relative to `reference`.
    inertia_fluctuation : mapping inertia index -> (p, G_p), optional
        Angle-dependent part of the inertias (reciprocating masses): the forced response is then
        that of the linearised periodic system (:mod:`.variable_inertia`); natural frequencies,
        modes and critical speeds stay those of the mean model.

    Returns
    -------
    xarray.Dataset over ``speed``, ``order``, ``mass`` (every inertia), ``link``, ``mode``,
    ``cylinder``, ``crank_angle`` and ``peak``.
    """
    speeds = np.atleast_1d(np.asarray(speeds, float))
    orders = default_orders(max_order, cycle_angle) if orders is None else np.asarray(orders, float)
    torque = np.asarray(cylinder_torque, float)
    harm = order_harmonics(torque, crank_angle, orders, cycle=cycle_angle)  # (S, C, O)
    if torque.ndim == 2:
        harm = np.broadcast_to(harm, (speeds.size, *harm.shape))
    return harmonic_torsion_analysis(
        model,
        speeds,
        orders,
        harm,
        firing_angles,
        cycle_angle=cycle_angle,
        synthesis_points=synthesis_points,
        cylinder_nodes=cylinder_nodes,
        reference=reference,
        inertia_fluctuation=inertia_fluctuation,
    )


def harmonic_torsion_analysis(
    model: TorsionModel,
    speeds,
    orders,
    cylinder_harmonics,
    firing_angles,
    *,
    cycle_angle: float = 4 * np.pi,
    synthesis_points: int = 720,
    cylinder_nodes=None,
    reference: str | None = None,
    inertia_fluctuation=None,
) -> xr.Dataset:
    """:func:`torsion_analysis` from the order harmonics of the cylinder torques.

    Parameters
    ----------
    model, speeds, firing_angles, cycle_angle, synthesis_points, cylinder_nodes, reference,
    inertia_fluctuation
        As :func:`torsion_analysis`.
    orders : array (order,)
        Engine orders of the harmonics, multiples of 2π / `cycle_angle`.
    cylinder_harmonics : complex array (speed, cylinder, order)
        :math:`T_{c,q}` [N m] (:func:`.excitation.order_harmonics` convention).

    Returns
    -------
    xarray.Dataset
        As :func:`torsion_analysis`.
    """
    speeds = np.atleast_1d(np.asarray(speeds, float))
    orders = np.atleast_1d(np.asarray(orders, float))
    harm = np.asarray(cylinder_harmonics, complex)
    if harm.shape[0] != speeds.size or harm.shape[-1] != orders.size:
        raise ValueError(
            f"cylinder_harmonics: expected (speed={speeds.size}, cylinder, order={orders.size}), "
            f"got {harm.shape}"
        )
    n_cyl = harm.shape[1]
    firing = np.asarray(firing_angles, float)
    if cylinder_nodes is None:
        by_cyl = {c: model.index(name) for name, c in model.excited.items()}
        if sorted(by_cyl) != list(range(n_cyl)):
            raise ValueError(
                f"model.excited must give an inertia for each of the {n_cyl} cylinders, got {model.excited}"
            )
        cylinder_nodes = [by_cyl[c] for c in range(n_cyl)]
    cyl_nodes = list(cylinder_nodes)

    excitation = node_excitation(harm, model.n_dof, cyl_nodes)  # (S, O, n)
    if inertia_fluctuation:
        from cranktrain.dynamics.torsion.variable_inertia import variable_inertia_response

        x = variable_inertia_response(model, speeds, orders, excitation, inertia_fluctuation)
    else:
        x = forced_response(model, speeds, orders, excitation)  # (S, O, n)
    omega = speeds[:, None] * orders[None, :]
    ref = int(np.argmax(model.inertia)) if reference is None else model.index(reference)
    twist = x - x[..., ref : ref + 1]

    modes = normal_modes(model)
    elastic = modes.elastic()
    n_modes = modes.omega.size
    zeta = modal_damping_ratios(model, modes)

    camp = campbell_dataset(np.where(elastic, modes.omega, 0.0), orders, speeds)
    pvs = phase_vector_sum(modes.shapes[cyl_nodes].T, firing, orders)  # (mode, O)
    weight = np.sum(np.abs(modes.shapes[cyl_nodes]), axis=0)[:, None]
    rel_pvs = np.abs(pvs) / np.where(weight > 0, weight, 1.0)

    t_link = link_torque(model, x)  # (S, O, m)
    with np.errstate(invalid="ignore", divide="ignore"):
        stress = t_link / model.polar_modulus
    p_link = link_dissipated_power(model, x, omega)  # (S, O, m)
    p_abs = absolute_dissipated_power(model, x, omega)  # (S, O)

    theta = np.linspace(0.0, cycle_angle, synthesis_points, endpoint=False)
    free = 0
    synth = _synthesis_summary(model, twist, t_link, orders, theta, free)

    # resonance peaks of the free-end (first inertia) angle, per order and synthesised
    peaks_s = np.full((orders.size + 1, MAX_PEAKS), np.nan)
    peaks_a = np.full((orders.size + 1, MAX_PEAKS), np.nan)
    curves = [np.abs(twist[:, iq, free]) for iq in range(orders.size)]
    curves.append(synth["twist_peak"][:, free])
    for iq, curve in enumerate(curves):
        found = sorted(resonance_peaks(speeds, curve, min_prominence=0.05), key=lambda p: -p[1])[
            :MAX_PEAKS
        ]
        found.sort()
        for k, (s, a) in enumerate(found):
            peaks_s[iq, k], peaks_a[iq, k] = s, a

    nodes = np.full((n_modes, model.n_dof), np.nan)
    for i in range(n_modes):
        for k, (link, frac) in enumerate(mode_nodes(model, modes.shapes[:, i])[: model.n_dof]):
            nodes[i, k] = link + frac

    data = {
        "natural_frequency": (
            ("mode",),
            np.where(elastic, modes.frequency, 0.0),
            {"units": "Hz", "long_name": "undamped natural frequency"},
        ),
        "damping_ratio": (
            ("mode",),
            zeta,
            {
                "units": "1",
                "long_name": "modal damping ratio (viscous + hysteretic, energy estimate at the natural frequency)",
            },
        ),
        "mode_shape": (
            ("mass", "mode"),
            modes.shapes,
            {"units": "1", "long_name": "mode shape, largest amplitude 1"},
        ),
        "mode_node": (
            ("mode", "node"),
            nodes,
            {
                "units": "1",
                "long_name": "vibration nodes as link index + fraction along the link (NaN: none)",
            },
        ),
        "critical_speed": camp["critical_speed"].variable,
        "phase_vector_sum": (
            ("mode", "order"),
            rel_pvs,
            {
                "units": "1",
                "long_name": "|sum of mode amplitude x firing phase vectors| / sum of |amplitudes| at the cylinders",
            },
        ),
        "major_order": (
            ("order",),
            major_orders(firing, orders),
            {"units": "1", "long_name": "all cylinders' phase vectors coincide"},
        ),
        **_amp_phase(
            "cylinder_excitation",
            ("speed", "cylinder", "order"),
            harm,
            "N m",
            "order harmonic of the cylinder torque",
        ),
        **_amp_phase(
            "angle", ("speed", "order", "mass"), x, "rad", "absolute vibratory angle of the inertia"
        ),
        **_amp_phase(
            "twist",
            ("speed", "order", "mass"),
            twist,
            "rad",
            f"vibratory twist angle of the inertia relative to {model.names[ref]}",
        ),
        **_amp_phase(
            "link_torque",
            ("speed", "order", "link"),
            t_link,
            "N m",
            "vibratory elastic torque in the link",
        ),
        "shear_stress_amplitude": (
            ("speed", "order", "link"),
            np.abs(stress),
            {
                "units": "Pa",
                "long_name": "vibratory shear stress T / W_p, amplitude (NaN: no diameter)",
            },
        ),
        "link_power": (
            ("speed", "order", "link"),
            p_link,
            {"units": "W", "long_name": "mean power dissipated in the link (viscous + hysteretic)"},
        ),
        "absolute_damping_power": (
            ("speed", "order"),
            p_abs,
            {"units": "W", "long_name": "mean power dissipated by absolute and modal damping"},
        ),
        "twist_synthesis_peak": (
            ("speed", "mass"),
            synth["twist_peak"],
            {
                "units": "rad",
                "long_name": "largest |twist angle| over the cycle, all orders together",
            },
        ),
        "twist_synthesis_range": (
            ("speed", "mass"),
            synth["twist_range"],
            {
                "units": "rad",
                "long_name": "half peak-to-peak twist angle over the cycle, all orders",
            },
        ),
        "link_torque_synthesis_peak": (
            ("speed", "link"),
            synth["torque_peak"],
            {
                "units": "N m",
                "long_name": "largest |vibratory link torque| over the cycle, all orders",
            },
        ),
        "shear_stress_synthesis_peak": (
            ("speed", "link"),
            synth["stress_peak"],
            {
                "units": "Pa",
                "long_name": "largest |vibratory shear stress| over the cycle, all orders",
            },
        ),
        "free_end_twist": (
            ("speed", "crank_angle"),
            synth["free_end_twist"],
            {
                "units": "rad",
                "long_name": f"synthesised twist of {model.names[free]} relative to {model.names[ref]}",
            },
        ),
        "resonance_speed": (
            ("peak_order", "peak"),
            peaks_s,
            {
                "units": "rad/s",
                "long_name": "speed of a resonance peak of the free-end twist (NaN: none)",
            },
        ),
        "resonance_amplitude": (
            ("peak_order", "peak"),
            peaks_a,
            {"units": "rad", "long_name": "free-end twist amplitude at the peak"},
        ),
    }
    coords = {
        "speed": ("speed", speeds, {"units": "rad/s", "long_name": "crank speed"}),
        "speed_rpm": ("speed", speeds * 30 / np.pi, {"units": "rpm", "long_name": "crank speed"}),
        "order": ("order", orders, {"units": "1", "long_name": "engine order"}),
        "mass": ("mass", list(model.names), {"long_name": "inertia of the torsional model"}),
        "link": (
            "link",
            list(model.link_names),
            {"long_name": "elastic link (shaft section, damper element)"},
        ),
        "mode": (
            "mode",
            np.arange(1, n_modes + 1),
            {"units": "1", "long_name": "mode number (rigid-body modes have frequency 0)"},
        ),
        "cylinder": (
            "cylinder",
            np.arange(1, n_cyl + 1),
            {"units": "1", "long_name": "cylinder number"},
        ),
        "crank_angle": (
            "crank_angle",
            np.degrees(theta),
            {
                "units": "deg",
                "long_name": "crank angle of throw 1 from top (0 = cylinder 1 firing TDC when upright)",
            },
        ),
        "peak_order": (
            "peak_order",
            np.append(orders, np.nan),
            {"units": "1", "long_name": "engine order of the curve (NaN: synthesis of all orders)"},
        ),
        "peak": (
            "peak",
            np.arange(1, MAX_PEAKS + 1),
            {"units": "1", "long_name": "peak number, by speed"},
        ),
        "node": ("node", np.arange(1, model.n_dof + 1), {"units": "1", "long_name": "node number"}),
    }
    order_along = model.replace(  # topology only
        modal_damping=None, coupling_stiffness=None, coupling_mass=None
    ).chain_order()
    position = np.full(model.n_dof, np.nan)
    if order_along is not None:
        position[order_along] = np.arange(model.n_dof)
    coords["chain_position"] = (
        "mass",
        position,
        {"units": "1", "long_name": "position along the chain from the free end (NaN: branched)"},
    )
    ds = xr.Dataset(data, coords=coords)
    ds.attrs["title"] = "cranktrain torsional vibration analysis"
    ds.attrs["twist_reference"] = model.names[ref]
    ds.attrs["sign_convention"] = (
        "x(theta) = sum_q amplitude_q cos(q theta + phase_q), theta crank angle [rad]"
    )
    return ds


def _synthesis_summary(model, twist, t_link, orders, theta, free: int) -> dict[str, np.ndarray]:
    """Peaks and ranges over the cycle of the synthesised twists and link torques, and the
    synthesised twist of inertia `free`, formed a block of speeds at a time."""
    n_s, n_t = twist.shape[0], theta.size
    n, m = twist.shape[-1], t_link.shape[-1]
    out = {
        "twist_peak": np.empty((n_s, n)),
        "twist_range": np.empty((n_s, n)),
        "torque_peak": np.empty((n_s, m)),
        "stress_peak": np.empty((n_s, m)),
        "free_end_twist": np.empty((n_s, n_t)),
    }
    step = max(1, _SYNTHESIS_ENTRIES // ((n + m) * n_t))
    for start in range(0, n_s, step):
        sl = slice(start, start + step)
        angle = synthesise(twist[sl], orders, theta)  # (s, n, N) twist relative to the reference
        torque = synthesise(t_link[sl], orders, theta)  # (s, m, N)
        with np.errstate(invalid="ignore", divide="ignore"):
            stress = torque / model.polar_modulus[:, None]
        out["twist_peak"][sl] = np.max(np.abs(angle), axis=-1)
        out["twist_range"][sl] = np.ptp(angle, axis=-1) / 2
        out["torque_peak"][sl] = np.max(np.abs(torque), axis=-1)
        out["stress_peak"][sl] = np.max(np.abs(stress), axis=-1)
        out["free_end_twist"][sl] = angle[:, free, :]
    return out


def engine_torsion_model(engine, reduced_body=None) -> TorsionModel:
    """The lumped model of an engine file's ``[torsion]`` section: with the user's shaft
    stiffnesses, or, when `reduced_body` is given, with the crankshaft condensed from it
    (:func:`.crankshaft.model_with_reduced_crankshaft`).

    Raises
    ------
    EngineSpecError
        No ``[torsion]`` section, ``crankshaft = "reduced"`` without a reduced body, or a
        cylinder that no mass carries.
    """
    from cranktrain.dynamics.torsion.spec_model import model_from_spec
    from cranktrain.errors import EngineSpecError

    spec = engine.section("torsion")
    if spec is None:
        raise EngineSpecError(
            f"{engine.name}: no [torsion] section (masses and shaft stiffnesses are needed; see docs/torsion.md)"
        )
    if reduced_body is not None:
        from cranktrain.dynamics.torsion.crankshaft import model_with_reduced_crankshaft

        model = model_with_reduced_crankshaft(spec, engine, reduced_body)
    elif spec.crankshaft == "reduced":
        raise EngineSpecError(
            "torsion.crankshaft: 'reduced' needs the reduced crankshaft: give --rbody FILE "
            "(cranktrain torsion) or run the pipeline (cranktrain run), which builds it"
        )
    else:
        model = model_from_spec(spec)
    missing = sorted(set(range(len(engine.cylinders))) - set(model.excited.values()))
    if missing:
        raise EngineSpecError(
            f"torsion.mass: no mass carries cylinder(s) {', '.join(str(c + 1) for c in missing)} (set `cylinder = N`)"
        )
    return model


def engine_torsion_analysis(
    engine,
    speeds,
    resolution: float = 1.0,
    *,
    max_order: float | None = None,
    reduced_body=None,
    reciprocating_inertia: str | None = None,
    misfire: int | None = None,
    model: TorsionModel | None = None,
) -> xr.Dataset:
    """:func:`torsion_analysis` of an engine file's ``[torsion]`` model, excited by the cylinder
    torques of the rigid crank-train analysis at every speed (their order harmonics from
    :func:`.excitation.engine_cylinder_harmonics`: the rigid analysis at the pressure's
    operating points only, equal to a rigid analysis at every speed to round-off).

    Parameters
    ----------
    engine : cranktrain.spec.Engine
        With a ``[torsion]`` section.
    speeds : array_like
        Crank speeds [rad/s].
    resolution : float
        Crank-angle step of the rigid analysis and of the synthesis [deg].
    max_order : float, optional
        Highest engine order (default: the section's ``max_order``).
    reduced_body : ReducedBody, optional
        Reduced crankshaft whose condensed stiffness and inertia replace the user's crankshaft
        shafts and throws (required when the section says ``crankshaft = "reduced"``; used
        whenever given).
    reciprocating_inertia : {"mean", "variable"}, optional
        Default: the section's ``reciprocating_inertia``.  "variable" adds the angle-dependent
        part of every piston's inertia (:mod:`.variable_inertia`).
    misfire : int, optional
        Cylinder number (1-based) that misfires: its gas torque is that of its motored
        pressure (:func:`.excitation.engine_cylinder_harmonics`).
    model : TorsionModel, optional
        ``engine_torsion_model(engine, reduced_body)`` when the caller has built it already.
    """
    import math

    spec = engine.section("torsion")
    if model is None:
        model = engine_torsion_model(engine, reduced_body)
    recip = spec.reciprocating_inertia if reciprocating_inertia is None else reciprocating_inertia
    fluctuation = None
    if recip == "variable":
        from cranktrain.dynamics.torsion.variable_inertia import engine_inertia_fluctuation

        by_cyl = {c: model.index(name) for name, c in model.excited.items()}
        fluctuation = engine_inertia_fluctuation(engine, by_cyl)
    elif recip != "mean":
        raise ValueError(f"reciprocating_inertia must be 'mean' or 'variable', got {recip!r}")
    speeds = np.asarray(sorted(np.atleast_1d(np.asarray(speeds, float))))
    max_order = spec.max_order if max_order is None else max_order
    orders = default_orders(max_order, engine.cycle_angle)
    harm = engine_cylinder_harmonics(engine, speeds, orders, resolution, misfire=misfire)
    ds = harmonic_torsion_analysis(
        model,
        speeds,
        orders,
        harm,
        [c.firing_angle for c in engine.cylinders],
        cycle_angle=engine.cycle_angle,
        synthesis_points=round(math.degrees(engine.cycle_angle) / resolution),
        inertia_fluctuation=fluctuation,
    )
    ds.attrs["engine"] = engine.name
    ds.attrs["crankshaft_stiffness"] = "reduced body" if reduced_body is not None else "user values"
    ds.attrs["reciprocating_inertia"] = recip
    ds.attrs["misfire_cylinder"] = 0 if misfire is None else int(misfire)
    return ds
