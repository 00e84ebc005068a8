"""Build a :class:`~.model.CrankTrainModel` from an engine file and a reduced crankshaft.

Reference points are matched by name: ``journal_k`` (main bearing k from the free end),
``pin_k`` (throw k), ``flywheel`` (drive, prescribed speed) and ``nose`` (free end).  The
crankpin reference points must lie at the engine's crank radius and throw angle (crank-fixed
direction ``(sin psi, cos psi)``, :mod:`cranktrain.spec.engine`); a mismatch is an error,
since the firing phasing would silently be wrong.
"""

from __future__ import annotations

import math

import numpy as np

from cranktrain.dynamics.multibody.bearings import OcvirkBearing, RigidSupport, SpringDamperBearing
from cranktrain.dynamics.multibody.bodies import FlexibleBody
from cranktrain.dynamics.multibody.model import CrankTrainModel, Cylinder
from cranktrain.dynamics.multibody.slider_crank import SliderCrank
from cranktrain.errors import SolverError
from cranktrain.spec.engine import Engine


def gas_force_function(
    engine: Engine,
    cylinder,
    omega: float,
    scale: float = 1.0,
    smoothing: float = 0.0,
):
    """``theta -> (p_cyl - p_crankcase) * area`` [N] for one cylinder at speed omega [rad/s].

    The pressure is sampled at 0.1 deg over the cycle and, if ``smoothing`` [rad] > 0,
    convolved periodically with a Hann window of that width (for a measured or idealised trace
    with steps; the engine file's models are smooth: the Wiebe cycle's gas exchange is C²
    and the Gaussian sums are periodic, :mod:`cranktrain.core.wiebe`).  A step would excite
    every elastic mode and make the periodic response non-smooth (Gibbs oscillation in any
    harmonic solution).  Use the same function in rigid comparisons.
    """
    from cranktrain.core.pressure import cylinder_pressure

    area = cylinder.area
    period = engine.cycle_angle
    n = round(math.degrees(period) * 10)
    grid = period * np.arange(n) / n
    p = cylinder_pressure(engine, cylinder.index, omega, grid)
    if smoothing > 0:
        m = max(round(smoothing / period * n), 3)
        win = np.hanning(m + 2)[1:-1]
        win /= win.sum()
        kernel = np.zeros(n)
        kernel[:m] = win
        kernel = np.roll(kernel, -(m // 2))
        p = np.real(np.fft.ifft(np.fft.fft(p) * np.fft.fft(kernel)))
    values = scale * (p - engine.crankcase_pressure) * area
    ext = np.concatenate([values, values[:1]])
    gext = np.concatenate([grid, [period]])

    def gas(theta):
        a = np.mod(np.asarray(theta, dtype=float) - cylinder.firing_angle, period)
        return np.interp(a, gext, ext)

    return gas


def journal_names(body: FlexibleBody) -> list[str]:
    names = [n for n in body.reference_names if n.startswith("journal_")]
    return sorted(names, key=lambda s: int(s.split("_")[1]))


def _per_bearing(value, i: int, n: int, name: str) -> float:
    """One bearing's value from a scalar or a sequence of one value per journal."""
    if value is None:
        raise SolverError(f"ocvirk bearings need {name}")
    if np.ndim(value) == 0:
        return float(value)
    if len(value) != n:
        raise SolverError(f"{name}: {len(value)} values for {n} journals")
    return float(value[i])


def crank_train_model(
    engine: Engine,
    body: FlexibleBody,
    omega: float,
    *,
    bearings: str | list = "rigid",
    radial_stiffness: float = 5e8,
    radial_damping: float = 2e3,
    axial_stiffness: float = 1e8,
    clearance=None,
    viscosity=None,
    width=None,
    journal_radius=None,
    gas: bool = True,
    gas_scale: float = 1.0,
    gas_smoothing: float = 0.0,
    gravity: float = 0.0,
    drive: str = "flywheel",
    free_end: str = "nose",
) -> CrankTrainModel:
    """The engine's crank train at constant speed omega [rad/s].

    Push-rod and pull-rod pistons (opposed-piston engines) are both accepted; the pistons of
    one cylinder share its gas force (:func:`gas_force_function`).

    Parameters
    ----------
    bearings : "rigid", "spring", "ocvirk" or a list of bearing objects
        "rigid": every journal held radially, the first one also axially (thrust bearing);
        "spring": :class:`SpringDamperBearing` with the given stiffness [N/m] and damping
        [N s/m] at every journal, the first one also axially; "ocvirk": short hydrodynamic
        bearings (:class:`OcvirkBearing`) with ``clearance`` (radial) [m], ``viscosity``
        [Pa s], ``width`` [m] and ``journal_radius`` [m] (default: half the engine file's
        ``[crankshaft]`` main-journal diameter), each a value or one per journal; the first
        journal is held axially by ``axial_stiffness``.
    gas : bool
        Apply the engine file's cylinder pressure (False: inertia loads only).
    gas_smoothing : float
        Width [rad] of a pressure smoothing window (:func:`gas_force_function`; 0: none, the
        default).
    """
    from cranktrain.flex.reduction.crankshaft_interfaces import check_crankpins

    check_crankpins(engine, body.reference_names, body.reference_positions)
    cylinders = []
    for cyl in engine.cylinders:
        for pst in cyl.pistons:
            name = f"pin_{pst.throw}"
            cylinders.append(
                Cylinder(
                    slider=SliderCrank.from_piston(pst, cyl.bore),
                    pin=name,
                    gas_force=gas_force_function(engine, cyl, omega, gas_scale, gas_smoothing)
                    if gas
                    else None,
                    name=f"cylinder {cyl.index}" + (f" {pst.name}" if len(cyl.pistons) > 1 else ""),
                )
            )
    if isinstance(bearings, str):
        js = journal_names(body)
        if not js:
            raise SolverError("reduced body has no journal_k reference points")
        if bearings == "rigid":
            brs = [RigidSupport(j, axial=(i == 0)) for i, j in enumerate(js)]
        elif bearings == "spring":
            brs = [
                SpringDamperBearing(
                    j, radial_stiffness, radial_damping, axial_stiffness if i == 0 else 0.0
                )
                for i, j in enumerate(js)
            ]
        elif bearings == "ocvirk":
            n = len(js)
            if journal_radius is None and engine.crankshaft is not None:
                journal_radius = [0.5 * j.diameter for j in engine.crankshaft.journals]
            brs = [
                OcvirkBearing(
                    j,
                    radius=_per_bearing(journal_radius, i, n, "journal_radius"),
                    width=_per_bearing(width, i, n, "width"),
                    clearance=_per_bearing(clearance, i, n, "clearance"),
                    viscosity=_per_bearing(viscosity, i, n, "viscosity"),
                    axial_stiffness=axial_stiffness if i == 0 else 0.0,
                )
                for i, j in enumerate(js)
            ]
        else:
            raise SolverError(f"bearings must be 'rigid', 'spring' or 'ocvirk', got {bearings!r}")
    else:
        brs = list(bearings)
    return CrankTrainModel(
        body=body,
        omega=omega,
        cylinders=tuple(cylinders),
        bearings=tuple(brs),
        drive=drive,
        free_end=free_end if free_end in body.reference_names else None,
        gravity=gravity,
    )


def with_flexible_rods(model: CrankTrainModel, rods) -> CrankTrainModel:
    """The model with reduced flexible rods (:class:`~.flexible_rod.FlexibleRod`).

    Parameters
    ----------
    rods : FlexibleRod or sequence of (FlexibleRod or None)
        One rod for every slider, or one per slider in ``model.cylinders`` order (None keeps
        the rigid rod).  Each rod's chord must equal its slider's rod length; the slider still
        gives the cylinder axis, pin offset, linkage, piston mass and area, the rod its own
        mass and inertia.
    """
    import dataclasses

    from cranktrain.dynamics.multibody.flexible_rod import FlexibleRod

    if isinstance(rods, FlexibleRod):
        rods = [rods] * len(model.cylinders)
    rods = list(rods)
    if len(rods) != len(model.cylinders):
        raise SolverError(f"{len(rods)} flexible rods for {len(model.cylinders)} sliders")
    cyls = tuple(dataclasses.replace(c, rod=r) for c, r in zip(model.cylinders, rods, strict=True))
    return dataclasses.replace(model, cylinders=cyls)


def engine_rod_geometry(engine: Engine, piston, small_end_bore: float | None = None):
    """:class:`~cranktrain.geometry.connecting_rod.ConnectingRodGeometry` of one piston's rod:
    its length from the engine file, the big-end bore from the ``[crankshaft]`` pin diameter of
    its throw, the small-end bore given [m] (default 0.45 x the big-end bore)."""
    from cranktrain.errors import EngineSpecError
    from cranktrain.geometry.connecting_rod import ConnectingRodGeometry

    if engine.crankshaft is None:
        raise EngineSpecError(
            f"{engine.name}: a flexible rod built from the engine file needs the [crankshaft] "
            "pin_diameter (big-end bore); give a reduced rod file instead"
        )
    bore = engine.crankshaft.throws[piston.throw - 1].diameter
    small = 0.45 * bore if small_end_bore is None else small_end_bore
    return ConnectingRodGeometry(piston.rod.length, bore, small)
