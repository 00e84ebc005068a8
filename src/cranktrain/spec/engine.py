"""The engine definition: frozen dataclasses in SI units, made by :func:`cranktrain.spec.load_engine`.

Conventions (see ``docs/engine-file.md``):

* The crankshaft turns at ``omega > 0`` about the block ``z`` axis (from the free end/nose
  towards the flywheel).  ``y`` points up along an upright cylinder, ``x = y × z``.
* Crank angle ``theta`` [rad] is the angle of throw 1 from ``+y``, positive in the direction of
  rotation; ``theta = 0`` is cylinder 1's firing top dead centre (TDC) when cylinder 1 is
  upright; a tilted cylinder 1 (V, boxer) fires at its TDC ``theta = psi_1 + gamma_1``
  (``Cylinder.firing_angle`` is always the crank angle of the cylinder's firing TDC).
* A throw's ``throw_angle`` ``psi`` is the crank angle at which that throw points along ``+y``
  (its lag behind throw 1).  A cylinder's ``axis_angle`` ``gamma`` tilts its axis from ``+y`` in
  the direction of rotation (V and boxer layouts).  The piston's local crank angle is
  ``phi = theta - psi - gamma``; the piston is at TDC when ``phi = 0`` (zero pin offset).
* Piston-pin offset ``pin_offset`` is measured perpendicular to the cylinder axis, positive
  towards the side the crankpin moves to just after TDC.
* Piston position is measured from TDC, positive down the bore (towards the crank).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

LAYOUTS = ("inline", "v", "boxer", "opposed-piston")
CYCLES = ("four-stroke", "two-stroke")


@dataclass(frozen=True)
class Material:
    """Material data [SI]: density [kg/m³], moduli and strengths [Pa]."""

    name: str
    density: float
    youngs_modulus: float | None = None
    poisson_ratio: float | None = None
    yield_strength: float | None = None
    tensile_strength: float | None = None
    fatigue_limit: float | None = None  # fully reversed bending endurance limit [Pa], if known

    @property
    def shear_modulus(self) -> float | None:
        if self.youngs_modulus is None or self.poisson_ratio is None:
            return None
        return self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))


@dataclass(frozen=True)
class Rod:
    """Connecting rod: length between bore centres [m], mass [kg], centre of gravity measured
    from the big-end centre towards the small end [m], moment of inertia about the CG [kg m²]."""

    length: float
    mass: float
    cg_from_big_end: float
    inertia: float

    @property
    def small_end_mass(self) -> float:
        """Two-mass equivalent (static): share of rod mass at the small end [kg]."""
        return self.mass * self.cg_from_big_end / self.length

    @property
    def big_end_mass(self) -> float:
        """Two-mass equivalent (static): share of rod mass at the big end [kg]."""
        return self.mass - self.small_end_mass


@dataclass(frozen=True)
class Piston:
    """One slider-crank: a piston on its throw.  Lengths [m], angles [rad], masses [kg].

    ``piston_mass``, ``pin_mass`` and ``ring_mass`` are the piston group; ``rotating_mass`` is
    the unbalanced mass of the throw (crankpin and webs) referred to the crank radius [kg];
    ``axis_angle`` tilts this piston's line of motion from ``+y`` in the direction of rotation
    (π for the second, opposed piston of an opposed-piston cylinder).
    """

    crank_radius: float
    rod: Rod
    throw: int
    throw_angle: float
    axis_angle: float = 0.0
    pin_offset: float = 0.0
    piston_mass: float = 0.0
    pin_mass: float = 0.0
    ring_mass: float = 0.0
    rotating_mass: float = 0.0
    name: str = "piston"
    linkage: str = "push"  # "push": rod between crank and chamber; "pull": opposed-piston pull rod

    @property
    def stroke(self) -> float:
        """Exact stroke with pin offset [m]."""
        r, rod, e = self.crank_radius, self.rod.length, self.pin_offset
        return math.sqrt((rod + r) ** 2 - e**2) - math.sqrt((rod - r) ** 2 - e**2)

    @property
    def rod_ratio(self) -> float:
        """lambda = R / L [-]."""
        return self.crank_radius / self.rod.length

    @property
    def piston_group_mass(self) -> float:
        return self.piston_mass + self.pin_mass + self.ring_mass

    @property
    def reciprocating_mass(self) -> float:
        """Piston group plus the rod's small-end share (two-mass equivalent) [kg]."""
        return self.piston_group_mass + self.rod.small_end_mass


@dataclass(frozen=True)
class Cylinder:
    """A cylinder [SI]: bore, compression ratio, axial position of its centre line along the
    crankshaft [m], firing angle (crank angle of its firing TDC) [rad],
    and its piston(s) (one, or two for an opposed-piston cylinder).  ``combustion_scale``
    scales its pressure rise over its motored trace (1: the engine file's pressure, 0: a
    misfire; :func:`cranktrain.core.pressure.cylinder_pressure`)."""

    index: int
    bore: float
    compression_ratio: float
    position: float
    firing_angle: float
    pistons: tuple[Piston, ...]
    combustion_scale: float = 1.0

    @property
    def axis_angle(self) -> float:
        return self.pistons[0].axis_angle

    @property
    def piston(self) -> Piston:
        """The only piston of a conventional cylinder."""
        if len(self.pistons) != 1:
            raise ValueError(f"cylinder {self.index} has {len(self.pistons)} pistons")
        return self.pistons[0]

    @property
    def area(self) -> float:
        return math.pi * self.bore**2 / 4.0

    @property
    def swept_volume(self) -> float:
        """Displacement of this cylinder [m³] (sum of its pistons' strokes × bore area)."""
        return self.area * sum(p.stroke for p in self.pistons)

    @property
    def clearance_volume(self) -> float:
        return self.swept_volume / (self.compression_ratio - 1.0)


@dataclass(frozen=True)
class Counterweight:
    """A rotating point mass on the crankshaft: mass [kg] at radius [m], crank-fixed angle [rad]
    (measured like a throw angle: 0 = aligned with throw 1, positive against the direction of
    rotation, i.e. a counterweight opposite throw 1 has angle pi), axial position [m]."""

    mass: float
    radius: float
    angle: float
    position: float
    name: str = ""


@dataclass(frozen=True)
class EccentricMass:
    """One eccentric mass of a balance shaft: unbalance ``m e`` [kg m], phase [rad] and axial
    position [m].

    The phase is the mass's angle from ``+y`` at crank angle 0, measured like a throw or
    counterweight angle (positive against the direction of crank rotation): on a shaft turning
    at ``n`` × crank speed the mass points along ``(-sin(nθ − phase), cos(nθ − phase))``.
    """

    unbalance: float
    phase: float
    position: float


@dataclass(frozen=True)
class BalanceShaft:
    """A balance shaft in the block: speed ratio ``n`` to the crank (+1, −1, +2 or −2;
    negative: counter-rotating), its eccentric masses (one or two) and, optionally, the axial
    positions [m] of its two bearings.  Its centrifugal forces load the block, not the
    crankshaft."""

    speed_ratio: int
    masses: tuple[EccentricMass, ...]
    bearing_positions: tuple[float, ...] = ()
    name: str = ""


@dataclass(frozen=True)
class WiebeModel:
    """Synthetic cylinder pressure: polytropic compression and expansion with a Wiebe heat
    release and a smooth gas exchange (:mod:`cranktrain.core.wiebe`).

    Pressures [Pa], temperatures [K], angles [rad] relative to the cylinder's firing TDC,
    heat release per cycle and cylinder [J].  ``exhaust_opening`` (exhaust valve or port
    opening), ``blowdown_duration`` and ``valve_overlap`` (four-stroke) [rad]: None takes the
    cycle's defaults.
    """

    intake_pressure: float
    exhaust_pressure: float
    polytropic_compression: float
    polytropic_expansion: float
    combustion_start: float
    combustion_duration: float
    wiebe_a: float
    wiebe_m: float
    heat_release: float
    gamma: float
    exhaust_opening: float | None = None
    blowdown_duration: float | None = None
    valve_overlap: float | None = None


@dataclass(frozen=True)
class GaussianModel:
    """Pressure (or gas force) as a sum of Gaussians a_i·exp(−((α − b_i)/c_i)²) plus ``offset``;
    ``a`` and ``offset`` in Pa (``quantity = "pressure"``) or N (``"gas_force"``), ``b``, ``c`` [rad]
    relative to firing TDC."""

    quantity: str
    a: tuple[float, ...]
    b: tuple[float, ...]
    c: tuple[float, ...]
    offset: float = 0.0


@dataclass(frozen=True)
class CsvTrace:
    """A measured trace: path (absolute), pressure unit factor to Pa, angle column in degrees
    relative to firing TDC, absolute pressure column, decimal separator (``"."``, ``","`` or
    None: detected from the file, see :func:`cranktrain.core.pressure_trace.read_pressure_csv`)."""

    path: str
    pressure_scale: float
    angle_column: int = 0
    pressure_column: int = 1
    decimal: str | None = None


@dataclass(frozen=True)
class OperatingPoint:
    """Pressure source at one speed [rad/s]."""

    speed: float
    source: WiebeModel | GaussianModel | CsvTrace


@dataclass(frozen=True)
class Operating:
    """Operating range [rad/s]: rated speed, sweep range and step, explicit speed list."""

    rated_speed: float
    speed_min: float
    speed_max: float
    speed_step: float
    max_torque_speed: float | None = None

    def speed_grid(self, step: float | None = None):
        """Speeds [rad/s] from ``speed_min`` in steps of `step` (default ``speed_step``) up to
        ``speed_max`` (included when it lies on the grid); at most
        :data:`~cranktrain.spec.plausibility.MAX_SPEEDS` of them (else an EngineSpecError)."""
        import numpy as np

        from cranktrain.errors import EngineSpecError
        from cranktrain.spec.plausibility import MAX_SPEEDS

        step = step or self.speed_step
        n = math.floor((self.speed_max - self.speed_min) / step + 1e-9)
        if n + 1 > MAX_SPEEDS:
            rpm = 30 / math.pi
            raise EngineSpecError(
                f"operating.speed_range: {self.speed_min * rpm:.0f}-{self.speed_max * rpm:.0f} "
                f"rpm at {step * rpm:.4g} rpm steps gives {n + 1:,} speeds; at most {MAX_SPEEDS} "
                "are allowed (a narrower range or a coarser step or fidelity)"
            )
        return self.speed_min + step * np.arange(n + 1)


@dataclass(frozen=True)
class Criteria:
    """Design criteria: minimum fatigue safety factor at a survival probability and cycle count,
    maximum crank phase difference [rad] (opposed-piston)."""

    min_safety_factor: float | None = None
    survival_probability: float = 0.5
    cycles: float = 1e7
    max_phase_difference: float | None = None


@dataclass(frozen=True)
class Engine:
    """A complete engine definition in SI units.  Made by :func:`cranktrain.spec.load_engine`.

    ``source_hash`` is the SHA-256 of the engine file; ``inputs_hash`` that of the engine file
    and of every file it refers to (:attr:`referenced_files`), the key of cached results.
    """

    name: str
    layout: str
    cycle: str
    cylinders: tuple[Cylinder, ...]
    firing_order: tuple[int, ...]
    counterweights: tuple[Counterweight, ...]
    main_bearing_positions: tuple[float, ...]
    flywheel_inertia: float
    crankshaft_inertia: float
    crankcase_pressure: float
    pressure: tuple[OperatingPoint, ...]
    materials: MappingProxyType
    operating: Operating
    criteria: Criteria
    description: str = ""
    source_path: str | None = None
    source_hash: str = ""
    sections: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    inputs_hash: str = ""
    balance_shafts: tuple[BalanceShaft, ...] = ()

    @property
    def referenced_files(self) -> tuple[str, ...]:
        """Absolute paths of the files the engine file refers to (pressure CSV traces), sorted;
        their content is part of :attr:`inputs_hash`."""
        return tuple(
            sorted({op.source.path for op in self.pressure if isinstance(op.source, CsvTrace)})
        )

    @property
    def cycle_angle(self) -> float:
        """Crank angle of one working cycle [rad]: 4π (four-stroke) or 2π (two-stroke)."""
        return 4.0 * math.pi if self.cycle == "four-stroke" else 2.0 * math.pi

    @property
    def strokes_per_cycle(self) -> int:
        return 4 if self.cycle == "four-stroke" else 2

    @property
    def displacement(self) -> float:
        """Total swept volume [m³]."""
        return sum(c.swept_volume for c in self.cylinders)

    @property
    def n_throws(self) -> int:
        return len({p.throw for c in self.cylinders for p in c.pistons})

    def section(self, name: str) -> Any:
        """An optional analysis section (``crankshaft``, ``torsion``, ``design``, ...) or None."""
        return self.sections.get(name)

    @property
    def crankshaft(self) -> Any:
        """Parametric crankshaft geometry, or None if the engine file has no ``[crankshaft]``."""
        return self.sections.get("crankshaft")
